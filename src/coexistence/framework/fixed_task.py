"""The supervisor switched off: a fixed task, for runs without the safety framework.

A scenario without ``[supervisor]`` / ``[thresholds]`` runs the same loop of Fig. 4.5
(:class:`~coexistence.framework.loop.FrameworkLoop`) with :class:`FixedTaskSupervisor` in the
supervisor's place. Its output is the one a supervisor would give for a robot walking its task
with no person around: state LOCOMOTION, no safety behavior, scale factor 1; with two scripted
exceptions that the scenario asks for explicitly:

- the emergency stop of ``[emergency_stop]`` (sec. 5.3): from ``stop_time`` on, state STOPPING
  with the locomotion stop action A4 (the references go to zero, the capture point decides
  the steps);
- footstep adaptation (eq. 5.13/5.14) against every perceived unexpected object, when
  ``footstep_adaptation`` is on (the ``[footstep_adaptation]`` table of a walking scenario).
"""

from __future__ import annotations

from dataclasses import dataclass

from coexistence.errors import ParameterError
from coexistence.safety import (
    Behavior,
    FootstepAdaptationRequest,
    RobotState,
    SafetyInputs,
    StopAction,
    StopRequest,
    SupervisorOutput,
)
from coexistence.safety.events import SupervisorEvent

_EPS = 1e-9


@dataclass(frozen=True)
class FixedTask:
    """What the supervisor-off run does besides walking its task.

    Attributes:
        stop_time: time (s) of the scripted emergency stop, None for none.
        footstep_adaptation: adapt the footsteps to every perceived unexpected object.
    """

    stop_time: float | None = None
    footstep_adaptation: bool = False

    def __post_init__(self) -> None:
        if self.stop_time is not None and not self.stop_time >= 0.0:
            raise ParameterError(f"stop_time must be a time >= 0 s, got {self.stop_time!r}")


class FixedTaskSupervisor:
    """Stands in for :class:`~coexistence.safety.SafetySupervisor` when it is switched off
    (module docstring): same ``tick`` signature, no memory beyond the task."""

    def __init__(self, task: FixedTask) -> None:
        self.task = task
        self.event_log: tuple[SupervisorEvent, ...] = ()
        """Always empty: the fixed task has no state changes to log."""

    def tick(self, inputs: SafetyInputs) -> SupervisorOutput:
        """The output for the sample at ``inputs.timestamp`` (s)."""
        t = inputs.timestamp
        stop = self.task.stop_time
        if stop is not None and t >= stop - _EPS:
            request = StopRequest(StopAction.A4, frozenset())
            return SupervisorOutput(
                t,
                RobotState.STOPPING,
                frozenset({Behavior.EMERGENCY_STOP}),
                (request,),
                (),
                0.0,
                1.0,
            )
        if self.task.footstep_adaptation and inputs.objects:
            return SupervisorOutput(
                t,
                RobotState.LOCOMOTION,
                frozenset({Behavior.FOOTSTEP_ADAPTATION}),
                (FootstepAdaptationRequest(tuple(inputs.objects)),),
                (),
                0.0,
                1.0,
            )
        return SupervisorOutput(t, RobotState.LOCOMOTION, frozenset(), (), (), 0.0, 1.0)
