"""Recorded trajectories of a run and their ``trajectory.npz`` file.

Arrays (world frame, SI units), n samples at the control period and k footsteps:

- ``t`` (n,) s; ``com`` (n, 3) m (z is the constant LIP height); ``com_vel`` (n, 3) m/s;
- ``zmp`` (n, 2) m; ``zmp_margin`` (n,) m, signed distance of the ZMP to the support polygon
  (positive inside);
- ``footsteps`` (k, 5): touch-down time (s), x (m), y (m), yaw (rad), side (+1 left, -1 right).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Recording:
    """Everything recorded in a run (see the module docstring for shapes and units).

    ``extra`` holds further named arrays written to ``trajectory.npz`` as they are
    (e.g. ``humans`` (n, h, 2) m), each documented by the code that adds it.
    """

    t: FloatArray
    com: FloatArray
    com_vel: FloatArray
    zmp: FloatArray
    zmp_margin: FloatArray
    footsteps: FloatArray
    extra: dict[str, FloatArray] = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = self.t.shape[0]
        expected = {"com": (n, 3), "com_vel": (n, 3), "zmp": (n, 2), "zmp_margin": (n,)}
        for name, shape in expected.items():
            actual = getattr(self, name).shape
            if actual != shape:
                raise ValueError(f"Recording.{name} has shape {actual}, expected {shape}")
        if self.footsteps.ndim != 2 or self.footsteps.shape[1] != 5:
            raise ValueError(f"Recording.footsteps must be (k, 5), got {self.footsteps.shape}")

    def save(self, path: str | Path) -> None:
        """Write ``trajectory.npz`` with the named arrays."""
        arrays = {
            "t": self.t,
            "com": self.com,
            "com_vel": self.com_vel,
            "zmp": self.zmp,
            "zmp_margin": self.zmp_margin,
            "footsteps": self.footsteps,
            **self.extra,
        }
        np.savez_compressed(Path(path), **arrays)  # type: ignore[arg-type]
