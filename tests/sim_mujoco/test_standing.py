"""Both robots stand under position control; the measured ZMP and contacts are consistent."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coexistence.control.loop_settings import default_settings
from coexistence.plants.mujoco import fullbody_loop
from coexistence.robots import fullbody_names, get_fullbody
from coexistence.sim.fall_study import PushTrial, push_outcome

from .loop import make_rig

# Quasi-static sag of the position servos under gravity (kp dq = tau_g) moves the CoM by a few
# millimetres before it settles: bound it at 1% of the CoM height.
DRIFT_FRACTION = 0.01


@pytest.fixture(scope="module", params=fullbody_names())
def standing(request):
    rig = make_rig(request.param)
    start = rig.sim.state()
    reference = rig.controller.standing_reference(rig.q)
    states = rig.run(5.0, lambda t: reference)
    return rig, start, states


def test_stands_for_5_s_without_falling(standing):
    rig, start, states = standing
    robot = rig.controller.robot
    assert not any(s.fell for s in states)
    drift = max(np.linalg.norm(s.com - start.com) for s in states)
    assert drift < DRIFT_FRACTION * robot.standing_com_height
    assert all(s.feet.double_support for s in states)
    assert states[-1].torso_tilt < 0.02


def test_measured_zmp_is_inside_the_support_polygon(standing):
    rig, _, states = standing
    robot = rig.controller.robot
    data = rig.sim.data
    left = data.site(robot.left_foot.sole_site).xpos
    right = data.site(robot.right_foot.sole_site).xpos
    half = rig.sim.model.geom(robot.left_foot.geom).size[:2]
    # both feet point along x: the support polygon is the box spanning both rectangles
    lo = np.minimum(left[:2], right[:2]) - half
    hi = np.maximum(left[:2], right[:2]) + half
    for s in states:
        assert s.zmp is not None
        assert np.all(s.zmp >= lo) and np.all(s.zmp <= hi)


def test_static_zmp_equals_com_projection(standing):
    _, _, states = standing
    last = states[-1]
    assert np.linalg.norm(last.com_velocity) < 1e-3  # at rest
    # static: the ground reaction balances gravity at the CoM, CoP = CoM projection (1 mm)
    np.testing.assert_allclose(last.zmp, last.com[:2], atol=1e-3)
    total = last.feet.left_force + last.feet.right_force
    assert total == pytest.approx(standing[0].sim.weight, rel=0.02)


def test_lip_state_is_the_horizontal_part(standing):
    _, _, states = standing
    lip = states[-1].lip_state()
    np.testing.assert_allclose(lip.com, states[-1].com[:2])
    np.testing.assert_allclose(lip.zmp, states[-1].zmp)


@pytest.mark.parametrize(("name", "speed"), [("nao", 0.5), ("jvrc1", 0.3)])
def test_the_standing_robot_recovers_a_side_push_with_the_com_offset_held(
    name: str, speed: float, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Idle under the supervisor and pushed sideways (a CoM velocity change of ``speed``
    m/s, 90 deg), the robot recovers with the CoM-offset estimate held while its capture
    point is off the plan's; with the estimate never held it falls (the estimate took the
    push for sag and drove the CoM back past the stance: docs/fullbody.md)."""
    trial = PushTrial(90.0, speed)
    assert push_outcome(name, trial).fell is False
    never_held = dataclasses.replace(default_settings(get_fullbody(name)),
                                     offset_hold_error=None)  # fmt: skip
    monkeypatch.setattr(fullbody_loop, "default_settings", lambda body: never_held)
    assert push_outcome(name, trial).fell is True
