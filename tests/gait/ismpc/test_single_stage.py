"""Single-stage IS-MPC (end of sec. 3.3.2): yaws as decision variables."""

from __future__ import annotations

import math

import numpy as np

from coexistence.gait.ismpc import Formulation
from coexistence.gait.ismpc.single_stage import reduced_zmp_half_sides
from coexistence.robots.nao import NAO_MPC
from tests.gait.ismpc.walking import constant, walk

PARAMS = NAO_MPC.replace(formulation=Formulation.SINGLE_STAGE)


def test_reduced_zmp_box():
    hx, hy = reduced_zmp_half_sides(PARAMS)
    assert hx == 0.01 / math.sqrt(2) and hy == 0.01 / math.sqrt(2)


def test_single_stage_walks_and_turns():
    rec = walk(PARAMS, constant(vx=0.1, omega=0.2), 5.0)  # invariants checked every sample
    yaws = np.unwrap([f.yaw for f in rec.footsteps[2:]])
    assert yaws[-1] - yaws[0] > 0.5  # it turns (the yaw is optimised with eq. 3.11 weighted)
