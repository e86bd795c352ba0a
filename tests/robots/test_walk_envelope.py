"""The full bodies' measured walking envelope (robots/fullbody.py ``WalkEnvelope``): its
inequality, the scaling the framework loop applies to references outside it, and the shipped
campaigns that measured it (they walk exactly its boundary and half of it)."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from coexistence.campaigns.campaign_file import load_campaign
from coexistence.campaigns.episodes import expand
from coexistence.campaigns.shipped import CAMPAIGN_DIR
from coexistence.errors import ParameterError
from coexistence.robots import get_fullbody
from coexistence.robots.fullbody import WalkEnvelope

ENVELOPE = WalkEnvelope(forward=0.2, backward=0.1, lateral=0.05, turn=0.5)

speeds = st.floats(-1.0, 1.0, allow_nan=False)


def test_load_is_the_sum_of_the_three_shares() -> None:
    assert ENVELOPE.load(0.2, 0.0, 0.0) == pytest.approx(1.0)
    assert ENVELOPE.load(-0.1, 0.0, 0.0) == pytest.approx(1.0)  # backwards: its own limit
    assert ENVELOPE.load(0.1, 0.0, 0.0) == pytest.approx(0.5)
    assert ENVELOPE.load(-0.1, 0.0, 0.0) == pytest.approx(2 * ENVELOPE.load(-0.05, 0.0, 0.0))
    # 0.05 / 0.2 + 0.025 / 0.05 + 0.125 / 0.5 = 0.25 + 0.5 + 0.25
    assert ENVELOPE.load(0.05, -0.025, 0.125) == pytest.approx(1.0)
    assert ENVELOPE.load(0.0, 0.0, -0.6) == pytest.approx(1.2)
    assert math.isnan(ENVELOPE.load(math.nan, 0.0, 0.0))


@pytest.mark.parametrize("field", ["forward", "backward", "lateral", "turn"])
@pytest.mark.parametrize("value", [0.0, -0.1, math.nan])
def test_every_limit_must_be_positive(field: str, value: float) -> None:
    limits = {"forward": 0.2, "backward": 0.1, "lateral": 0.05, "turn": 0.5, field: value}
    with pytest.raises(ParameterError, match=field):
        WalkEnvelope(**limits)


@given(speeds, speeds, speeds)
def test_the_factor_scales_onto_the_boundary_and_keeps_what_is_inside(
    vx: float, vy: float, omega: float
) -> None:
    load = ENVELOPE.load(vx, vy, omega)
    factor = ENVELOPE.factor(vx, vy, omega)
    assert 0.0 < factor <= 1.0
    if load <= 1.0:
        assert factor == 1.0
    else:  # on the boundary: the shares are homogeneous of degree 1
        assert ENVELOPE.load(factor * vx, factor * vy, factor * omega) == pytest.approx(1.0)


@pytest.mark.parametrize("robot", ["nao", "jvrc1"])
def test_the_shipped_campaign_walks_the_envelope_of_the_constants(robot: str) -> None:
    """The campaign's numbers are the constants' (neither can drift from the other): every
    episode commands a point at level 1 (on the boundary) or 0.5 of the robot's envelope."""
    envelope = get_fullbody(robot).walk_envelope
    assert envelope is not None
    campaign = load_campaign(CAMPAIGN_DIR / f"walk_envelope_fullbody_{robot}.toml")
    episodes = expand(campaign)
    assert len(episodes) == 54
    for episode in episodes:
        params = episode.params
        walk = (params["commands.0.vx"], params["commands.0.vy"], params["commands.0.omega"])
        direction = (params["fx"], params["fy"], params["fo"])
        expected = params["level"] if any(direction) else 0.0
        assert envelope.load(*walk) == pytest.approx(expected, abs=1e-12)
        assert params["commands.1.vx"] == params["commands.1.omega"] == 0.0  # then it stops


@pytest.mark.parametrize("robot", ["nao", "jvrc1"])
def test_the_shipped_random_walks_stay_inside_the_envelope(robot: str) -> None:
    envelope = get_fullbody(robot).walk_envelope
    assert envelope is not None
    campaign = load_campaign(CAMPAIGN_DIR / f"walk_envelope_random_fullbody_{robot}.toml")
    loads = []
    for episode in expand(campaign):
        params = episode.params
        for i in (0, 1):
            walk = [params[f"commands.{i}.{axis}"] for axis in ("vx", "vy", "omega")]
            loads.append(envelope.load(*walk))
    assert max(loads) <= 1.0 + 1e-12
    assert max(loads) > 0.9  # the draws reach near the boundary, not only the middle


@pytest.mark.parametrize("robot", ["nao", "jvrc1"])
def test_the_shipped_stop_sweep_walks_on_the_envelope_boundary(robot: str) -> None:
    envelope = get_fullbody(robot).walk_envelope
    assert envelope is not None
    campaign = load_campaign(CAMPAIGN_DIR / f"estop_envelope_fullbody_{robot}.toml")
    episodes = expand(campaign)
    assert len(episodes) == 96
    walks = set()
    for episode in episodes:
        params = episode.params
        walk = tuple(params[f"commands.0.{axis}"] for axis in ("vx", "vy", "omega"))
        assert envelope.load(*walk) == pytest.approx(1.0, abs=1e-12)
        walks.add(walk)
    assert len(walks) == 8
