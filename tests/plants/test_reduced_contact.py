"""Person contact on the reduced model: f_uc (E2) exactly when the discs overlap."""

from __future__ import annotations

import numpy as np
import pytest

from coexistence.errors import ParameterError
from coexistence.gait.lipm import LipState
from coexistence.plants.reduced import PeopleContact, ReducedModelRobot
from coexistence.robots.nao import NAO


def _robot(people: PeopleContact | None) -> ReducedModelRobot:
    return ReducedModelRobot(NAO.lip, NAO.mass, LipState.at_rest([0.0, 0.0]), people=people)


def _walker(t: float) -> np.ndarray:
    """A person of radius 0.25 m walking from (1, 0) to the robot at 0.5 m/s."""
    return np.array([[1.0 - 0.5 * t, 0.0]])


@pytest.mark.parametrize(("t", "touching"), [(0.0, False), (1.18, False), (1.22, True)])
def test_contact_when_the_discs_overlap(t: float, touching: bool) -> None:
    """Contact at centre distance < 0.25 + 0.15 = 0.4 m, i.e. after t = 1.2 s."""
    robot = _robot(PeopleContact(_walker, np.array([0.25]), robot_radius=0.15))
    robot._time = t  # the time the plant has been advanced to
    sensed = robot.contact()
    assert sensed is not None
    assert sensed.f_uc is touching
    assert sensed.chain is None


def test_absent_people_and_no_people() -> None:
    absent = PeopleContact(lambda t: np.full((1, 2), np.nan), np.array([0.25]), 0.15)
    sensed = _robot(absent).contact()
    assert sensed is not None and not sensed.f_uc
    assert _robot(None).contact() is None


def test_bad_people_are_refused() -> None:
    with pytest.raises(ParameterError):
        PeopleContact(_walker, np.array([0.25]), robot_radius=0.0)
    with pytest.raises(ParameterError):
        PeopleContact(_walker, np.array([-0.1]), robot_radius=0.15)
