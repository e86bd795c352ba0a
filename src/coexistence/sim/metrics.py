"""Metrics of a run, written to ``metrics.json``.

Gait metrics (all SI units):

- ``zmp_left_support_polygon``: whether any sample had the ZMP outside the support polygon by
  more than ``ZMP_TOLERANCE``; ``max_zmp_violation_m``: the largest distance outside (0 if never);
  ``min_zmp_margin_m``: the smallest signed distance (positive: always inside).
- ``com_bounded``: whether max |CoM - ZMP| (per axis) stayed below ``com_zmp_bound_m``, the
  bound of the generator (derived in :mod:`coexistence.gait.closed_form` for planned gaits);
  ``max_com_zmp_distance_m`` is the value reached.
- ``final_at_rest``: CoM speed below 1 mm/s and CoM within 1 mm of the ZMP at the end.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from coexistence.framework.recording import Recording

#: Tolerance on the ZMP-in-support-polygon check (m): numerical round-off only.
ZMP_TOLERANCE = 1e-6
#: Speed and distance under which the CoM is at rest (m/s, m).
REST_SPEED = 1e-3
REST_DISTANCE = 1e-3


@dataclass(frozen=True)
class GaitMetrics:
    """Balance and boundedness of a recorded gait (see the module docstring)."""

    zmp_left_support_polygon: bool
    max_zmp_violation_m: float
    min_zmp_margin_m: float
    com_bounded: bool
    max_com_zmp_distance_m: float
    com_zmp_bound_m: float
    final_at_rest: bool
    n_footsteps: int

    def to_json(self) -> dict[str, object]:
        return asdict(self)


def gait_metrics(
    recording: Recording, *, com_zmp_bound: float, diverged: bool = False
) -> GaitMetrics:
    """Compute :class:`GaitMetrics` of a recording against the generator's CoM bound (m);
    ``diverged`` (a run ended early by divergence) makes the CoM unbounded."""
    margin = recording.zmp_margin
    deviation = np.abs(recording.com[:, :2] - recording.zmp)
    max_dev = float(np.max(deviation)) if deviation.size else 0.0
    end_speed = float(np.linalg.norm(recording.com_vel[-1, :2]))
    end_offset = float(np.linalg.norm(recording.com[-1, :2] - recording.zmp[-1]))
    return GaitMetrics(
        zmp_left_support_polygon=bool(np.any(margin < -ZMP_TOLERANCE)),
        max_zmp_violation_m=float(max(0.0, -float(np.min(margin)))),
        min_zmp_margin_m=float(np.min(margin)),
        com_bounded=bool(
            max_dev <= com_zmp_bound and np.isfinite(recording.com).all() and not diverged
        ),
        max_com_zmp_distance_m=max_dev,
        com_zmp_bound_m=float(com_zmp_bound),
        final_at_rest=end_speed < REST_SPEED and end_offset < REST_DISTANCE,
        n_footsteps=int(recording.footsteps.shape[0]),
    )
