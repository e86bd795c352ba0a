"""The safety supervisor of thesis ch. 4: states, behaviors, thresholds, and their guarantees.

A plain library object, independent of any simulator or gait code::

    from coexistence.safety import SafetyInputs, SafetySupervisor, TaskKind

    supervisor = SafetySupervisor()
    out = supervisor.tick(SafetyInputs(timestamp=0.0, d_uo=5.0, r_fall=0.0, l_battery=1.0))
    out.state, out.behaviors, out.requests, out.events
"""

from coexistence.safety.config import SupervisorConfig
from coexistence.safety.distance_rate import DistanceRateEstimator
from coexistence.safety.events import Cause, EventKind, SupervisorEvent
from coexistence.safety.input_monitor import (
    FaultKind,
    InputChannel,
    InputFault,
    InputLimits,
    InputMonitor,
)
from coexistence.safety.inputs import (
    ContactSurface,
    KinematicChain,
    SafetyInputs,
    TaskKind,
    UnexpectedObject,
    nearest_moving,
)
from coexistence.safety.requests import (
    AddContactRequest,
    EvasionRequest,
    FootstepAdaptationRequest,
    HeadTarget,
    Request,
    SafeFallRequest,
    ScaleRequest,
    StopRequest,
)
from coexistence.safety.script import (
    ScriptEvent,
    SupervisorScript,
    Timeline,
    TimelineSample,
    run_script,
)
from coexistence.safety.separation import (
    DEFAULT_HUMAN_SPEED,
    SeparationParameters,
    SeparationTerms,
    protective_separation_distance,
    separation_terms,
)
from coexistence.safety.states import (
    OPERATIONAL_STATES,
    OPERATOR_RELEASED_EVENTS,
    OVERRIDE_BEHAVIORS,
    PROACTIVE_BEHAVIORS,
    STATE_HOLDING_BEHAVIORS,
    Behavior,
    RobotState,
    StopAction,
    StopEvent,
)
from coexistence.safety.supervisor import (
    SafetySupervisor,
    StopStatus,
    SupervisorOutput,
    SupervisorState,
    scale_factor,
    stop_action,
)
from coexistence.safety.thresholds import Thresholds
from coexistence.safety.transitions import (
    BEHAVIOR_TRANSITIONS,
    FALL_RELEASE_INTO_STOP,
    FIG_4_2_TRANSITIONS,
    TASK_TRANSITIONS,
    is_allowed,
)

__all__ = [
    "BEHAVIOR_TRANSITIONS",
    "DEFAULT_HUMAN_SPEED",
    "FALL_RELEASE_INTO_STOP",
    "FIG_4_2_TRANSITIONS",
    "OPERATIONAL_STATES",
    "OPERATOR_RELEASED_EVENTS",
    "OVERRIDE_BEHAVIORS",
    "PROACTIVE_BEHAVIORS",
    "STATE_HOLDING_BEHAVIORS",
    "TASK_TRANSITIONS",
    "AddContactRequest",
    "Behavior",
    "Cause",
    "ContactSurface",
    "DistanceRateEstimator",
    "EvasionRequest",
    "EventKind",
    "FaultKind",
    "FootstepAdaptationRequest",
    "HeadTarget",
    "InputChannel",
    "InputFault",
    "InputLimits",
    "InputMonitor",
    "KinematicChain",
    "Request",
    "RobotState",
    "SafeFallRequest",
    "SafetyInputs",
    "SafetySupervisor",
    "ScaleRequest",
    "ScriptEvent",
    "SeparationParameters",
    "SeparationTerms",
    "StopAction",
    "StopEvent",
    "StopRequest",
    "StopStatus",
    "SupervisorConfig",
    "SupervisorEvent",
    "SupervisorOutput",
    "SupervisorScript",
    "SupervisorState",
    "TaskKind",
    "Thresholds",
    "Timeline",
    "TimelineSample",
    "UnexpectedObject",
    "is_allowed",
    "nearest_moving",
    "protective_separation_distance",
    "run_script",
    "scale_factor",
    "separation_terms",
    "stop_action",
]
