"""The framework loop scales an operator's walking reference into the body's walking envelope
(``WalkingSettings.walk_envelope``, the full body's measured limit) before the IS-MPC sees it,
keeping its direction, and warns once; inside the envelope the reference is untouched."""

from __future__ import annotations

import dataclasses
import logging

import pytest

from coexistence.robots.fullbody import WalkEnvelope
from coexistence.sim.build import build_run
from coexistence.sim.runner import _tick
from coexistence.sim.scenario import parse_scenario, robot_of

#: 0.1 m/s and 0.3 rad/s: 0.1 / 0.1 + 0.3 / 0.6 = 1.5 times this envelope
ENVELOPE = WalkEnvelope(forward=0.1, backward=0.05, lateral=0.05, turn=0.6)

SCENARIO = {
    "scenario": {"name": "envelope", "robot": "nao", "duration": 1.5},
    "gait": {"generator": "ismpc"},
    "commands": [{"time": 0.0, "vx": 0.1, "omega": 0.3}],
}


def _references(envelope: WalkEnvelope | None) -> list[tuple[float, float, float]]:
    scenario = parse_scenario(SCENARIO, source="envelope test")
    setup = build_run(scenario, robot_of(scenario))
    assert setup.loop.walking is not None
    setup.loop.walking = dataclasses.replace(setup.loop.walking, walk_envelope=envelope)
    ticks, *_ = _tick(setup, scenario, None)
    return [(k.reference.vx, k.reference.vy, k.reference.omega) for k in ticks]


def test_a_reference_outside_the_envelope_reaches_the_gait_scaled_onto_it(caplog) -> None:
    with caplog.at_level(logging.WARNING, logger="coexistence"):
        scaled = _references(ENVELOPE)
    assert _references(None)[-1] == pytest.approx((0.1, 0.0, 0.3))  # the reduced model's own
    vx, vy, omega = scaled[-1]
    assert (vx, vy, omega) == pytest.approx((0.1 / 1.5, 0.0, 0.3 / 1.5))
    assert ENVELOPE.load(vx, vy, omega) == pytest.approx(1.0)
    assert all(ENVELOPE.load(*r) <= 1.0 + 1e-12 for r in scaled)
    warnings = [r for r in caplog.records if "walking envelope" in r.getMessage()]
    assert len(warnings) == 1  # once per walk, not every tick


def test_a_reference_inside_the_envelope_is_untouched() -> None:
    wide = WalkEnvelope(forward=0.2, backward=0.1, lateral=0.05, turn=1.0)  # load 0.8
    assert _references(wide) == _references(None)
