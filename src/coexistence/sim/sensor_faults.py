"""``[[sensor_faults]]``: sensor faults injected into a framework run, to test the reactions of
the loop and the supervisor (a defined stop, logged, never a crash).

Each fault acts over ``[start, end)`` (s, loop time) on one sensor:

- ``sensor = "state"``: the robot's LIP state cannot be measured (its estimator gives NaN):
  ``Robot.measure`` raises :class:`~coexistence.errors.SensorInputError`; the loop plans from
  the predicted state and the supervisor stops on the input fault
  (:mod:`coexistence.framework.state_measurement`);
- ``sensor = "perception"``, ``kind = "nan"``: every perception sample reports NaN (d_uo and
  each object's distance and position): the supervisor's input monitor stops on it;
- ``sensor = "perception"``, ``kind = "dropout"``: no perception sample at all (the last one
  stays the latest): once it is older than the loop's ``perception_timeout``, d_uo is missing,
  stale after the supervisor's input timeout: the stop.

The injectors wrap the simulated robot and perception for the loop; the people and the metrics
stay ground truth (the reduced model records the state the loop planned from, which through a
state fault is the predicted one: the plant's own to rounding, the plant being the LIP; the full
body records its simulator's state).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, SensorInputError
from coexistence.gait.lipm import LipState
from coexistence.safety.inputs import UnexpectedObject
from coexistence.safety.requests import StopRequest
from coexistence.safety.states import StopEvent
from coexistence.sim.perception import Observation, ScenePerception

if TYPE_CHECKING:
    from coexistence.framework.body import ArmSensing, BodyCommand, CameraView
    from coexistence.framework.loop import ContactSensing, LoopTick, Robot
    from coexistence.gait.locomotion import LocomotionOutput
    from coexistence.perception.fall_risk import BalanceSample
    from coexistence.world.frames import PlanFrame

FloatArray = NDArray[np.float64]

Sensor = Literal["state", "perception"]
FaultKind = Literal["nan", "dropout"]


@dataclass(frozen=True)
class SensorFaultSpec:
    """``[[sensor_faults]]``: ``sensor`` ("state": the robot's LIP state cannot be measured;
    "perception": what it perceives of people and obstacles) faulty with ``kind`` ("nan":
    NaN readings; "dropout": no sample at all, perception only) from ``start`` to ``end``
    (s, loop time, ``0 <= start < end``). Framework runs; each fault's reaction (the
    input-fault stop, the time to standstill) is in ``metrics.json``'s ``sensor_faults``."""

    sensor: Sensor
    start: float
    end: float
    kind: FaultKind = "nan"
    note: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.start) and self.start >= 0.0):
            raise ParameterError(f"sensor fault start must be a time >= 0 s, got {self.start}")
        if not self.end > self.start:
            raise ParameterError(
                f"sensor fault end must be after its start ({self.start} s), got {self.end}"
            )
        if self.sensor == "state" and self.kind != "nan":
            raise ParameterError(
                f"a state fault is kind = 'nan' (the state cannot be measured), got {self.kind!r}"
            )

    def active(self, t: float) -> bool:
        """Whether the fault acts at ``t`` (s)."""
        return self.start <= t < self.end


def _active(faults: tuple[SensorFaultSpec, ...], t: float) -> SensorFaultSpec | None:
    return next((f for f in faults if f.active(t)), None)


class FaultyStateRobot:
    """The loop's view of ``robot`` (a :class:`~coexistence.framework.loop.Robot`) whose state
    measurement fails during the ``state`` faults; everything else is the robot's (the
    optional sensing of :class:`~coexistence.framework.loop.FootForceSensing` too, looked up
    on it). The loop time is that of the last ``apply`` (``start_time`` before the first)."""

    def __init__(
        self, robot: Robot, faults: tuple[SensorFaultSpec, ...], start_time: float = 0.0
    ) -> None:
        self._robot = robot
        self._faults = tuple(f for f in faults if f.sensor == "state")
        self._time = start_time

    def measure(self) -> LipState:
        fault = _active(self._faults, self._time)
        if fault is not None:
            raise SensorInputError(
                f"state estimate is NaN (sensor fault injected over [{fault.start}, {fault.end}) s)"
            )
        return self._robot.measure()

    def apply(self, output: LocomotionOutput, t: float, dt: float) -> None:
        self._robot.apply(output, t, dt)
        self._time = t + dt

    @property
    def world_com(self) -> FloatArray:
        return self._robot.world_com

    def contact(self) -> ContactSensing | None:
        return self._robot.contact()

    def set_head_target(self, point: FloatArray | None) -> None:
        self._robot.set_head_target(point)

    def balance(self) -> BalanceSample | None:
        return self._robot.balance()

    def camera_view(self, t: float) -> CameraView | None:
        return self._robot.camera_view(t)

    def arms(self) -> ArmSensing | None:
        return self._robot.arms()

    def command_body(self, command: BodyCommand) -> None:
        self._robot.command_body(command)

    @property
    def plan_frame(self) -> PlanFrame:
        return self._robot.plan_frame

    def __getattr__(self, name: str) -> object:  # the robot's optional sensing
        return getattr(self._robot, name)


class FaultyPerception:
    """``perception`` with the ``perception`` faults (module docstring)."""

    def __init__(self, perception: ScenePerception, faults: tuple[SensorFaultSpec, ...]) -> None:
        self._perception = perception
        self._faults = tuple(f for f in faults if f.sensor == "perception")
        self._last: Observation | None = None

    def observe(self, t: float, robot_xy: FloatArray) -> Observation:
        fault = _active(self._faults, t)
        if fault is not None and fault.kind == "dropout":
            if self._last is None:  # nothing ever sampled: an empty sample of long ago
                return Observation(-math.inf, math.nan, -1, None, (), np.zeros(0))
            return self._last
        seen = self._perception.observe(t, robot_xy)
        if fault is not None:
            seen = _nan_observation(seen)
        self._last = seen
        return seen


def _nan_observation(seen: Observation) -> Observation:
    """``seen`` with NaN for d_uo and for every object's distance and position."""
    nan3 = (math.nan, math.nan, math.nan)
    objects = tuple(
        UnexpectedObject(math.nan, nan3, o.velocity, static=o.static) for o in seen.objects
    )
    return dataclasses.replace(
        seen, d_uo=math.nan, closest=-1, closest_position=None, objects=objects
    )


#: Below this CoM speed (m/s) the robot is at standstill (``fault_reactions``).
STANDSTILL_SPEED = 0.01

#: The ``metrics.json`` keys of :func:`fault_reactions`.
FAULT_METRICS = frozenset(
    {"sensor_faults", "fault_stops_missed", "max_fault_reaction_s", "max_fault_standstill_s"}
)


def fault_reactions(
    ticks: Sequence[LoopTick], faults: tuple[SensorFaultSpec, ...]
) -> dict[str, object]:
    """``metrics.json``'s reaction to each injected fault: the first tick at or after its start
    with an input-fault stop requested (``stop_s``, None: none), the time from the start to it
    (``reaction_s``) and from it to the first tick at standstill, CoM speed below
    :data:`STANDSTILL_SPEED` (``standstill_s``); with the largest of each and the count of
    faults with no input-fault stop (``fault_stops_missed``)."""
    times = np.array([k.t for k in ticks])
    stopped = np.array([_fault_stop(k) for k in ticks], dtype=bool)
    speed = np.array([math.hypot(*k.state.com_velocity.tolist()) for k in ticks])
    each = []
    for f in faults:
        after = np.flatnonzero(stopped & (times >= f.start - 1e-9))
        stop = float(times[after[0]]) if after.size else None
        standstill = None
        if after.size:
            still = np.flatnonzero((speed < STANDSTILL_SPEED) & (times >= times[after[0]]))
            standstill = float(times[still[0]] - times[after[0]]) if still.size else None
        each.append({
            "sensor": f.sensor, "kind": f.kind, "start_s": f.start, "end_s": f.end,
            "stop_s": stop, "reaction_s": None if stop is None else stop - f.start,
            "standstill_s": standstill,
        })  # fmt: skip
    reactions = [e["reaction_s"] for e in each if e["reaction_s"] is not None]
    standstills = [e["standstill_s"] for e in each if e["standstill_s"] is not None]
    return {
        "sensor_faults": each,
        "fault_stops_missed": sum(e["stop_s"] is None for e in each),
        "max_fault_reaction_s": max(reactions, default=None),
        "max_fault_standstill_s": max(standstills, default=None),
    }


def _fault_stop(tick: LoopTick) -> bool:
    stop = tick.supervisor.request(StopRequest)
    return stop is not None and StopEvent.INPUT_FAULT in stop.events


__all__ = [
    "FAULT_METRICS",
    "STANDSTILL_SPEED",
    "FaultyPerception",
    "FaultyStateRobot",
    "SensorFaultSpec",
    "fault_reactions",
]
