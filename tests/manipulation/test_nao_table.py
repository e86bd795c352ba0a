"""The manipulation task generator on NAO's full body (MuJoCo), standing at a table
(tests/manipulation/rig.py): a wiping motion under velocity scaling, pressing under the force
limit, and add contact.

Measured (these runs): wiping cruise speed 0.101 m/s at scale 1 and 0.030 m/s at scale 0.3
(ratio 0.297); pressing converges on min(F_des, s F_max) within 3%; ContactReach establishes
its contact about 1.8 s after it starts from the hand's rest.
"""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.manipulation.add_contact import (
    ContactReach,
    ContactReachParameters,
    reachable_contact_point,
)
from coexistence.manipulation.force_limit import ForceLimiter, ForceLimitParameters
from coexistence.manipulation.hand_motion import HandMotion, HandMotionParameters

from .rig import DT, HAND_OFFSET, TABLE, VIA, contact_settings, make_rig

WIPE = np.array([[0.14, 0.09, 0.325], [0.14, 0.01, 0.325]])  # 1 cm above the table
WIPE_PARAMS = HandMotionParameters(max_speed=0.1, max_acceleration=0.5)
SCALE_SWITCH = 3.0  # s of wiping at scale 1, then 0.3


@pytest.fixture(scope="module")
def wiping():
    rig = make_rig()
    rig.move([VIA, WIPE[0]])
    rig.states.clear()
    rig.soles.clear()
    motion = HandMotion(WIPE, WIPE_PARAMS)
    rows = []
    before = rig.hand_position()
    for k in range(round(7.0 / DT)):
        scale = 1.0 if k * DT < SCALE_SWITCH else 0.3
        command = motion.step(rig.t, DT, scale)
        rig.step(command.target)
        hand = rig.hand_position()
        speed = np.linalg.norm(hand - before) / DT
        error = np.linalg.norm(hand - command.target)
        rows.append((k * DT, scale, command.speed, speed, error, rig.contact().normal_force))
        before = hand
    return rig, np.array(rows)


def test_wiping_hand_follows_the_commanded_speed_and_its_scaling(wiping):
    _, rows = wiping
    t, scale, commanded, measured, error, _ = rows.T
    cruise = {}
    for s in (1.0, 0.3):
        at_speed = (scale == s) & (commanded > 0.99 * s * WIPE_PARAMS.max_speed)
        assert at_speed.sum() > 50
        cruise[s] = measured[at_speed].mean()
        assert cruise[s] == pytest.approx(s * WIPE_PARAMS.max_speed, rel=0.05)
    assert cruise[0.3] / cruise[1.0] == pytest.approx(0.3, abs=0.02)
    # the hand's mean speed over 0.3 s stays within the scaled limit once the scale dropped;
    # period by period it hunts by +-50% about it at 3 cm/s (a 0.15 s cycle of the arm's
    # position servos)
    window = 30
    averaged = np.convolve(measured, np.ones(window) / window, mode="valid")
    settled = t[window - 1 :] > SCALE_SWITCH + 0.5
    assert averaged[settled].max() < 0.3 * WIPE_PARAMS.max_speed * 1.15
    assert error.max() < 0.005  # the hand on its target within 5 mm


def test_wiping_keeps_balance_and_clears_the_table(wiping):
    rig, rows = wiping
    assert not any(s.fell for s in rig.states)
    assert all(s.feet.double_support for s in rig.states)
    assert rig.com_drift() < 0.002
    # the soles creep in MuJoCo's soft contacts: 0.5 mm in 7 s standing, 0.9 mm holding the
    # hand over the table, 1.6 mm wiping
    assert rig.sole_slip() < 0.002
    assert rows[:, 5].max() == 0.0  # hovering over the table top, never touching it


PRESS = ForceLimitParameters(max_force=4.0, desired_force=4.0)
# scale: 1, a step to 0.5, a ramp to 0.25 at -0.5 /s (a person approaching through the scaling
# area), a ramp back to 1 at 1 /s and 1.75 s at 1 (the set points ramp over each control period
# since the actuator work of issue 14: the force settles within 3 % in about a second)
PRESS_SCALES = np.concatenate([
    np.ones(150), np.full(150, 0.5), np.maximum(0.25, 0.5 - 0.5 * DT * np.arange(200)),
    np.minimum(1.0, 0.25 + DT * np.arange(250)),
])  # fmt: skip
PRESS_POINT = np.array([0.15, 0.05, TABLE.height + HAND_OFFSET + 0.005])


@pytest.fixture(scope="module")
def pressing():
    rig = make_rig(contact_settings())
    rig.move([VIA, PRESS_POINT + np.array([0.0, 0.06, 0.02]), PRESS_POINT])
    rig.states.clear()
    rig.soles.clear()
    limiter = ForceLimiter(PRESS)
    forces = []
    for s in PRESS_SCALES:
        force = rig.contact().normal_force
        forces.append(force)
        rig.step(PRESS_POINT + np.array([0.0, 0.0, limiter.step(force, float(s), DT)]))
    return rig, np.array(forces)


def test_pressing_force_settles_on_the_scaled_limit(pressing):
    _, forces = pressing
    for start in (0, 150):  # scale 1 and 0.5
        limit = PRESS_SCALES[start] * PRESS.max_force
        window = forces[start + 100 : start + 150]
        assert window.mean() == pytest.approx(limit, rel=0.03)
        assert window.max() <= limit * 1.03
    assert forces[-50:].mean() == pytest.approx(PRESS.max_force, rel=0.03)


def test_pressing_force_follows_a_falling_limit(pressing):
    _, forces = pressing
    limits = PRESS_SCALES * PRESS.max_force
    # the step 4 -> 2 N: 0.3 N above after 0.2 s, 0.15 N after 0.4 s
    assert forces[170:300].max() <= 2.0 + 0.35
    assert forces[190:300].max() <= 2.0 + 0.2
    # the ramp (-2 N/s): at most 0.25 N above, the lag of the admittance
    assert (forces[300:500] - limits[300:500]).max() <= 0.25
    assert (forces[500:] - limits[500:]).max() <= 0.05  # a rising limit is never exceeded


def test_pressing_keeps_balance(pressing):
    rig, _ = pressing
    assert not any(s.fell for s in rig.states)
    assert all(s.feet.double_support for s in rig.states)
    assert rig.sole_slip() < 0.001
    assert rig.com_drift() < 0.002


REACH = ContactReachParameters(hand_offset=HAND_OFFSET)


@pytest.fixture(scope="module")
def reaching():
    rig = make_rig(contact_settings())
    point = reachable_contact_point(TABLE, rig.shoulder(), 0.19, (1.0, 0.0))
    assert point is not None
    reach = ContactReach(point, (0.0, 0.0, 1.0), rig.hand_position(), REACH,
                         via=[[point[0], VIA[1], VIA[2]]])  # fmt: skip
    log = []
    for _ in range(round(3.0 / DT)):
        force = rig.contact().normal_force
        command = reach.step(rig.t, DT, force)
        rig.step(command.target)
        log.append((rig.t, reach.phase, command.established, force))
    return rig, point, log


def test_contact_point_is_the_table_corner_ahead_of_the_shoulder(reaching):
    rig, point, _ = reaching
    # the shoulder (y = 0.098) is beside the table's margin (y <= 0.08): the point of the
    # edge y = 0.08 closest to the shoulder, 2 cm inside the near edge
    np.testing.assert_allclose(point, [0.13, 0.08, 0.30], atol=1e-9)
    assert np.linalg.norm(point - rig.shoulder()) < 0.19


def test_contact_is_established_within_2_s_and_held(reaching):
    _, _, log = reaching
    established = [t for t, _, e, _ in log if e]
    assert established and established[0] < 2.0
    assert all(e for t, _, e, _ in log if t >= established[0])
    hold = np.array([f for t, _, _, f in log if t > established[0] + 0.5])
    assert hold.mean() == pytest.approx(REACH.force.desired_force, rel=0.05)
    assert hold.max() < REACH.force.max_force


def test_adding_the_contact_keeps_balance(reaching):
    rig, _, _ = reaching
    assert not any(s.fell for s in rig.states)
    assert all(s.feet.double_support for s in rig.states)
    assert rig.sole_slip() < 0.001
    assert rig.com_drift() < 0.002


def test_default_loop_settings_press_steadily():
    """The default capture-point gain 0.5 and the servo velocity feed-forward used to oscillate
    at the control period with the hand in contact (a strict xfail); since the set points ramp
    over the control period (issue 14) the press is steady with them too."""
    rig = make_rig()
    rig.move([VIA, PRESS_POINT + np.array([0.0, 0.06, 0.02]), PRESS_POINT])
    forces = []
    for k in range(200):
        rig.step(PRESS_POINT - [0.0, 0.0, min(0.008, 0.008 * k / 50)])
        forces.append(rig.contact().normal_force)
    assert np.std(forces[100:]) < 0.1
