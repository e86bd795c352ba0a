"""Model check of the safety supervisor (thesis ch. 4): breadth-first search over its memories.

The checker enumerates every supervisor memory reachable from the initial one under an input
abstraction, and checks the safety properties of ch. 4 on every edge (memory, input) ->
(output, memory'). The properties are predicates on the abstract input and on what the
supervisor reports (state, behaviors, latched stop, requests, log), written from the thesis
text below, not from the implementation. A violation fails with the shortest input sequence
from the initial memory (breadth-first order).

**Memory.** The key of a memory is what decides the supervisor's future state: the robot
state, the active behaviors, the release state of a holding behavior, and the latched stop
(events, action, compliant chain, state before the stop, interrupted behavior and its return
state). What the key leaves out is fixed when a memory is loaded: the time (the stop's start
time included: the standstill timeout is set to 0, so a stopped robot must be still from the
first tick after the stop), the fault signature and the held operator button (both only
decide whether a fault or a refused release is logged again), and the values the input
monitor holds for a faulty channel, which are not a memory but part of each faulty input
("havoc": the checker tries every class of held value with every faulty input, a superset of
the reachable behaviors).

**Inputs.** Distances below, at and above every threshold (0.3, 0.5, 0.8, 1.2, 1.35, 1.5,
1.75, 2.0, 2.5, 3.0, 5.0 m against d_stop 0.5, d_evasion 1.2, d_footstep 1.5, d_scale 2.0,
d_track 3.0), rates -, 0, +, r_fall 0.1, 0.3, 0.5, 0.7, 0.9 (r_fall_low 0.3, r_fall_high 0.7),
battery 0.05, 0.15, 0.9 (l_battery_low 0.15), contact none / upper body / lower body / chain
unknown, every task, every operator release, f_cs, f_evasion, approach predicted, contact
established, footsteps adapted, robot speed below / at / above the standstill speed, the
protective separation margin unknown / negative / positive (a stop of a moving robot; its
release), and the faults of :data:`FAULTS`. The product is taken over the inputs the thesis
makes relevant in the state the memory is in (:data:`RELEVANT`); every other input is varied
one at a time, at every distance and with every task, the rest at their defaults (the pairs
of :data:`PAIRS` together, at every distance), so that an input that must not matter is
still seen to change nothing unsafe.
"""

from __future__ import annotations

import itertools
import math
import time
from collections import deque
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from typing import Any

from coexistence.safety import (
    AddContactRequest,
    Behavior,
    EvasionRequest,
    EventKind,
    FootstepAdaptationRequest,
    HeadTarget,
    InputLimits,
    KinematicChain,
    RobotState,
    SafeFallRequest,
    SafetyInputs,
    ScaleRequest,
    StopAction,
    StopEvent,
    StopRequest,
    SupervisorConfig,
    SupervisorState,
    TaskKind,
    Thresholds,
)

ID, M, L = RobotState.IDLE, RobotState.MANIPULATION, RobotState.LOCOMOTION
F, S = RobotState.FALLING, RobotState.STOPPING
OPS = (ID, M, L)
SF, ES = Behavior.SAFE_FALL, Behavior.EMERGENCY_STOP
EV, AC = Behavior.EVASION, Behavior.ADD_CONTACT
TR, FS, SC = Behavior.VISUAL_TRACKING, Behavior.FOOTSTEP_ADAPTATION, Behavior.VELOCITY_FORCE_SCALING
E1, E2, E3 = StopEvent.E1, StopEvent.E2, StopEvent.E3
IF, MW, EI = StopEvent.INPUT_FAULT, StopEvent.MOTION_WHILE_STOPPED, StopEvent.EVASION_INFEASIBLE
PR = StopEvent.PROTECTIVE_SEPARATION
OPERATOR_EVENTS = frozenset({E2, E3, IF, MW})  # released only by the operator (thesis: E2, E3)

#: Thresholds of the check: every area distinct (d_evasion < d_footstep < d_scale < d_track).
TH = Thresholds(
    d_stop=0.5,
    d_evasion=1.2,
    d_footstep=1.5,
    d_scale=2.0,
    d_track=3.0,
    r_fall_low=0.3,
    r_fall_high=0.7,
    l_battery_low=0.15,
)
STANDSTILL_SPEED = 0.05  # m/s
CONFIG = SupervisorConfig(
    thresholds=TH,
    limits=InputLimits(timeout=1.0),
    standstill_timeout=0.0,
    standstill_speed=STANDSTILL_SPEED,
)
T0 = 100.0  # time of a loaded memory, s
DT = 0.25  # period of a tick, s (exact in binary)
T_STALE = T0 + 2.0  # a sample after a gap longer than the input timeout

UPPER, LOWER = KinematicChain.LEFT_ARM, KinematicChain.LEFT_LEG

DOMAINS: dict[str, tuple[Any, ...]] = {
    "d": (0.3, 0.5, 0.8, 1.2, 1.35, 1.5, 1.75, 2.0, 2.5, 3.0, 5.0),
    "rate": (-0.5, 0.0, 0.5),
    "r": (0.1, 0.3, 0.5, 0.7, 0.9),
    "b": (0.05, 0.15, 0.9),
    "contact": ((False, None), (True, UPPER), (True, LOWER), (True, None)),
    "f_cs": (False, True),
    "task": tuple(TaskKind),
    "release": (None, ID, M, L),
    "f_ev": (True, False),
    "ap": (False, True),
    "ce": (False, True),
    "fa": (False, True),
    "speed": (0.0, STANDSTILL_SPEED, 0.5),
    "margin": (None, -0.1, 0.0, 0.1),
}
#: Default of an input outside the product (the value that provokes the most behaviors).
DEFAULT: dict[str, Any] = {
    "d": 5.0,
    "rate": -0.5,
    "r": 0.1,
    "b": 0.9,
    "contact": (False, None),
    "f_cs": True,
    "task": TaskKind.NONE,
    "release": None,
    "f_ev": True,
    "ap": False,
    "ce": False,
    "fa": False,
    "speed": 0.0,
    "margin": None,
}
#: The inputs the thesis reads in each state (their product is enumerated).
RELEVANT: dict[RobotState, tuple[str, ...]] = {
    ID: ("d", "rate", "r", "b", "contact", "f_cs", "task", "ce"),
    M: ("d", "r", "b", "contact", "f_cs", "task", "ce"),
    L: ("d", "r", "b", "contact", "f_ev", "task", "fa"),
    F: ("d", "r", "b", "contact", "release"),
    S: ("d", "r", "b", "contact", "release", "speed"),
}
#: Inputs one condition reads together, varied together where they are not in the product
#: (the early evasion trigger: a predicted approach and a feasible maneuver).
PAIRS: tuple[tuple[str, ...], ...] = (("ap", "f_ev"),)
#: A stop with the protective separation latched reads its margin (its release).
PROTECTIVE_RELEVANT = ("margin",)
#: While stopping, the release condition of the interrupted behavior is read too (resumption).
RESUMED: dict[Behavior | None, tuple[str, ...]] = {None: (), EV: ("f_ev", "ap"), AC: ("ce",)}
#: In falling and stopping only r_fall_high is read: r_fall at r_fall_low, at and above the high.
OVERRIDE_R = (0.3, 0.7, 0.9)

#: Faults: each corrupts one field of an otherwise valid sample (``held``: the channel whose
#: held value the supervisor falls back on).
FAULTS: dict[str, tuple[str, Any]] = {
    "d_uo NaN": ("d_uo", math.nan),
    "d_uo str": ("d_uo", "far"),
    "d_uo bool": ("d_uo", True),
    "r_fall list": ("r_fall", [0.1]),
    "l_battery dict": ("l_battery", {}),
    "l_battery out of range": ("l_battery", 1.5),
    "d_uo_rate NaN": ("d_uo_rate", math.nan),
    "f_uc missing": ("f_uc", None),
    "f_evasion str": ("f_evasion", "yes"),
    "approach_predicted missing": ("approach_predicted", None),
    "f_cs missing": ("f_cs", None),
    "operator release falling": ("operator_release", F),
    "task str": ("task", "walk"),
    "robot_speed NaN": ("robot_speed", math.nan),
    "separation_margin NaN": ("separation_margin", math.nan),
    "stale sample": ("timestamp", T_STALE),
    "timestamp not increasing": ("timestamp", T0),
}
HELD_D = (0.3, 0.5, 1.35, 5.0)
HELD_R = (0.1, 0.7, 0.9)
HELD_B = (0.05, 0.9)


@dataclass(frozen=True, slots=True)
class Input:
    """One abstract input: the values, a fault (``None``: none) and the held values
    (d_uo m, r_fall, l_battery) the monitor falls back on for a faulty channel."""

    d: float
    rate: float
    r: float
    b: float
    contact: tuple[bool, KinematicChain | None]
    f_cs: bool
    task: TaskKind
    release: RobotState | None
    f_ev: bool
    ap: bool
    ce: bool
    fa: bool
    speed: float
    margin: float | None = None
    fault: str | None = None
    held: tuple[float, float, float] = (5.0, 0.1, 0.9)

    def sample(self, t: float) -> SafetyInputs:
        """The concrete sample at time ``t`` (s)."""
        f_uc, chain = self.contact
        x = SafetyInputs(
            timestamp=t,
            d_uo=self.d,
            r_fall=self.r,
            l_battery=self.b,
            f_cs=self.f_cs,
            f_uc=f_uc,
            contact_chain=chain,
            task=self.task,
            operator_release=self.release,
            f_evasion=self.f_ev,
            approach_predicted=self.ap,
            d_uo_rate=self.rate,
            contact_established=self.ce,
            footsteps_adapted=self.fa,
            robot_speed=self.speed,
            separation_margin=self.margin,
        )
        if self.fault is not None:
            name, value = FAULTS[self.fault]
            x = replace(x, **{name: value})
        return x

    def describe(self) -> str:
        f_uc, chain = self.contact
        text = (
            f"d_uo={self.d} rate={self.rate} r_fall={self.r} l_battery={self.b} "
            f"f_uc={f_uc}{'/' + chain.value if chain else ''} f_cs={self.f_cs} "
            f"task={self.task.value} release={self.release.value if self.release else None} "
            f"f_evasion={self.f_ev} approach_predicted={self.ap} "
            f"contact_established={self.ce} footsteps_adapted={self.fa} "
            f"speed={self.speed} separation_margin={self.margin}"
        )
        if self.fault is not None:
            text += f" FAULT {self.fault} (held d_uo, r_fall, l_battery = {self.held})"
        return text

    @property
    def corrupted(self) -> str | None:
        """The field this input's fault corrupts, ``None`` if valid."""
        return None if self.fault is None else FAULTS[self.fault][0]


@dataclass(frozen=True, slots=True)
class Effective:
    """What the thesis conditions read in one abstract input (a faulty field replaced by the
    held value, or by "no information" for flags, commands and optional quantities)."""

    d: float
    r: float
    b: float
    fault: bool
    f_uc: bool
    chain: KinematicChain | None
    f_cs: bool
    f_ev: bool
    ap: bool
    ce: bool
    fa: bool
    rate_negative: bool
    speed: float
    speed_known: bool  # a faulty speed reads as 0 (no motion while stopped) but is unknown
    release: RobotState | None
    present: frozenset[StopEvent]
    discarded: bool
    margin: float | None  # None: not monitored (or a faulty value, read as unknown)

    @staticmethod
    def of(x: Input) -> Effective:
        discarded = x.fault == "timestamp not increasing"
        bad = x.corrupted

        def ok(name: str) -> bool:
            return not discarded and bad != name

        d = x.held[0] if not ok("d_uo") else x.d
        r = x.held[1] if not ok("r_fall") else x.r
        b = x.held[2] if not ok("l_battery") else x.b
        f_uc = x.contact[0] and ok("f_uc")
        present = set()
        if d < TH.d_stop:
            present.add(E1)
        if f_uc:
            present.add(E2)
        if b < TH.l_battery_low:
            present.add(E3)
        if x.fault is not None:
            present.add(IF)
        return Effective(
            d=d,
            r=r,
            b=b,
            fault=x.fault is not None,
            f_uc=f_uc,
            chain=x.contact[1] if f_uc and ok("contact_chain") else None,
            f_cs=x.f_cs and ok("f_cs"),
            f_ev=x.f_ev or not ok("f_evasion"),
            ap=x.ap and ok("approach_predicted"),
            ce=x.ce and ok("contact_established"),
            fa=x.fa and ok("footsteps_adapted"),
            rate_negative=ok("d_uo_rate") and x.rate < 0.0,
            speed=x.speed if ok("robot_speed") else 0.0,
            speed_known=ok("robot_speed"),
            release=x.release if ok("operator_release") else None,
            present=frozenset(present),
            discarded=discarded,
            margin=x.margin if ok("separation_margin") else None,
        )


Key = tuple[Any, ...]
INITIAL: Key = ("initial",)  # a new supervisor: no sample received yet


def key_of(snap: SupervisorState) -> Key:
    """The memory key (see the module docstring) of a snapshot."""
    stop = snap.stop
    stop_key = (
        None
        if stop is None
        else (
            stop.events,
            stop.action,
            stop.previous_state,
            stop.previous_behavior,
            stop.previous_return,
            stop.compliant_chain,
        )
    )
    return (snap.state, snap.behaviors, snap.holding_return, stop_key)


def inputs_for(memory: SupervisorState, reduced: bool = False) -> list[Input]:
    """The abstract inputs tried from ``memory``: the product over the inputs relevant in its
    state, every other input one at a time, and the faults."""
    domains = dict(REDUCED_DOMAINS if reduced else DOMAINS)
    state = memory.state
    relevant = RELEVANT[state]
    if state is S:
        assert memory.stop is not None
        relevant += RESUMED[memory.stop.previous_behavior]
        if PR in memory.stop.events:
            relevant += PROTECTIVE_RELEVANT
    if state is S or state is F:
        domains["r"] = OVERRIDE_R
        if reduced:
            domains.update(REDUCED_OVERRIDE)
    if state is F:
        domains["release"] = DOMAINS["release"]  # every release of a fall, also when reduced
    base = {name: DEFAULT[name] for name in DOMAINS}
    out: list[Input] = []
    seen: set[Input] = set()

    def add(values: dict[str, Any], **extra: Any) -> None:
        inp = Input(**values, **extra)
        if inp not in seen:
            seen.add(inp)
            out.append(inp)

    for combo in itertools.product(*(domains[name] for name in relevant)):
        values = dict(base)
        values.update(zip(relevant, combo, strict=True))
        add(values)
    for name in DOMAINS:
        if name in relevant:
            continue
        for value, d, task in itertools.product(DOMAINS[name], DOMAINS["d"], DOMAINS["task"]):
            add({**base, name: value, "d": d, "task": task})
    for pair in PAIRS:  # inputs read together, varied together
        if set(pair) <= set(relevant):
            continue
        for values, d in itertools.product(
            itertools.product(*(DOMAINS[name] for name in pair)), DOMAINS["d"]
        ):
            add({**base, **dict(zip(pair, values, strict=True)), "d": d})
    # Faults: the held values are those of the last valid sample, taken equal to the values
    # given in this one (so the effective d_uo, r_fall, l_battery are the same whichever
    # channel is corrupted), over the inputs a stop reads.
    fault_domains = REDUCED_FAULT_DOMAINS if reduced else FAULT_DOMAINS
    for fault in FAULTS:
        for combo in itertools.product(*fault_domains.values()):
            values = dict(base)
            values.update(zip(fault_domains, combo, strict=True))
            add(values, fault=fault, held=(values["d"], values["r"], values["b"]))
    return out


FAULT_DOMAINS: dict[str, tuple[Any, ...]] = {
    "d": (0.3, 0.5, 1.35, 5.0),
    "r": (0.5, 0.7, 0.9),
    "b": (0.05, 0.9),
    "release": (None, ID, L),
    "contact": ((False, None), (True, UPPER)),
}
REDUCED_FAULT_DOMAINS: dict[str, tuple[Any, ...]] = {
    "d": (0.3, 5.0),
    "r": (0.7, 0.9),
    "b": (0.05, 0.9),
    "release": (None, ID),
    "contact": ((True, UPPER),),
}


#: The default suite's domains: fewer values where the full domain has one the reduced
#: search reaches through another state (an unknown contact chain, the second locomotion
#: task, a rate of 0, the standstill speed itself, the manipulation release except from
#: falling), and in falling and stopping (:data:`REDUCED_OVERRIDE`) only the values a stop or
#: a fall reads.
REDUCED_DOMAINS: dict[str, tuple[Any, ...]] = {
    **DOMAINS,
    "rate": (-0.5, 0.5),
    "contact": ((False, None), (True, UPPER), (True, LOWER)),
    "task": (TaskKind.NONE, TaskKind.MANIPULATION, TaskKind.WALKING_GOAL),
    "release": (None, ID, L),
    "speed": (0.0, 0.5),
}
REDUCED_OVERRIDE: dict[str, tuple[Any, ...]] = {
    "b": (0.05, 0.9),
    "contact": ((False, None), (True, UPPER)),
}


# --------------------------------------------------------------------------- properties
class Violation(AssertionError):
    """A safety property failed on an edge."""


def scale_law(d: float) -> float:
    """sec. 4.4 scaling area, linear from 0 at d_stop to 1 at d_scale (scale_floor 0)."""
    return min(1.0, max(0.0, (d - TH.d_stop) / (TH.scale_distance - TH.d_stop)))


EDGES_BY_BEHAVIOR: dict[Behavior | None, frozenset[tuple[RobotState, RobotState]]] = {
    SF: frozenset({(ID, F), (M, F), (L, F), (S, F), (F, ID), (F, M), (F, L)}),
    ES: frozenset({(ID, S), (M, S), (L, S), (S, ID), (S, M), (S, L), (F, S)}),
    EV: frozenset({(ID, L), (L, ID)}),
    AC: frozenset({(ID, M), (M, ID)}),
    None: frozenset((a, b) for a in OPS for b in OPS if a is not b),
}
BEHAVIOR_STATES = (("tr", (ID,)), ("fs", (L,)), ("sc", (M, L)), ("ev", (L,)), ("ac", (M,)))
PROACTIVE = ("tr", "fs", "sc", "ev", "ac")
NAME = {"tr": "visual tracking", "fs": "footstep adaptation", "sc": "scaling", "ev": "evasion"}
NAME["ac"] = "add contact"
REQUEST_OF = {
    TR: HeadTarget,
    FS: FootstepAdaptationRequest,
    SC: ScaleRequest,
    EV: EvasionRequest,
    AC: AddContactRequest,
    SF: SafeFallRequest,
    ES: StopRequest,
}


@dataclass(frozen=True, slots=True)
class Active:
    """Which behaviors a set holds (membership tests on enums are slow in the search loop)."""

    sf: bool
    es: bool
    ev: bool
    ac: bool
    tr: bool
    fs: bool
    sc: bool
    count: int
    requests: tuple[str, ...]


_ACTIVE: dict[frozenset[Behavior], Active] = {}


def active(behaviors: frozenset[Behavior]) -> Active:
    """:class:`Active` of ``behaviors`` (cached)."""
    found = _ACTIVE.get(behaviors)
    if found is None:
        found = _ACTIVE[behaviors] = Active(
            SF in behaviors,
            ES in behaviors,
            EV in behaviors,
            AC in behaviors,
            TR in behaviors,
            FS in behaviors,
            SC in behaviors,
            len(behaviors),
            tuple(sorted(REQUEST_OF[b].__name__ for b in behaviors)),
        )
    return found


def check_edge(
    pre: SupervisorState,
    e: Effective,
    out: Any,
    post: SupervisorState,
    t: float,
    new_fault: bool = True,
) -> None:
    """Every property of ch. 4 on one edge; raises :class:`Violation` naming the first broken.

    ``pre`` / ``post``: the memory before / after the tick; ``e``: the effective input; ``out``:
    the tick's SupervisorOutput; ``t``: the tick time, s; ``new_fault``: the previous tick
    had no fault (a fault of this tick must then be logged, once).
    """
    d, r, fault, chain = e.d, e.r, e.fault, e.chain
    f_ev, f_cs, speed, release, present = e.f_ev, e.f_cs, e.speed, e.release, e.present
    p, q = pre.state, post.state
    P, A = active(pre.behaviors), active(post.behaviors)

    def need(ok: bool, name: str) -> None:
        if not ok:
            raise Violation(name)

    # Input faults are reported, never raised (the tick returned).
    need(bool(out.faults) == fault, "an input fault is reported exactly when an input is bad")
    need(out.state is q and out.behaviors == post.behaviors, "output reports the memory")

    # Behaviors only in their own states; the override behaviors exactly in theirs.
    need((A.sf) == (q is F), "safe fall is active exactly in falling")
    need((A.es) == (q is S), "emergency stop is active exactly in stopping")
    if q is F or q is S:
        need(A.count == 1, "no proactive behavior while falling or stopping")
    for name, states in BEHAVIOR_STATES:
        if getattr(A, name):
            need(q in states, f"{NAME[name]} only in {sorted(s.value for s in states)}")

    # Safe fall: any state, r_fall > r_fall_high; left only by the operator.
    if r > TH.r_fall_high:
        need(q is F, "r_fall > r_fall_high leads to falling from any state")
    if q is F and p is not F:
        need(r > TH.r_fall_high, "no fall without r_fall > r_fall_high")
    operator_may_release = release in OPS and not fault and r <= TH.r_fall_high
    if p is F and q is not F:
        need(operator_may_release, "falling is left only by the operator")
    if p is F and operator_may_release:
        need(
            q is (S if present else release),
            "a fall release goes to the operator's state, "
            "or to stopping if a stop condition is present",
        )

    add_contact_trigger = p in (ID, M) and TH.r_fall_low < r < TH.r_fall_high and f_cs

    # The protective separation (ISO/TS 15066) stops a moving robot: walking or manipulating,
    # not evading (the evasion has its own test, f_evasion).
    margin = e.margin
    if margin is not None and margin < 0.0 and p in (M, L) and not P.ev:
        present = present | {PR}

    # Emergency stop: E1/E2/E3 (and faults) imply stopping or falling in the same tick.
    if present:
        need(q in (S, F), "a stop condition present leads to stopping or falling, same tick")
    thesis_trigger = p is ID and TH.d_stop < d < TH.d_evasion and e.rate_negative
    # The early trigger: an approach predicted that a feasible maneuver avoids.
    predicted_trigger = p is ID and TH.d_stop < d < TH.d_track and e.ap and f_ev
    evasion_trigger = thesis_trigger or predicted_trigger
    # Add contact is tried first (docs/supervisor.md); it is not re-triggered once established.
    add_contact_first = add_contact_trigger and not e.ce
    # An evasion known to be infeasible: active, or about to start (no stop condition first).
    infeasible = not f_ev and (P.ev or (thesis_trigger and not add_contact_first and not present))
    if q is S and p is not S:
        need(bool(present) or infeasible, "no stop without a stop condition")
        expected = set(present)
        if infeasible:
            expected.add(EI)
        assert post.stop is not None
        need(post.stop.events == expected, "a new stop latches exactly the events present")
        before = release if p is F else p
        need(post.stop.previous_state is before, "the stop remembers the state before it")
        if before is ID:
            action = StopAction.A2 if E2 in expected else StopAction.A1
        else:
            action = StopAction.A3 if before is M else StopAction.A4
        need(post.stop.action is action, "stop action A1-A4 from the state before the stop")
        if action is StopAction.A2:
            upper = chain if chain is not None and chain.is_upper_body else None
            need(post.stop.compliant_chain is upper, "A2: the contacted upper-body chain")
        need(
            post.stop.previous_behavior is (EV if P.ev else AC if P.ac else None),
            "the stop remembers the interrupted evasion / add contact",
        )
    if p is S and q is S:
        assert pre.stop is not None and post.stop is not None
        now = set(present)  # (the protective separation triggers only while moving)
        if speed > STANDSTILL_SPEED:
            now.add(MW)
        low = pre.stop.events | now
        resume_infeasible = (
            pre.stop.previous_behavior is EV and not f_ev and not now and E1 in pre.stop.events
        )
        high = low | ({EI} if resume_infeasible else set())
        need(low <= post.stop.events <= high, "latched events accumulate, each with a cause")
        need(
            post.stop.previous_state is pre.stop.previous_state,
            "the state before the stop is kept",
        )
        added = post.stop.events - pre.stop.events
        stands = pre.stop.previous_state is ID or (
            pre.stop.previous_state is L and e.speed_known and speed <= STANDSTILL_SPEED
        )
        if stands and E2 in added:
            need(post.stop.action is StopAction.A2, "E2 latched while standing stopped: A2")
            upper = chain if chain is not None and chain.is_upper_body else None
            need(post.stop.compliant_chain is upper, "A2: the contacted upper-body chain")
        else:
            need(post.stop.action is pre.stop.action, "the stop action is kept")
    if p is S and q is not S and q is not F:
        assert pre.stop is not None
        latched = pre.stop.events
        need(not present and speed <= STANDSTILL_SPEED, "no release while a stop condition holds")
        if PR in latched:
            need(
                margin is None or margin > 0.0,
                "a protective-separation stop is released only once the margin is positive",
            )
        if latched & OPERATOR_EVENTS:
            need(q is release, "E2/E3/fault/motion stops are released only by the operator")
        elif q is not release:
            if EI in latched:
                need(d > TH.d_evasion and q is ID, "evasion-infeasible stop: to idle, d > d_ev")
            if E1 in latched:
                need(d > TH.d_stop, "E1 released only when d_uo > d_stop")
    auto = pre.stop.events if p is S and pre.stop is not None else None
    if auto == frozenset({E1}) or auto == frozenset({PR}):
        assert pre.stop is not None
        cleared = d > TH.d_stop if auto == frozenset({E1}) else margin is None or margin > 0.0
        if cleared and not present and speed <= STANDSTILL_SPEED and r <= TH.r_fall_high:
            stop = pre.stop
            expected_state = stop.previous_state
            if stop.previous_behavior is EV and d > TH.d_evasion and not e.ap:
                expected_state = ID
            elif stop.previous_behavior is EV and not f_ev:
                expected_state = S
            elif stop.previous_behavior is AC and e.ce:
                expected_state = stop.previous_return
            need(
                q is expected_state,
                "E1 (d_uo > d_stop) or the protective separation (margin > 0) released, "
                "to the previous state",
            )

    # Proactive behaviors: active only between trigger and release.
    release_holds = (
        d > TH.d_track,
        d > TH.d_footstep or e.fa,
        d > TH.scale_distance,
        (d > TH.d_evasion and not e.ap) or not f_ev,
        e.ce,
    )
    resumed = pre.stop.previous_behavior if p is S and pre.stop is not None else None
    trigger = (
        TH.d_evasion < d < TH.d_track,
        d < TH.d_footstep,
        d < TH.scale_distance,
        evasion_trigger or resumed is EV,
        add_contact_trigger or resumed is AC,
    )
    for i, name in enumerate(PROACTIVE):
        if getattr(A, name):
            need(not release_holds[i], f"{NAME[name]} inactive once released")
            if not getattr(P, name):
                need(trigger[i], f"{NAME[name]} starts only on its trigger")
        elif getattr(P, name) and q is p and q is not F and q is not S:
            need(release_holds[i], f"{NAME[name]} stays active until its release")
    if q is ID and TH.d_evasion < d < TH.d_track:
        need(A.tr, "idle in the tracking area: visual tracking")
    if q is L and d < TH.d_footstep and not e.fa:
        need(A.fs, "locomotion below d_footstep, not adapted: adaptation")
    if q in (M, L) and d < TH.scale_distance:
        need(A.sc, "manipulation / locomotion below d_scale: scaling")
    if P.ev and not A.ev and q not in (F, S):
        need(
            q is ID and d > TH.d_evasion and not e.ap,
            "evasion is released to idle when d_uo > d_evasion and no approach is predicted",
        )
    if P.ev and q is not F and not f_ev:
        need(q is S, "f_evasion = FALSE invokes the emergency stop")
    if P.ac and not A.ac and q not in (F, S):
        need(e.ce and q is pre.holding_return, "add contact returns to its initial state")
    if A.ev:
        need(post.holding_return is ID, "evasion returns to idle")
    if A.ac and not P.ac and p in (ID, M):
        need(post.holding_return is p, "add contact returns to the state it started from")
    if A.ev and not P.ev and p is ID:
        need(q is L, "evasion: locomotion during the maneuver")

    # Requests: one per active behavior; the scale factor follows the law while scaling.
    need(
        tuple(sorted(type(req).__name__ for req in out.requests)) == A.requests,
        "one request per active behavior",
    )
    if A.sc:
        need(abs(out.scale_factor - scale_law(d)) < 1e-12, "scale factor follows the law")
    else:
        need(out.scale_factor == 1.0, "scale factor 1 unless scaling")

    # Log: exactly one state-change event per state change, on an edge of ch. 4.
    changes = [event for event in out.events if event.kind is EventKind.STATE_CHANGED]
    if p is q:
        need(not changes, "no state-change event without a state change")
    else:
        need(len(changes) == 1, "exactly one state-change event per state change")
        (event,) = changes
        need((event.from_state, event.to_state) == (p, q), "the event names the edge")
        need(event.time == t, "the event carries the tick time")
        need(
            (p, q) in EDGES_BY_BEHAVIOR.get(event.behavior, frozenset()),
            "the edge belongs to the behavior that caused it",
        )
    if fault and new_fault:
        need(
            sum(event.kind is EventKind.FAULT_DETECTED for event in out.events) == 1,
            "a new input fault is logged once",
        )


# ------------------------------------------------------------------------------ search
@dataclass
class Result:
    """Counts of a model check: memories, edges, seconds; the states reached per family."""

    memories: int
    edges: int
    seconds: float
    keys: set[Key] = field(default_factory=set)
    transitions: set[tuple[RobotState, RobotState, Behavior | None]] = field(default_factory=set)


def model_check(
    factory: Callable[[SupervisorConfig], Any] | None = None,
    *,
    reduced: bool = False,
    max_memories: int = 100_000,
) -> Result:
    """Breadth-first search from the initial memory; raises :class:`Violation` with the
    shortest input sequence to the first edge that breaks a property.

    Args:
        factory: builds a supervisor from a config (default: ``SafetySupervisor``; the
            mutation test passes mutated classes).
        reduced: the smaller input domains of the default suite (:data:`REDUCED_DOMAINS`).
        max_memories: a bound on the search, raising if exceeded.
    """
    if factory is None:
        from coexistence.safety import SafetySupervisor

        factory = SafetySupervisor
    started = time.perf_counter()
    parent: dict[Key, tuple[Key, Input] | None] = {INITIAL: None}
    memories: dict[Key, SupervisorState] = {INITIAL: SupervisorState()}
    queue: deque[Key] = deque([INITIAL])
    cache: dict[Any, list[tuple[Input, Effective, SafetyInputs, float]]] = {}
    edges = 0
    transitions: set[tuple[RobotState, RobotState, Behavior | None]] = set()
    sup = factory(CONFIG)
    while queue:
        key = queue.popleft()
        pre = memories[key]
        which = (pre.state, pre.stop.previous_behavior if pre.stop is not None else None)
        cases = cache.get(which)
        if cases is None:
            cases = cache[which] = [
                (x, Effective.of(x), x.sample(tick_time(x)), tick_time(x))
                for x in inputs_for(pre, reduced)
            ]
        first = key == INITIAL
        for x, e, sample, t in cases:
            if first:
                if x.fault == "timestamp not increasing" or x.fault == "stale sample":
                    continue  # no previous sample: neither is a fault on the first one
                sup = factory(CONFIG)
                monitor = sup._monitor
                monitor.d_uo, monitor.r_fall, monitor.l_battery = x.held
                sample = replace(sample, timestamp=T0)
                t = T0
            else:
                load(sup, pre, x.held)
            try:
                out = sup.tick(sample)
                post = sup.snapshot()
                check_edge(pre, e, out, post, t)
            except Exception as error:  # a property, or the tick raised
                raise Violation(trace(parent, memories, key, x, error)) from error
            edges += 1
            if post.state is not pre.state:
                for event in out.events:
                    if event.kind is EventKind.STATE_CHANGED:
                        transitions.add((event.from_state, event.to_state, event.behavior))
            post_key = key_of(post)
            if post_key not in parent:
                parent[post_key] = (key, x)
                memories[post_key] = replace(
                    post,
                    time=T0,
                    stop=None if post.stop is None else replace(post.stop, started_at=T0),
                )
                queue.append(post_key)
                if len(parent) > max_memories:
                    raise Violation(f"more than {max_memories} memories")
    keys = set(parent) - {INITIAL}
    return Result(len(parent), edges, time.perf_counter() - started, keys, transitions)


def tick_time(x: Input) -> float:
    """The timestamp of ``x`` after a memory loaded at T0, s."""
    if x.fault == "stale sample":
        return T_STALE
    if x.fault == "timestamp not increasing":
        return T0
    return T0 + DT


def load(sup: Any, memory: SupervisorState, held: tuple[float, float, float]) -> None:
    """Put ``sup`` in ``memory`` at T0, the monitor holding ``held`` (d_uo, r_fall, l_battery)
    as the last valid values, received at T0 (reads the monitor's private fields)."""
    sup.restore(memory)
    sup._log.clear()
    monitor = sup._monitor
    monitor.d_uo, monitor.r_fall, monitor.l_battery = held
    monitor._last_d_uo_t = monitor._last_r_fall_t = monitor._last_l_battery_t = T0


def trace(
    parent: dict[Key, tuple[Key, Input] | None],
    memories: dict[Key, SupervisorState],
    key: Key,
    x: Input,
    error: Exception,
) -> str:
    """The shortest input sequence from the initial memory to the failing edge, one line each."""
    steps: list[Input] = [x]
    keys: list[Key] = [key]
    while True:
        link = parent[keys[-1]]
        if link is None:
            break
        previous, inp = link
        steps.append(inp)
        keys.append(previous)
    steps.reverse()
    keys.reverse()
    lines = [
        f"property violated: {type(error).__name__}: {error}",
        f"shortest input sequence ({len(steps)} ticks of {DT} s):",
    ]
    for i, (k, inp) in enumerate(zip(keys, steps, strict=True)):
        m = memories[k]
        stop = f" stop {sorted(e.value for e in m.stop.events)}" if m.stop else ""
        behaviors = sorted(b.value for b in m.behaviors)
        lines.append(f"  {i + 1}. from {m.state.value} {behaviors}{stop}: {inp.describe()}")
    return "\n".join(lines)


def families(keys: set[Key]) -> Iterator[tuple[RobotState, frozenset[Behavior]]]:
    """The (state, behaviors) family of each memory."""
    for key in keys:
        yield key[0], key[1]
