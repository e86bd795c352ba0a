"""Supervisor inputs: task kinds, contact chains, closest object."""

from coexistence.safety import KinematicChain, RobotState, SafetyInputs, TaskKind, UnexpectedObject


def test_nominal_state_of_each_task() -> None:
    assert TaskKind.NONE.nominal_state is RobotState.IDLE
    assert TaskKind.MANIPULATION.nominal_state is RobotState.MANIPULATION
    assert TaskKind.WALKING_GOAL.nominal_state is RobotState.LOCOMOTION
    assert TaskKind.REFERENCE_VELOCITY.nominal_state is RobotState.LOCOMOTION


def test_upper_body_chains() -> None:
    upper = {c for c in KinematicChain if c.is_upper_body}
    assert upper == {
        KinematicChain.HEAD,
        KinematicChain.TORSO,
        KinematicChain.LEFT_ARM,
        KinematicChain.RIGHT_ARM,
    }


def test_closest_object() -> None:
    far = UnexpectedObject(3.0, (3.0, 0.0, 0.0))
    near = UnexpectedObject(1.0, (0.0, 1.0, 0.0))
    x = SafetyInputs(0.0, 1.0, 0.0, 1.0, objects=(far, near))
    assert x.closest_object() is near
    assert SafetyInputs(0.0, 1.0, 0.0, 1.0).closest_object() is None
