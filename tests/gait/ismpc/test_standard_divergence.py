"""IS-MPC vs the standard MPC at a short horizon (thesis Fig. 3.4/3.5).

Documented case (docs/ismpc.md): NAO-class set with k_x = k_y = 0.1, v_x = 0.1 m/s, periodic
tail. At T_h = 0.6 s the standard MPC (no stability constraint) lets the lateral CoM diverge
(at about t = 1.2 s the CoM is more than 0.3 m from the support foot, and it keeps growing
exponentially) while IS-MPC stays bounded; at T_h = 0.9 s both stay bounded.
"""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.gait.ismpc import Formulation
from coexistence.robots.nao import NAO_MPC
from tests.gait.ismpc.walking import constant, walk


def _max_distance(formulation: Formulation, horizon: float, duration: float = 4.0) -> float:
    params = NAO_MPC.replace(horizon=horizon, formulation=formulation, k_x=0.1, k_y=0.1)
    rec = walk(params, constant(vx=0.1), duration, check=False)
    return float(np.max(rec.com_to_support))


def test_standard_mpc_diverges_at_short_horizon_ismpc_does_not():
    assert _max_distance(Formulation.STANDARD, 0.6) > 1.0
    assert _max_distance(Formulation.TWO_STAGE, 0.6) < 0.1


@pytest.mark.parametrize("formulation", [Formulation.STANDARD, Formulation.TWO_STAGE])
def test_both_bounded_at_longer_horizon(formulation):
    assert _max_distance(formulation, 0.9) < 0.1
