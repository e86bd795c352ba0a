"""Full-body scenarios (``model = "fullbody"``) through the runner and the CLI.

Default suite: every shipped full-body scenario cut to a few seconds runs without NaN (smoke);
the recording has the documented arrays and shapes; the metrics serialise; the scene is built
from the scenario's people and obstacles; ``coexistence run --video`` writes a non-empty MP4
and PNG strip. Slow suite (``-m slow``): every shipped full-body scenario in full, no fall and
the measured ZMP within ZMP_EXCURSION_TOLERANCE (5 mm, justified in test_walk.py) of the
measured support polygon, plus what each scenario shows.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re

import imageio.v2 as imageio
import numpy as np
import pytest

from coexistence.cli import main
from coexistence.plants.mujoco import build_scene
from coexistence.plants.mujoco.render import RenderingUnavailable, make_renderer
from coexistence.robots import get_fullbody
from coexistence.sim.build import final_stop_time
from coexistence.sim.runner import run_scenario
from coexistence.sim.scenario import SCENARIO_DIR, Scenario, load_scenario
from coexistence.sim.scene import world_scene_spec
from coexistence.sim.walk_recorder import (
    EXTRA_ARRAYS,
    ZMP_EXCURSION_TOLERANCE,
    FullBodyMetrics,
)

FULLBODY = sorted(SCENARIO_DIR.glob("fullbody_*.toml"))
SMOKE_DURATION = {"nao": 1.5, "jvrc1": 1.5}
PERSON = "fullbody_person_nao"


def cut(scenario: Scenario, duration: float) -> Scenario:
    return dataclasses.replace(
        scenario, scenario=dataclasses.replace(scenario.scenario, duration=duration)
    )


def test_the_shipped_fullbody_scenarios_are_there():
    names = {p.stem for p in FULLBODY}
    assert {
        "fullbody_walk_nao",
        "fullbody_walk_jvrc1",
        "fullbody_push_jvrc1",
        "fullbody_estop_nao",
        "fullbody_person_nao",
    } <= names
    for path in FULLBODY:
        assert load_scenario(path).scenario.model == "fullbody"


@pytest.mark.parametrize("path", FULLBODY, ids=lambda p: p.stem)
def test_every_fullbody_scenario_runs_briefly_without_nan(path, request):
    if path.stem == PERSON:  # shared with the recording tests below
        short, result = request.getfixturevalue("person_run")
    else:
        scenario = load_scenario(path)
        short = cut(scenario, SMOKE_DURATION[scenario.scenario.robot])
        result = run_scenario(short)
    rec = result.recording
    for name in ("com", "com_vel", "zmp", "zmp_margin"):
        assert np.all(np.isfinite(getattr(rec, name))), name
    assert np.all(np.isfinite(rec.extra["q"]))
    body = result.sections[0]
    assert isinstance(body, FullBodyMetrics)
    assert not body.fell
    assert rec.t[-1] == pytest.approx(short.scenario.duration, abs=0.011)
    json.dumps(result.metrics_json())  # serialisable


@pytest.fixture(scope="module")
def person_run():
    scenario = cut(load_scenario(SCENARIO_DIR / f"{PERSON}.toml"), SMOKE_DURATION["nao"])
    return scenario, run_scenario(scenario)


def test_recording_has_the_documented_arrays_and_shapes(person_run):
    scenario, result = person_run
    rec = result.recording
    n = rec.t.shape[0]
    nq = build_scene(get_fullbody("nao")).model.nq
    h, o = len(scenario.humans), len(scenario.humans) + len(scenario.obstacles)
    assert set(EXTRA_ARRAYS) == set(rec.extra)
    shapes = {
        "q": (n, nq),
        "zmp_planned": (n, 2),
        "com_planned": (n, 3),
        "fell": (n,),
        "feet_contact": (n, 2),
        "reference": (n, 3),
        "mpc_status": (n,),
        "foot_drift": (n, 3),
        "humans": (n, h, 2),
        "d_uo": (n,),
        "object_distance": (n, o),
        "unexpected_contact": (n,),
    }
    for name, shape in shapes.items():
        assert rec.extra[name].shape == shape, name
    assert rec.com.shape == (n, 3) and rec.zmp.shape == (n, 2)
    assert rec.footsteps.shape[1] == 5 and rec.footsteps.shape[0] >= 2
    assert set(np.unique(rec.extra["fell"])) <= {0.0, 1.0}
    # the person moves on its line model: start [1.4, 2.5], velocity [0, -0.5] from 2 s
    assert rec.extra["humans"][-1, 0] == pytest.approx([1.4, 2.5])


def test_true_distances_are_geometric_and_d_uo_counts_the_unexpected_objects(person_run):
    _, result = person_run
    rec = result.recording
    m = result.sections[0]
    assert isinstance(m, FullBodyMetrics)
    # the walker (radius 0.25) waits at (1.4, 2.5); the robot (about 0.2 m wide) walked about
    # 0.1 m from the origin: 2.4-2.6 m between the capsule and the nearest robot geom
    assert m.min_true_distance_m["walker"] == pytest.approx(math.hypot(1.4, 2.5) - 0.25, abs=0.25)
    # d_uo (the perception's discs: robot_radius around the CoM, the person's radius, the
    # crate's footprint) counts the people and the unmapped crate, not the mapped pillar: it
    # follows the geometric distance to the nearer of them within the discs' approximation
    d = rec.extra["object_distance"]
    nearest = np.minimum(d[:, 0], d[:, 2])
    assert np.max(np.abs(rec.extra["d_uo"] - nearest)) < 0.15
    assert np.all(d[:, 1] > 0.0)  # the pillar is in the scene
    assert m.unexpected_contacts == 0 and m.first_contact is None
    assert m.min_d_uo_m is not None and m.min_d_uo_m > 0.0


def test_scene_holds_the_people_and_obstacles_of_the_scenario():
    scenario = load_scenario(SCENARIO_DIR / "fullbody_person_nao.toml")
    spec = world_scene_spec(scenario.humans, scenario.obstacles)
    assert [p.name for p in spec.people] == ["walker"]
    assert [c.name for c in spec.cylinders] == ["pillar"]
    (crate,) = spec.boxes
    assert crate.size[:2] == pytest.approx((0.3, 0.3))
    assert crate.position == pytest.approx((0.65, -0.65))


def test_a_final_zero_command_is_a_stop():
    scenario = load_scenario(SCENARIO_DIR / "fullbody_estop_nao.toml")
    assert final_stop_time(scenario.commands) == 3.0
    walk = load_scenario(SCENARIO_DIR / "fullbody_walk_nao.toml")
    assert final_stop_time(walk.commands) is None


def _gl_works() -> str | None:
    try:
        renderer = make_renderer(build_scene(get_fullbody("nao")).model, width=64, height=48)
    except RenderingUnavailable as error:
        return str(error)
    renderer.close()
    return None


def test_cli_video_writes_mp4_and_snapshot_strip(tmp_path):
    reason = _gl_works()
    if reason is not None:
        pytest.skip(f"no offscreen GL back end (MUJOCO_GL=egl or osmesa): {reason}")
    text = (SCENARIO_DIR / "fullbody_estop_nao.toml").read_text()
    text = re.sub(r"(?m)^duration = 6\.0", "duration = 0.5", text)
    text = text.split("\n[[expect]]")[0]  # the claims are about the whole 6 s run
    scenario = tmp_path / "short.toml"
    scenario.write_text(text)
    out = tmp_path / "out"
    assert main(["run", str(scenario), "--out", str(out), "--video", "--quiet"]) == 0
    video, strip = out / "video.mp4", out / "snapshots.png"
    assert video.stat().st_size > 1000
    image = imageio.imread(strip)
    assert image.ndim == 3 and image.shape[1] > image.shape[0] and image.std() > 5.0
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["model"] == "fullbody" and metrics["fell"] is False
    with np.load(out / "trajectory.npz") as npz:
        assert {"q", "zmp_planned", "fell"} <= set(npz.files)


# -------------------------------------------------------------------------------------------
# slow suite: the shipped scenarios in full


@pytest.fixture(scope="module")
def full_runs():
    cache: dict[str, object] = {}

    def run(stem: str):
        if stem not in cache:
            cache[stem] = run_scenario(load_scenario(SCENARIO_DIR / f"{stem}.toml"))
        return cache[stem]

    return run


@pytest.mark.slow
@pytest.mark.parametrize("path", FULLBODY, ids=lambda p: p.stem)
def test_full_scenario_does_not_fall_zmp_in_measured_polygon(path, full_runs):
    result = full_runs(path.stem)
    m = result.sections[0]
    assert isinstance(m, FullBodyMetrics)
    assert not m.fell, (m.fall_time_s, m.fall_reason)
    assert result.recording.t[-1] == pytest.approx(result.scenario.scenario.duration, abs=0.011)
    assert m.max_zmp_excursion_m < ZMP_EXCURSION_TOLERANCE
    assert m.mpc_failures == 0


@pytest.mark.slow
@pytest.mark.parametrize("stem", ["fullbody_walk_nao", "fullbody_walk_jvrc1"])
def test_full_walk_follows_the_reference(stem, full_runs):
    result = full_runs(stem)
    rec = result.recording
    ref = rec.extra["reference"]
    straight = (rec.t > 2.0) & (rec.t < 30.0)
    dx = rec.com[straight, 0][-1] - rec.com[straight, 0][0]
    speed = dx / (rec.t[straight][-1] - rec.t[straight][0])
    assert speed == pytest.approx(0.1, abs=0.02)  # the 30 s straight walk
    assert np.all(ref[straight, 0] == 0.1)
    yaw_end = rec.footsteps[-1, 3]
    assert yaw_end > 0.8  # the 0.2 rad/s turn (8-10 s) turned the robot left
    assert result.sections[0].mpc_fallbacks <= 5


@pytest.mark.slow
def test_full_push_is_recovered(full_runs):
    result = full_runs("fullbody_push_jvrc1")
    rec = result.recording
    after = rec.t > 10.0
    assert np.mean(rec.com_vel[after, 0]) == pytest.approx(0.1, abs=0.05)


@pytest.mark.slow
def test_full_estop_comes_to_rest_standing(full_runs):
    result = full_runs("fullbody_estop_nao")
    m = result.sections[0]
    assert m.stop_mode == "stopped" and m.time_to_stop_s is not None
    rec = result.recording
    end = rec.t > 5.0
    assert np.all(rec.extra["feet_contact"][end] == 1.0)
    assert np.max(np.linalg.norm(rec.com_vel[end, :2], axis=1)) < 0.02


@pytest.mark.slow
def test_full_person_walks_past_recorded(full_runs):
    result = full_runs("fullbody_person_nao")
    m = result.sections[0]
    rec = result.recording
    # the robot walks on while the person crosses 1.4 m ahead (no evasion in this scenario)
    assert 0.1 < m.min_true_distance_m["walker"] < 1.0
    assert m.unexpected_contacts == 0
    # the person approached: its true distance shrank faster than 0.1 m/s at some time (d_uo
    # itself is held by the crate, the nearer unexpected object)
    walker = rec.extra["object_distance"][:, 0]
    assert np.min(np.gradient(walker, rec.t)) < -0.1
