"""The manipulation task generator against synthetic arm sensing: f_cs from the reach, the
scaled hand motion, A3 hold, and the add-contact cycle (reach, establish, hold under load,
withdraw the way it came)."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.framework.body import ArmSensing, Hand
from coexistence.framework.manipulation import (
    AddContactSettings,
    ManipulationTask,
    ManipulationTaskGenerator,
    via_point,
)
from coexistence.gait.lipm import LipState
from coexistence.manipulation.add_contact import TableTop
from coexistence.manipulation.hand_motion import HandMotionParameters
from coexistence.safety import (
    AddContactRequest,
    RobotState,
    StopAction,
    StopRequest,
    SupervisorOutput,
    TaskKind,
)

DT = 0.01
TABLE = TableTop(centre=(0.21, 0.0), size=(0.2, 0.2), height=0.30)
REST = state = LipState.at_rest([0.0, 0.0])


def _arms(left=(0.066, 0.12, 0.215), force=0.0, load=(0.0, 0.0, 0.0), reach=0.19) -> ArmSensing:
    return ArmSensing(
        shoulder={Hand.LEFT: np.array([-0.011, 0.098, 0.409]),
                  Hand.RIGHT: np.array([-0.011, -0.098, 0.409])},
        hand={Hand.LEFT: np.array(left), Hand.RIGHT: np.array([0.066, -0.12, 0.215])},
        force={Hand.LEFT: force, Hand.RIGHT: 0.0},
        reach=reach,
        contact_offset=0.015,
        load={Hand.LEFT: np.array(load), Hand.RIGHT: np.zeros(3)},
    )  # fmt: skip


def _output(state: RobotState, requests=(), scale: float = 1.0) -> SupervisorOutput:
    return SupervisorOutput(0.0, state, frozenset(), tuple(requests), (), 0.5, scale, ())


def test_f_cs_needs_a_surface_within_reach() -> None:
    near = ManipulationTaskGenerator(contact=AddContactSettings((TABLE,), hand=Hand.LEFT))
    inputs = near.sense(0.0, _arms(), 0.0, REST)
    assert inputs.f_cs and inputs.surface is not None and not inputs.established
    point = np.array(inputs.surface.point)
    assert np.linalg.norm(point - np.array([-0.011, 0.098, 0.409])) <= 0.19 + 1e-9
    assert point[2] == pytest.approx(0.30)
    far = TableTop(centre=(1.0, 0.0), size=(0.2, 0.2), height=0.30)
    away = ManipulationTaskGenerator(contact=AddContactSettings((far,), hand=Hand.LEFT))
    assert not away.sense(0.0, _arms(), 0.0, REST).f_cs
    assert not ManipulationTaskGenerator().sense(0.0, _arms(), 0.0, REST).f_cs


@pytest.mark.parametrize("scale", [1.0, 0.4, 0.0])
def test_the_task_hand_moves_at_most_the_scaled_speed(scale: float) -> None:
    task = ManipulationTask(
        Hand.LEFT, np.array([[0.14, 0.09, 0.325], [0.14, 0.01, 0.325]]),
        HandMotionParameters(max_speed=0.05), approach=np.array([[0.14, 0.16, 0.33]]),
    )  # fmt: skip
    generator = ManipulationTaskGenerator(task)
    out = _output(RobotState.MANIPULATION, scale=scale)
    before = np.array([0.066, 0.12, 0.215])
    for k in range(300):
        (command,) = generator.step(k * DT, DT, out, TaskKind.MANIPULATION, _arms(left=before))
        speed = np.linalg.norm(command.position - before) / DT
        assert speed <= scale * 0.05 + 1e-9
        before = np.array(command.position)
    if scale == 0.0:
        np.testing.assert_allclose(before, [0.066, 0.12, 0.215])
    # A3 (stopping from manipulation): the hand holds its last target
    stop = _output(RobotState.STOPPING, [StopRequest(StopAction.A3, frozenset())])
    (held,) = generator.step(3.0, DT, stop, TaskKind.MANIPULATION, _arms(left=before))
    np.testing.assert_allclose(held.position, before)
    # no task: no hand target (the arm returns to its posture)
    assert generator.step(3.01, DT, _output(RobotState.IDLE), TaskKind.NONE, _arms()) == ()


def test_via_point_is_beside_the_surface_on_the_hand_side() -> None:
    arms = _arms()
    via = via_point(np.array([0.13, 0.08, 0.30]), np.array([0.0, 0.0, 1.0]), arms, Hand.LEFT, 0.04)
    assert via[2] == pytest.approx(0.30 + 0.04 + 0.015)
    assert via[1] == pytest.approx(0.098 + 0.06)  # outside the left shoulder by the clearance
    assert via[0] == pytest.approx(0.13)


def _over_table(hand: np.ndarray) -> bool:
    return 0.11 <= hand[0] <= 0.31 and abs(hand[1]) <= 0.1


def test_add_contact_reaches_holds_under_load_and_withdraws_the_way_it_came() -> None:
    settings = AddContactSettings((TABLE,), hand=Hand.LEFT, hold_time=0.5, release_risk=0.15)
    generator = ManipulationTaskGenerator(contact=settings)
    request = _output(RobotState.MANIPULATION, [AddContactRequest(None)])
    hand = np.array([0.066, 0.12, 0.215])
    generator.sense(0.0, _arms(left=hand), 0.4, REST)
    path = []
    t = 0.0
    # reach: the target goes up beside the table first, then over it, then down to the top
    for _ in range(600):
        touching = _over_table(hand) and hand[2] <= 0.30 + 0.015 + 1e-3  # 2.5 N once touched
        arms = _arms(left=hand, force=2.5 if touching else 0.0)
        (command,) = generator.step(t, DT, request, TaskKind.NONE, arms)
        hand = np.array(command.position)
        if _over_table(hand):  # a rigid top
            hand[2] = max(hand[2], 0.315)
        path.append(hand)
        inputs = generator.sense(t, arms, 0.4, REST)
        t += DT
        if inputs.established:
            break
    assert inputs.established
    path = np.array(path)
    over_table = path[:, 1] < 0.1
    assert path[over_table][:, 2].max() > 0.33  # it came over the table from above
    # released by the supervisor; held while the lean loads the hand or r_fall is high
    idle = _output(RobotState.IDLE)
    for _ in range(100):
        loaded = _arms(left=hand, force=2.0, load=(-2.0, 0.0, 2.0))
        generator.sense(t, loaded, 0.05, REST)
        assert generator.step(t, DT, idle, TaskKind.NONE, loaded) != ()
        t += DT
    for _ in range(100):
        generator.sense(t, _arms(left=hand, force=2.0), 0.3, REST)
        assert generator.step(t, DT, idle, TaskKind.NONE, _arms(left=hand, force=2.0)) != ()
        t += DT
    # calm and unloaded for hold_time: withdraw up, beside the table, back to the start
    retreat = []
    for _ in range(1000):
        arms = _arms(left=hand, force=2.0 if hand[2] < 0.32 else 0.0)
        generator.sense(t, arms, 0.0, REST)
        commands = generator.step(t, DT, idle, TaskKind.NONE, arms)
        t += DT
        if not commands:
            break
        hand = np.array(commands[0].position)
        retreat.append(hand)
    assert not commands
    retreat = np.array(retreat)
    np.testing.assert_allclose(retreat[-1], [0.066, 0.12, 0.215], atol=1e-3)
    assert retreat[:, 2].max() > 0.33
