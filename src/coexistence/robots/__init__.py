"""Robot constants, one module per robot: :mod:`coexistence.robots.nao` (NAO-class) and
:mod:`coexistence.robots.jvrc1` (HRP-4-class). :func:`get_robot` looks a robot up by name."""

from __future__ import annotations

from coexistence.errors import UnknownChoiceError
from coexistence.robots.constants import RobotConstants


def robot_names() -> tuple[str, ...]:
    """Names accepted by :func:`get_robot` and by the ``robot`` key of scenario files."""
    return ("nao", "jvrc1")


def get_robot(name: str) -> RobotConstants:
    """The constants of robot ``name`` (one of :func:`robot_names`)."""
    if name == "nao":
        from coexistence.robots.nao import NAO

        return NAO
    if name == "jvrc1":
        from coexistence.robots.jvrc1 import JVRC1

        return JVRC1
    raise UnknownChoiceError("robot", name, robot_names())


__all__ = ["RobotConstants", "get_robot", "robot_names"]
