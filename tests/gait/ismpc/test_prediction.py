"""Prediction matrices against the exact LIP propagation."""

import numpy as np

from coexistence.gait.ismpc.prediction import prediction_matrices
from coexistence.gait.lipm import LipModel, LipState, propagate


def test_prediction_matches_propagate():
    model, delta, n = LipModel(0.26), 0.01, 30
    pred = prediction_matrices(model.eta, delta, n)
    rng = np.random.default_rng(1)
    zdot = rng.normal(size=(n, 2)) * 0.1
    state = LipState(np.array([0.01, -0.02]), np.array([0.1, 0.05]), np.array([0.0, 0.01]))
    x0 = np.stack([state.com, state.com_velocity, state.zmp], axis=1)  # (2, 3)
    for i in range(n):
        state = propagate(state, model, zdot[i], delta)
        for axis in range(2):
            c = pred.com_s[i] @ x0[axis] + pred.com_u[i] @ zdot[:, axis]
            v = pred.vel_s[i] @ x0[axis] + pred.vel_u[i] @ zdot[:, axis]
            z = pred.zmp_s[i] @ x0[axis] + pred.zmp_u[i] @ zdot[:, axis]
            assert np.allclose(
                [c, v, z], [state.com[axis], state.com_velocity[axis], state.zmp[axis]]
            )
