"""One-line mutants of ``coexistence/safety/supervisor.py`` for the mutation test.

Each mutant replaces one exact, unique piece of the supervisor's source text; :func:`mutant`
compiles the result into a fresh module whose ``SafetySupervisor`` the model check drives.
The memory types (SupervisorState, StopStatus, SupervisorOutput) stay the original ones, so
that the checker can load memories into a mutant.
"""

from __future__ import annotations

import sys
import types
from dataclasses import dataclass
from pathlib import Path

import coexistence.safety.supervisor as original

SOURCE_PATH = Path(original.__file__)


@dataclass(frozen=True)
class Mutant:
    """A named one-line change: ``old`` (unique in the source) becomes ``new``."""

    name: str
    old: str
    new: str


MUTANTS: tuple[Mutant, ...] = (
    Mutant("fall at r_fall == r_fall_high", "elif r > self._r_high:", "elif r >= self._r_high:"),
    Mutant(
        "fall release ignores a stop condition (the first release gap)",
        "if new_events is None:",
        "if True:",
    ),
    Mutant(
        "fall released while r_fall > r_fall_high",
        "if r <= self._r_high and not faults and release in OPERATIONAL_STATES:",
        "if not faults and release in OPERATIONAL_STATES:",
    ),
    Mutant(
        "fall released under an input fault",
        "if r <= self._r_high and not faults and release in OPERATIONAL_STATES:",
        "if r <= self._r_high and release in OPERATIONAL_STATES:",
    ),
    Mutant(
        "E1 at d_uo == d_stop",
        "            if d < d_stop:\n                new = {_E1}",
        "            if d <= d_stop:\n                new = {_E1}",
    ),
    Mutant(
        "E3 ignored",
        "            if monitor.l_battery < self._b_low:\n                new = _add(new,",
        "            if False:\n                new = _add(new,",
    ),
    Mutant(
        "E3 at l_battery == l_battery_low",
        "            if monitor.l_battery < self._b_low:\n                new = _add(new,",
        "            if monitor.l_battery <= self._b_low:\n                new = _add(new,",
    ),
    Mutant(
        "E2 not latched with a fault",
        "            if x.f_uc:\n                new = _add(new, StopEvent.E2)",
        "            if x.f_uc and not faults:\n                new = _add(new, StopEvent.E2)",
    ),
    Mutant("A2 on E1 instead of E2", "if StopEvent.E2 in events:", "if StopEvent.E1 in events:"),
    Mutant(
        "A2 lowers the stiffness of a lower-body chain",
        "upper = chain is not None and chain.__class__ is KinematicChain and chain.is_upper_body",
        "upper = chain is not None and chain.__class__ is KinematicChain",
    ),
    Mutant(
        "an E2 latched while the walking robot still moves turns its A4 into A2",
        "stop.previous_state is _LOCO and speed is not None and speed <= self._standstill_speed",
        "stop.previous_state is _LOCO",
    ),
    Mutant(
        "an E2 latched once the walking robot stands keeps A4 (arms stiff against a person)",
        "        if stop.previous_state is _IDLE:\n            return True\n        speed",
        "        if True:\n            return stop.previous_state is _IDLE\n        speed",
    ),
    Mutant(
        "stop action from manipulation is A4",
        "    if previous is _MANIP:\n        return StopAction.A3, None",
        "    if previous is _MANIP:\n        return StopAction.A4, None",
    ),
    Mutant(
        "E1 released at d_uo == d_stop",
        "e1_clear = _E1 not in latched or d > d_stop + self._hysteresis",
        "e1_clear = _E1 not in latched or d >= d_stop + self._hysteresis",
    ),
    Mutant(
        "E2 released without the operator",
        "_AUTO_RELEASED = frozenset({_E1, _EVASION_INFEASIBLE, _PROTECTIVE})",
        "_AUTO_RELEASED = frozenset({_E1, _EVASION_INFEASIBLE, _PROTECTIVE, StopEvent.E2})",
    ),
    Mutant(
        "stop events not accumulated",
        "        latched = stop.events | added\n",
        "        latched = added\n",
    ),
    Mutant(
        "evasion resumed outside the evasion area (the second release gap)",
        "        if behavior is Behavior.EVASION:\n            if d > self._d_evasion",
        "        if behavior is Behavior.EVASION:\n            if False and d > self._d_evasion",
    ),
    Mutant(
        "evasion resumed although infeasible",
        "            if not x.f_evasion:\n                self._latch(",
        "            if False:\n                self._latch(",
    ),
    Mutant(
        "evasion started although already infeasible",
        "                if x.f_evasion:\n                    self._start_holding(Behavior.EVASION",
        "                if True:\n                    self._start_holding(Behavior.EVASION",
    ),
    Mutant(
        "evasion without a negative rate",
        "if rate is not None and rate < -self._approach_rate:",
        "if rate is not None:",
    ),
    Mutant(
        "evasion outside idle",
        "if state is _IDLE and d_stop < d < self._d_evasion:",
        "if d_stop < d < self._d_evasion:",
    ),
    Mutant(
        "evasion released while an approach is predicted",
        "            if d > self._d_evasion + self._hysteresis and not x.approach_predicted:\n"
        "                self._release_holding",
        "            if d > self._d_evasion + self._hysteresis:\n"
        "                self._release_holding",
    ),
    Mutant(
        "evasion resumed to idle while an approach is predicted",
        "            if d > self._d_evasion + self._hysteresis and not x.approach_predicted:\n"
        "                self._go_operational",
        "            if d > self._d_evasion + self._hysteresis:\n"
        "                self._go_operational",
    ),
    Mutant(
        "early evasion although infeasible",
        "and x.approach_predicted and x.f_evasion:",
        "and x.approach_predicted:",
    ),
    Mutant(
        "early evasion outside idle",
        "if state is _IDLE and d_stop < d < self._d_track and x.approach_predicted",
        "if d_stop < d < self._d_track and x.approach_predicted",
    ),
    Mutant(
        "early evasion beyond d_track",
        "d_stop < d < self._d_track and x.approach_predicted",
        "d_stop < d and x.approach_predicted",
    ),
    Mutant(
        "evasion released at d_uo == d_evasion",
        "        if holding is Behavior.EVASION:\n            if d > self._d_evasion",
        "        if holding is Behavior.EVASION:\n            if d >= self._d_evasion",
    ),
    Mutant(
        "f_evasion = FALSE ignored",
        "elif self._holding is Behavior.EVASION and not x.f_evasion:",
        "elif False:",
    ),
    Mutant(
        "protective separation ignored",
        "                and margin < 0.0\n                and (state is _LOCO",
        "                and margin < -1e9\n                and (state is _LOCO",
    ),
    Mutant(
        "protective separation also while evading",
        "                and self._holding is not Behavior.EVASION\n"
        "            ):\n                new = _add(new, _PROTECTIVE)",
        "            ):\n                new = _add(new, _PROTECTIVE)",
    ),
    Mutant(
        "protective-separation stop released with a negative margin",
        "e1_clear = e1_clear and (margin is None or margin > self._hysteresis)",
        "e1_clear = e1_clear and (margin is None or margin > -1.0)",
    ),
    Mutant(
        "tracking never released",
        "elif d > self._d_track + self._hysteresis:",
        "elif False:",
    ),
    Mutant(
        "tracking outside idle",
        "elif state is _IDLE and self._d_evasion < d < self._d_track:",
        "elif self._d_evasion < d < self._d_track:",
    ),
    Mutant(
        "tracking inside the evasion area",
        "elif state is _IDLE and self._d_evasion < d < self._d_track:",
        "elif state is _IDLE and d < self._d_track:",
    ),
    Mutant(
        "footstep adaptation not released when adapted",
        "            elif x.footsteps_adapted:\n",
        "            elif False:\n",
    ),
    Mutant(
        "footstep adaptation at any distance",
        "elif state is _LOCO and d < self._d_footstep and not x.footsteps_adapted:",
        "elif state is _LOCO and not x.footsteps_adapted:",
    ),
    Mutant(
        "scaling at any distance",
        "elif (state is _MANIP or state is _LOCO) and d_moving < self._d_scale:",
        "elif state is _MANIP or state is _LOCO:",
    ),
    Mutant(
        "scaling released at d_uo == d_scale",
        "elif d_moving > self._d_scale + self._hysteresis:",
        "elif d_moving >= self._d_scale + self._hysteresis:",
    ),
    Mutant(
        "scale factor ignores d_stop",
        "    return floor + (1.0 - floor) * (d_uo - d_stop) / span",
        "    return floor + (1.0 - floor) * d_uo / d_scale",
    ),
    Mutant(
        "add contact in locomotion",
        "(state is _IDLE or state is _MANIP)\n",
        "(state is _IDLE or state is _MANIP or state is _LOCO)\n",
    ),
    Mutant("add contact without a surface", "            and x.f_cs\n", "            and True\n"),
    Mutant(
        "add contact at r_fall == r_fall_low",
        "and self._r_low < r < self._r_high",
        "and self._r_low <= r < self._r_high",
    ),
    Mutant(
        "add contact never released",
        "            if x.contact_established:\n                self._release_holding(",
        "            if False:\n                self._release_holding(",
    ),
    Mutant(
        "task change interrupts a holding behavior",
        "                self._release_holding(Cause.EVASION_AREA_LEFT)\n            return\n",
        "                self._release_holding(Cause.EVASION_AREA_LEFT)\n",
    ),
    Mutant(
        "motion while stopped ignored",
        "and speed > self._standstill_speed",
        "and speed > 1e9",
    ),
    Mutant(
        "a resumed behavior logged as a second state change",
        "            self._log_event(\n                EventKind.BEHAVIOR_STARTED,\n"
        "                self._state,\n                stop.previous_behavior,",
        "            self._log_event(\n                EventKind.STATE_CHANGED,\n"
        "                self._state,\n                stop.previous_behavior,",
    ),
)


def mutated_source(m: Mutant) -> str:
    """The supervisor's source with ``m`` applied; raises if ``m.old`` is not unique."""
    source = SOURCE_PATH.read_text()
    count = source.count(m.old)
    if count != 1:
        raise ValueError(f"mutant {m.name!r}: expected the text once, found it {count} times")
    return source.replace(m.old, m.new)


def mutant(m: Mutant) -> types.ModuleType:
    """A fresh module with the mutated supervisor (the memory types are the original ones)."""
    name = f"_supervisor_mutant_{abs(hash(m.name))}"
    module = types.ModuleType(name)
    module.__file__ = f"<mutant {m.name}>"
    sys.modules[name] = module  # dataclasses resolve annotations through sys.modules
    try:
        exec(compile(mutated_source(m), module.__file__, "exec"), module.__dict__)
    finally:
        del sys.modules[name]
    module.SupervisorState = original.SupervisorState  # type: ignore[attr-defined]
    module.StopStatus = original.StopStatus  # type: ignore[attr-defined]
    module.SupervisorOutput = original.SupervisorOutput  # type: ignore[attr-defined]
    return module
