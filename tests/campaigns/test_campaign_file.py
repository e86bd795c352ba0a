"""Campaign files: validation like scenario files, dotted keys, expressions."""

from pathlib import Path

import pytest

from coexistence.campaigns.campaign_file import load_campaign
from coexistence.campaigns.dotted import check_path
from coexistence.campaigns.expressions import evaluate, parse_expression
from coexistence.campaigns.shipped import resolve_campaign_path, shipped_campaigns
from coexistence.cli import main
from coexistence.errors import ParameterError, ScenarioError, UnknownChoiceError
from coexistence.sim.scenario import read_toml, resolve_scenario_path

from .conftest import write_campaign


def test_loads_the_tiny_campaign(tiny):
    c = load_campaign(tiny)
    assert c.n_cells == 2 and c.n_episodes == 2
    assert [a.name for a in c.grid] == ["stop_time"]
    assert c.overrides == (("scenario.duration", 3.0),)


@pytest.mark.parametrize(
    "path, fragment",
    [
        ("emergency_stop.tme", "no key 'tme' in emergency_stop"),
        ("humans.0.speed", "no key 'humans'"),
        ("commands.3.vx", "array of 1 table(s)"),
        ("scenario..name", "empty segment"),
    ],
)
def test_a_key_not_in_the_base_scenario_is_named(path, fragment):
    base = read_toml(resolve_scenario_path("estop_double_support"))
    with pytest.raises(ScenarioError) as error:
        check_path(base, path, source="c.toml", key="grid.0.key")
    assert fragment in str(error.value) and error.value.key == "grid.0.key"


def test_a_schema_key_left_at_its_default_is_accepted():
    base = read_toml(resolve_scenario_path("estop_double_support"))
    check_path(base, "emergency_stop.sole_margin", source="c.toml", key="k")  # default in base
    check_path(base, "ismpc.horizon", source="c.toml", key="k")


def test_bad_key_exits_2_naming_it(tmp_path, capsys):
    path = write_campaign(tmp_path, extra='\n[[grid]]\nkey = "emergency_stop.tme"\nvalues = [1]\n')
    assert main(["campaign", str(path), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "emergency_stop.tme" in err and "grid.1.key" in err


@pytest.mark.parametrize(
    "extra, fragment",
    [
        ("\n[[random]]\nname = 'x'\ndistribution = 'beta'\n", "'uniform', 'normal', 'choice'"),
        (
            "\n[[random]]\nname = 'x'\ndistribution = 'uniform'\nlow = 1.0\nhigh = 0.0\n",
            "high > low",
        ),
        ("\n[[derived]]\nname = 'y'\nvalue = 'nope + 1'\n", "unknown name(s) nope"),
        ("\n[[derived]]\nname = 'y'\nvalue = '__import__(1)'\n", "may be called"),
        ("\n[[criteria]]\nkey = 'fell'\n", "needs equals, min or max"),
        ("\n[surprise]\n", "unknown key(s) surprise"),
    ],
)
def test_malformed_tables_are_scenario_errors(tmp_path, extra, fragment):
    with pytest.raises(ScenarioError) as error:
        load_campaign(write_campaign(tmp_path, extra=extra))
    assert fragment in str(error.value)


def test_expressions_are_arithmetic_only():
    tree = parse_expression("3 * cos(a) if a > 0 else -b ** 2")
    assert evaluate(tree, {"a": 0.0, "b": 2.0}) == -4.0
    for bad in ("a.real", "x[0]", "(lambda: 1)()", "open('f')"):
        with pytest.raises(ParameterError):
            parse_expression(bad)


def test_shipped_campaigns_load_and_expand():
    from coexistence.campaigns.episodes import build_episode

    names = [p.stem for p in shipped_campaigns()]
    assert {"estop_phase_sweep", "encounters", "obstacle_layouts", "pursuit_evasion_speeds",
            "push_sweep"} <= set(names)  # fmt: skip
    for name in names:
        c = load_campaign(resolve_campaign_path(name))
        build_episode(c, 0)
        build_episode(c, c.n_episodes - 1)
    with pytest.raises(UnknownChoiceError):
        resolve_campaign_path("no_such_campaign")


def test_relative_base_scenario(tmp_path: Path):
    (tmp_path / "base.toml").write_text(
        resolve_scenario_path("estop_double_support").read_text(encoding="utf-8")
    )
    path = write_campaign(tmp_path)
    path.write_text(path.read_text().replace('"estop_double_support"', '"base.toml"'))
    assert load_campaign(path).scenario_path == tmp_path / "base.toml"
