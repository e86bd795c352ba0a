"""The LIP state the locomotion generators plan from, through a state-measurement fault.

Every tick the loop asks the robot for its measured LIP state (``Robot.measure``). A robot
whose state cannot be measured (a sensor fault: its estimator gives NaN, a reading is missing)
raises a :class:`~coexistence.errors.CoexistenceError` there. The tick must not: the
generators then plan from the *predicted* state, the last measured one carried forward one
control period per tick,

- onto the output's planned state when the generator of the period gave one (the closed-form
  gait: the LIP state its plan reaches one period later, which the robot tracks);
- else on the LIP with the ZMP velocity commanded over the period (eq. 3.10 in closed form,
  :func:`~coexistence.gait.lipm.propagate`), when the LIP model is known;
- else held (a standing robot),

and the loop reports the robot's speed to the supervisor as NaN, an input fault: the
supervisor stops (A4, the capture-point stop planned on the predicted state) and the stop
stays latched until the operator releases it (docs/supervisor.md). The first rejected
measurement of a fault episode is logged as a warning, its end as information.
"""

from __future__ import annotations

import logging
from typing import Protocol

import numpy as np

from coexistence.errors import CoexistenceError
from coexistence.gait.lipm import LipModel, LipState, propagate
from coexistence.gait.locomotion import LocomotionOutput

_log = logging.getLogger(__name__)


class MeasuredRobot(Protocol):
    """What a robot gives of its state (see ``framework.loop.Robot``)."""

    def measure(self) -> LipState: ...


class StateMeasurement:
    """The state the generators plan from (module docstring; mutable).

    Args:
        initial: the state before the first tick (the robot standing where it starts).
        control_period: s, > 0.
        lip: the LIP model the prediction runs on (None: hold the state when no planned
            state is given).
    """

    def __init__(self, initial: LipState, control_period: float, lip: LipModel | None) -> None:
        self._last = initial
        self._dt = control_period
        self._lip = lip
        self._output: LocomotionOutput | None = None  # applied over the last period
        self.fault: CoexistenceError | None = None
        """Why the state of this tick could not be measured (None: it was measured)."""
        self.fault_since: float | None = None
        """When the current fault episode began (s; None: no fault)."""

    @property
    def faulty(self) -> bool:
        """This tick's state is predicted, not measured."""
        return self.fault is not None

    def read(self, t: float, robot: MeasuredRobot) -> LipState:
        """The state at ``t`` (s): the robot's measurement, or the predicted state if the
        measurement raised (logged once per fault episode)."""
        try:
            state = robot.measure()
        except CoexistenceError as error:
            if self.fault is None:
                _log.warning(
                    "t = %.2f s: state measurement rejected (%s): planning from the predicted "
                    "state, input fault",
                    t,
                    error,
                )
                self.fault_since = t
            self.fault = error
            self._last = self._predicted()
            self._output = None  # carried over that period: not again
            return self._last
        if self.fault is not None:
            _log.info(
                "t = %.2f s: state measured again after %.2f s of prediction",
                t,
                t - (self.fault_since if self.fault_since is not None else t),
            )
        self.fault = None
        self.fault_since = None
        self._last = state
        return state

    def after_period(self, robot: MeasuredRobot) -> LipState:
        """The state once the output of :meth:`commanded` was applied: the robot's
        measurement, or the predicted state if it cannot be measured (the next :meth:`read`
        logs the fault)."""
        try:
            return robot.measure()
        except CoexistenceError:
            return self._predicted()

    def commanded(self, output: LocomotionOutput) -> None:
        """The output applied over the period after the last :meth:`read` (the prediction,
        computed only if the next state cannot be measured)."""
        self._output = output

    def _predicted(self) -> LipState:
        """The last state carried over the last period (module docstring)."""
        output = self._output
        if output is None:
            return self._last
        if output.planned_state is not None:
            return output.planned_state
        if self._lip is None:
            return self._last
        zdot = np.asarray(output.zmp_velocity, dtype=float)
        return propagate(self._last, self._lip, zdot, self._dt)


__all__ = ["MeasuredRobot", "StateMeasurement"]
