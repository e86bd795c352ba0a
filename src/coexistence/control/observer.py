"""The LIP state fed to the walking generator: a Luenberger observer of the measured CoM, CoM
velocity and ZMP, predicted with the generator's own ZMP velocity (eq. 3.10) or, for a
generator that plans the CoM ahead, with its plan (see :mod:`coexistence.plants.mujoco.
fullbody_loop`, "State fed to the generator", for why a raw measured state does not work)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from coexistence.control.loop_settings import LoopSettings
from coexistence.errors import require_positive
from coexistence.gait.lipm import LipModel, LipState, propagate

FloatArray = NDArray[np.float64]


class LipObserver:
    """Observer of the LIP state fed to the generator (module docstring).

    ``update(measured, zmp_velocity)``: predict the previous estimate over ``dt`` with the
    ZMP velocity the generator commanded (exact LIP motion, :func:`propagate`), then correct
    each component by its gain towards the measurement. The first call returns the measurement.

    Args:
        settings: the observer gains.
        com_height: LIP height (m).
        dt: control period (s).
    """

    def __init__(self, settings: LoopSettings, *, com_height: float, dt: float) -> None:
        require_positive("dt (s)", dt)
        self._model = LipModel(com_height=com_height)
        self._dt = dt
        self._gains = (
            settings.observer_com_gain,
            settings.observer_velocity_gain,
            settings.observer_zmp_gain,
        )
        self.estimate: LipState | None = None
        self._plan: LipState | None = None

    def update(
        self,
        measured: LipState,
        zmp_velocity: FloatArray | None,
        *,
        planned: LipState | None = None,
    ) -> LipState:
        """The state (m, m/s, world) to feed the generator now.

        ``planned``: for a generator that plans the CoM ahead (its last output's
        ``planned_state``, the plan for now), the prediction is the plan plus the last estimated
        deviation from it, and the ZMP state is the plan's: the open-loop LIP prediction of an
        error would diverge (eta > the correction rate), while the full body tracks the plan.
        """
        if self.estimate is None or (zmp_velocity is None and planned is None):
            self.estimate = measured
            self._plan = planned
            return measured
        if planned is not None:
            before = self._plan
            if before is None:  # switching to a plan: keep the current deviation from it
                before = planned
                deviation = (self.estimate.com - planned.com, 0.0 * planned.com_velocity)
            else:
                deviation = (
                    self.estimate.com - before.com,
                    self.estimate.com_velocity - before.com_velocity,
                )
            p = LipState(
                planned.com + deviation[0], planned.com_velocity + deviation[1], planned.zmp
            )
        else:
            assert zmp_velocity is not None
            p = propagate(self.estimate, self._model, zmp_velocity, self._dt)
        self._plan = planned
        lc, lv, lz = self._gains
        zmp = p.zmp + lz * (measured.zmp - p.zmp) if planned is None else p.zmp
        self.estimate = LipState(
            p.com + lc * (measured.com - p.com),
            p.com_velocity + lv * (measured.com_velocity - p.com_velocity),
            np.array(zmp, dtype=float),
        )
        return self.estimate
