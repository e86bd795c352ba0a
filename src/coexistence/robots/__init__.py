"""Robot constants, one module per robot: :mod:`coexistence.robots.nao` (NAO-class) and
:mod:`coexistence.robots.jvrc1` (HRP-4-class). The one registry: :func:`get_robot` (gait-level
constants) and :func:`get_fullbody` (the full-body model's constants) look a robot up by name."""

from __future__ import annotations

from coexistence.errors import UnknownChoiceError
from coexistence.robots.constants import RobotConstants
from coexistence.robots.fullbody import FullBodyConstants
from coexistence.robots.jvrc1 import JVRC1, JVRC1_FULLBODY
from coexistence.robots.nao import NAO, NAO_FULLBODY

_ROBOTS: dict[str, RobotConstants] = {"nao": NAO, "jvrc1": JVRC1}
_FULLBODY: dict[str, FullBodyConstants] = {"nao": NAO_FULLBODY, "jvrc1": JVRC1_FULLBODY}


def robot_names() -> tuple[str, ...]:
    """Names accepted by :func:`get_robot` and by the ``robot`` key of scenario files."""
    return tuple(_ROBOTS)


def get_robot(name: str) -> RobotConstants:
    """The constants of robot ``name`` (one of :func:`robot_names`)."""
    if name not in _ROBOTS:
        raise UnknownChoiceError("robot", name, robot_names())
    return _ROBOTS[name]


def fullbody_names() -> tuple[str, ...]:
    """Robot names with a full-body model."""
    return tuple(_FULLBODY)


def get_fullbody(name: str) -> FullBodyConstants:
    """The full-body constants of robot ``name`` (one of :func:`fullbody_names`)."""
    if name not in _FULLBODY:
        raise UnknownChoiceError("full-body robot", name, fullbody_names())
    return _FULLBODY[name]


__all__ = [
    "FullBodyConstants",
    "RobotConstants",
    "fullbody_names",
    "get_fullbody",
    "get_robot",
    "robot_names",
]
