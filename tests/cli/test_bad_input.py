"""Every bad input of issue 19 through ``coexistence run``: exit code 2, one message naming the
file, the key and what was expected, and nothing written (the output folder is not even
created: the checks run before the simulation starts)."""

from __future__ import annotations

from pathlib import Path

import pytest

from coexistence.cli import MAX_DURATION, check_duration, main
from coexistence.errors import ParameterError

#: An IS-MPC walk of the NAO-class robot on the reduced model.
WALK = """
[scenario]
name = "walk"
robot = "nao"
duration = 2.0

[gait]
generator = "ismpc"

[[commands]]
time = 0.0
vx = 0.1
"""

#: The whole framework (supervisor on) with a person walking by, 3 m ahead.
FRAMEWORK = """
[scenario]
name = "framework"
robot = "nao"
duration = 2.0

[thresholds]
d_stop = 0.1

[[events]]
time = 0.0
task = "walking_goal"
goal = [2.0, 0.0]
"""

PERSON = """
[[humans]]
name = "{name}"
start = [{x}, {y}]
velocity = [{vx}, 0.0]
"""

OBSTACLE = """
[[obstacles]]
name = "{name}"
shape = "disc"
center = [{x}, {y}]
radius = 0.2
"""

PURSUIT = """
[scenario]
name = "pursuit"
robot = "nao"
duration = 2.0

[pursuit_evasion]
model = "unicycle"
pursuer = [0.0, 0.0, 0.0]
evader = [{x}, 0.0, 1.5]
"""

SEGMENT = '[[obstacles]]\nname = "w"\nshape = "segment"\na = [1, 1]\nb = [1, 1]\nradius = 0.05\n'
P = PERSON.format
OB = OBSTACLE.format


def event(key: str, value: float, time: float = 1.0) -> str:
    return f"[[events]]\ntime = {time}\n{key} = {value}\n"


def table(name: str, key: str, value: float) -> str:
    return f"[{name}]\n{key} = {value}\n"


#: (id, file content, the fragments the message must contain (besides the file's path)).
BAD_FILES = [
    ("estop-negative", WALK + table("emergency_stop", "time", -1.0), ["emergency_stop", ">= 0"]),
    ("estop-after-end", WALK + table("emergency_stop", "time", 5.0), ["emergency_stop.time"]),
    ("battery-above-1", FRAMEWORK + event("l_battery", 1.5), ["l_battery", "[0, 1]"]),
    ("battery-negative", FRAMEWORK + event("l_battery", -0.1), ["l_battery", "[0, 1]"]),
    ("event-negative-time", FRAMEWORK + event("l_battery", 0.5, -1.0), ["events", "time", ">= 0"]),
    (
        "person-too-fast",
        FRAMEWORK + P(name="p", x=3, y=0, vx=-10),
        ["humans", "velocity", "3.0 m/s"],
    ),
    ("zero-length-segment", FRAMEWORK + SEGMENT, ["obstacles", "length > 0"]),
    (
        "control-period",
        WALK.replace("duration = 2.0", "duration = 2.0\ncontrol_period = 0.015"),
        ["scenario.control_period", "0.01 s"],
    ),
    (
        "fullbody-control-period",
        WALK.replace("duration = 2.0", 'duration = 2.0\nmodel = "fullbody"\ncontrol_period = 0.02'),
        ["scenario.control_period", "joint commands every 0.01 s"],
    ),
    (
        "duplicate-people",
        FRAMEWORK + P(name="p", x=3, y=0, vx=-0.1) + P(name="p", x=3, y=2, vx=-0.1),
        ["humans.name", "unique", "'p'"],
    ),
    (
        "duplicate-obstacles",
        FRAMEWORK + OB(name="o", x=2, y=1) + OB(name="o", x=2, y=-1),
        ["obstacles.name", "unique"],
    ),
    ("person-on-robot", FRAMEWORK + P(name="p", x=0.2, y=0, vx=0), ["humans[0].start", "t = 0"]),
    ("obstacle-on-robot", FRAMEWORK + OB(name="o", x=0.1, y=0), ["obstacles[0]", "t = 0"]),
    ("evasion-negative-speed", FRAMEWORK + table("evasion", "speed", -0.1), ["[evasion] speed"]),
    ("evasion-k-zero", FRAMEWORK + table("evasion", "k", 0.0), ["[evasion] k:", "> 0"]),
    (
        "evasion-step-5m",
        FRAMEWORK + table("evasion", "step_size", 5.0),
        ["evasion.step_size", "max_step_length 0.08"],
    ),
    (
        "negative-lambda",
        FRAMEWORK + table("footstep_adaptation", "safety_distance", -0.1),
        ["[footstep_adaptation] safety_distance", "lambda"],
    ),
    ("horizon-below-a-step", WALK + table("ismpc", "horizon", 0.2), ["[ismpc]", "one step"]),
    ("horizon-not-a-multiple", WALK + table("ismpc", "horizon", 0.605), ["[ismpc]", "multiple"]),
    (  # found by the same fuzz: 3e8 ticks for 0.3 s of a planned walk
        "control-period-1ns",
        WALK.replace("duration = 2.0", "duration = 2.0\ncontrol_period = 1e-9"),
        ["scenario", "control_period", "[0.0001, duration]"],
    ),
    (  # found by a fuzz of every numeric key: it exhausted the memory (6.5 TiB of prediction)
        "horizon-1e9-s",
        WALK + table("ismpc", "horizon", 1e9),
        ["[ismpc]", "at most 1000 samples", "T_h <= 10 s"],
    ),
    (
        "scale-floor-2",
        FRAMEWORK + table("supervisor", "scale_floor", 2.0),
        ["[supervisor] scale_floor", "[0, 1]"],
    ),
    ("pursuer-on-evader", PURSUIT.format(x=0.0), ["[pursuit_evasion] evader", "pursuer"]),
    (
        "walk-beyond-gait",
        WALK.replace("vx = 0.1", "vx = 5.0"),
        ["commands[0]", "vx = 5.0", "nao", "<= 0.267 m/s"],
    ),
    (
        "goal-beyond-gait",
        FRAMEWORK + table("goal_reaching", "v_max", 2.0),
        ["goal_reaching.v_max", "<= 0.267"],
    ),
    (  # within the IS-MPC's gait limit, outside the full body's measured envelope
        "fullbody-walk-beyond-envelope",
        WALK.replace("duration = 2.0", 'duration = 2.0\nmodel = "fullbody"').replace(
            "vx = 0.1", "vx = 0.2\nomega = 0.3"
        ),
        ["commands[0]", "(0.2 m/s, 0 m/s, 0.3 rad/s)", "full body", "<= 1, got 1.58"],
    ),
    (
        "fullbody-goal-turn-beyond-envelope",
        FRAMEWORK.replace("duration = 2.0", 'duration = 2.0\nmodel = "fullbody"')
        + table("goal_reaching", "omega_max", 0.6),
        ["goal_reaching.omega_max", "walk_envelope_fullbody_nao", "got 1.15"],
    ),
]


def run(capsys: pytest.CaptureFixture[str], *args: str | Path) -> tuple[int, str]:
    """``coexistence run ... --quiet``: the exit code and the stderr text."""
    code = main(["run", *(str(a) for a in args), "--quiet"])
    return code, capsys.readouterr().err


def assert_one_message(err: str, *fragments: str) -> None:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("coexistence: error: ")
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])


@pytest.mark.parametrize(
    "text,fragments", [c[1:] for c in BAD_FILES], ids=[c[0] for c in BAD_FILES]
)
def test_impossible_values_are_refused_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], text: str, fragments: list[str]
) -> None:
    scenario = tmp_path / "bad.toml"
    scenario.write_text(text, encoding="utf-8")
    out = tmp_path / "out"
    code, err = run(capsys, scenario, "--out", out)
    assert code == 2
    assert_one_message(err, str(scenario), *fragments)
    assert not out.exists()


def test_the_base_files_of_these_cases_are_valid(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The refusals above come from the one bad value: the same files without it load."""
    from coexistence.sim.scenario import load_scenario

    for name, text in (
        ("walk", WALK),
        ("framework", FRAMEWORK + PERSON.format(name="p", x=3.0, y=0.0, vx=-0.3)),
        ("pursuit", PURSUIT.format(x=3.0)),
    ):
        path = tmp_path / f"{name}.toml"
        path.write_text(text, encoding="utf-8")
        assert load_scenario(path).scenario.name == name


def test_binary_and_non_utf8_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    latin1 = "é = 1".encode("latin-1")
    for name, content in (("binary.toml", bytes(range(256))), ("latin1.toml", latin1)):
        path = tmp_path / name
        path.write_bytes(content)
        out = tmp_path / f"out_{name}"
        code, err = run(capsys, path, "--out", out)
        assert code == 2
        assert_one_message(err, str(path), "expected a UTF-8 text file", "got byte")
        assert not out.exists()


def test_nonexistent_path_and_unknown_name(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nope.toml"
    code, err = run(capsys, missing, "--out", tmp_path / "o1")
    assert code == 2
    assert_one_message(err, str(missing), "does not exist")
    assert "zmp_walk" not in err  # a path: no list of shipped names
    code, err = run(capsys, "no_such_scenario", "--out", tmp_path / "o2")
    assert code == 2
    assert_one_message(err, "unknown scenario 'no_such_scenario'", "zmp_walk", "evasion_mpc")
    code, err = run(capsys, tmp_path, "--out", tmp_path / "o3")
    assert code == 2
    assert_one_message(err, str(tmp_path), "is a folder")
    assert not any((tmp_path / f"o{i}").exists() for i in (1, 2, 3))


@pytest.mark.parametrize(
    "value,fragment",
    [("inf", "finite"), ("nan", "finite"), ("-1", "> 0"), ("0", "> 0"), ("601", "at most 600")],
)
def test_bad_durations(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], value: str, fragment: str
) -> None:
    out = tmp_path / "out"
    code, err = run(capsys, "zmp_walk", "--out", out, "--duration", value)
    assert code == 2
    assert_one_message(err, "--duration", fragment)
    assert not out.exists()


def test_force_allows_a_long_duration_and_nothing_else() -> None:
    check_duration(MAX_DURATION + 1.0, force=True)
    check_duration(MAX_DURATION, force=False)
    with pytest.raises(ParameterError, match="at most"):
        check_duration(MAX_DURATION + 1.0, force=False)
    for bad in (float("inf"), float("nan"), -1.0):
        with pytest.raises(ParameterError, match="finite number of seconds > 0"):
            check_duration(bad, force=True)


def test_a_long_file_duration_needs_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    scenario = tmp_path / "long.toml"
    scenario.write_text(WALK.replace("duration = 2.0", "duration = 5000.0"), encoding="utf-8")
    code, err = run(capsys, scenario, "--out", tmp_path / "out")
    assert code == 2
    assert_one_message(err, str(scenario), "scenario.duration", "at most 600", "--force")


def test_bad_out_folders(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    a_file = tmp_path / "a_file"
    a_file.write_text("not a folder")
    code, err = run(capsys, "zmp_walk", "--out", a_file)
    assert code == 2
    assert_one_message(err, f"--out {a_file}", "is a file")
    code, err = run(capsys, "zmp_walk", "--out", a_file / "sub")
    assert code == 2
    assert_one_message(err, f"--out {a_file / 'sub'}", "lies under the file")
    assert a_file.read_text() == "not a folder"

    unwritable = Path("/proc/coexistence-test/out")  # /proc refuses new folders, even to root
    code, err = run(capsys, "zmp_walk", "--out", unwritable)
    assert code == 2
    assert_one_message(err, f"--out {unwritable}", "cannot write there")

    foreign = tmp_path / "foreign"
    foreign.mkdir()
    (foreign / "thesis.pdf").write_text("someone's file")
    code, err = run(capsys, "zmp_walk", "--out", foreign)
    assert code == 2
    assert_one_message(err, f"--out {foreign}", "not empty", "metrics.json")
    assert [p.name for p in foreign.iterdir()] == ["thesis.pdf"]
