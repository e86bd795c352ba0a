"""Closed-loop tracking with physics: CoM shift onto one foot, foot lift, head gaze.

Bound: the IK itself is exact to 1e-4 m (tests/control); with physics the joints lag their set
points by the servo sag under gravity (kp dq = tau_g, about 0.01 rad on the loaded leg), which
at leg length is 1-2% of the CoM height. The bound is 2% of the CoM height for the CoM and the
lifted foot, and 2 deg for the gaze. The remaining error is what the gait generator's CoM/ZMP
feedback corrects. JVRC-1 has the leg servo gains of its public MuJoCo description since issue
14 (hips 5000, knees 6000 N m/rad, 2-3x softer than before): on one foot its CoM lags 2.8 cm
(3.5% of its CoM height) and its gaze 2.8 deg without the sag feed-forward this raw IK rig leaves
out, so its bounds are 4% and 3 deg.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from coexistence.gait.swing import FootPose
from coexistence.robots import fullbody_names

from .loop import make_rig, smooth

ERROR_FRACTION = {"nao": 0.02, "jvrc1": 0.04}
GAZE_ERROR_DEG = {"nao": 2.0, "jvrc1": 3.0}


@pytest.mark.parametrize("name", fullbody_names())
def test_com_shift_foot_lift_and_gaze(name):
    rig = make_rig(name)
    robot = rig.controller.robot
    ref0 = rig.controller.standing_reference(rig.q)
    left = ref0.left_foot.position
    lift = 0.05 * robot.standing_com_height
    com_target = np.array([left[0], 0.9 * left[1], ref0.com[2]])
    look_at = ref0.com + np.array([2.0, 1.0, 0.3])

    def reference(t):
        shift, up = smooth(t, 0.0, 1.5), smooth(t, 1.7, 2.2)
        return replace(
            ref0,
            com=ref0.com + shift * (com_target - ref0.com),
            right_foot=FootPose(ref0.right_foot.position + np.array([0.0, 0.0, up * lift]), 0.0),
            head_target=look_at,
        )

    states = rig.run(3.0, reference)
    bound = ERROR_FRACTION[name] * robot.standing_com_height
    assert not any(s.fell for s in states)
    assert max(np.linalg.norm(s.com - reference(s.time).com) for s in states) < bound
    last = states[-1]
    assert last.feet.left and not last.feet.right
    sole = rig.sim.data.site(robot.right_foot.sole_site).xpos
    assert abs(sole[2] - lift) < bound
    gaze = rig.sim.data.site(robot.gaze_site)
    direction = (look_at - gaze.xpos) / np.linalg.norm(look_at - gaze.xpos)
    assert np.degrees(np.arccos(gaze.xmat.reshape(3, 3)[:, 0] @ direction)) < GAZE_ERROR_DEG[name]
