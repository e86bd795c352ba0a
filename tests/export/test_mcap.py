"""coexistence.export.mcap_writer, read back with the ``mcap`` reader and its protobuf decoder."""

from __future__ import annotations

import json
import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_protobuf.decoder import DecoderFactory

from coexistence.export.mcap_writer import LAYOUT, write_mcap
from coexistence.export.run_data import load_run
from coexistence.robots import get_fullbody
from coexistence.safety.states import Behavior, RobotState
from tests.export.conftest import ABSENT, trajectory


def read(path: Path) -> tuple[dict[str, tuple[str, int]], dict[str, list[tuple[int, Any]]]]:
    """Topic -> (schema name, message count of the summary), topic -> [(log time, message)]."""
    messages: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    with path.open("rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        topics = {
            c.topic: (
                summary.schemas[c.schema_id].name,
                summary.statistics.channel_message_counts[c.id],
            )
            for c in summary.channels.values()
        }
        f.seek(0)
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message in reader.iter_messages(log_time_order=True):
            if channel.message_encoding == "json":
                messages[channel.topic].append((message.log_time, json.loads(message.data)))
        f.seek(0)
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        protobuf = [c.topic for c in summary.channels.values() if c.message_encoding == "protobuf"]
        for _, channel, message, decoded in reader.iter_decoded_messages(
            topics=protobuf, log_time_order=True
        ):
            messages[channel.topic].append((message.log_time, decoded))
    return topics, messages


@pytest.fixture(scope="module")
def framework_mcap(framework_run: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_mcap(load_run(framework_run), tmp_path_factory.mktemp("mcap") / "run.mcap")


def test_topics_schemas_and_counts(framework_run: Path, framework_mcap: Path) -> None:
    z = trajectory(framework_run)
    n, k = z["t"].size, z["footsteps"].shape[0]
    changes = 1 + int(np.count_nonzero(np.diff(z["state"])))
    transitions = json.loads((framework_run / "metrics.json").read_text())["transitions"]
    topics, messages = read(framework_mcap)
    expected = {
        "/tf": ("foxglove.FrameTransforms", n),
        "/footsteps": ("foxglove.SceneUpdate", k),
        "/obstacles": ("foxglove.SceneUpdate", 1),
        "/paths": ("foxglove.SceneUpdate", 1),
        "/people": ("foxglove.SceneUpdate", n),
        "/balance": ("foxglove.SceneUpdate", n),
        "/safety_areas": ("foxglove.SceneUpdate", changes),
        "/supervisor": ("coexistence.Supervisor", n),
        "/events": ("foxglove.Log", len(transitions)),
    }
    for topic, value in expected.items():
        assert topics[topic] == value, topic
    assert topics["/scalars"][1] == n
    assert {t: len(m) for t, m in messages.items()} == {t: c for t, (_, c) in topics.items()}
    # time stamps: the run's time in ns
    tf_times = np.array([t for t, _ in messages["/tf"]])
    np.testing.assert_array_equal(tf_times, np.round(z["t"] * 1e9).astype(np.int64))
    stamp = messages["/tf"][7][1].transforms[0].timestamp
    assert abs(stamp.seconds + stamp.nanos * 1e-9 - z["t"][7]) < 1e-9


def test_values_against_the_trajectory(framework_run: Path, framework_mcap: Path) -> None:
    z = trajectory(framework_run)
    _, messages = read(framework_mcap)
    for i in (0, 731, z["t"].size - 1):
        base = {tr.child_frame_id: tr for tr in messages["/tf"][i][1].transforms}["base"]
        assert (base.translation.x, base.translation.y) == pytest.approx(z["com"][i, :2])
        com, zmp, cp = messages["/balance"][i][1].entities[0].spheres
        assert (com.pose.position.x, com.pose.position.z) == pytest.approx(z["com"][i, [0, 2]])
        assert (zmp.pose.position.x, zmp.pose.position.y) == pytest.approx(z["zmp"][i])
        eta = math.sqrt(9.81 / z["com"][i, 2])
        expected_cp = z["com"][i, :2] + z["com_vel"][i, :2] / eta
        assert (cp.pose.position.x, cp.pose.position.y) == pytest.approx(expected_cp)
        scalars = messages["/scalars"][i][1]
        assert scalars["d_uo"] == pytest.approx(z["d_uo"][i])
        assert scalars["reference"]["vx"] == pytest.approx(z["reference"][i, 0])
        assert scalars["capture_point"]["x"] == pytest.approx(expected_cp[0])
        state = messages["/supervisor"][i][1]["state"]
        assert state == list(RobotState)[int(z["state"][i])].value
    humans = z["humans"][:, 0]
    update = messages["/people"][-1][1]
    (cylinder,) = update.entities[0].cylinders
    assert (cylinder.pose.position.x, cylinder.pose.position.y) == pytest.approx(humans[-1])
    # footsteps at their touch-down time, in place
    order = np.argsort(z["footsteps"][:, 0], kind="stable")
    for j, (log_time, update) in enumerate(messages["/footsteps"]):
        step = z["footsteps"][order[j]]
        assert log_time == round(step[0] * 1e9)
        cube = update.entities[0].cubes[0]
        assert (cube.pose.position.x, cube.pose.position.y) == pytest.approx(step[1:3])
    # obstacle: the scenario's disc
    (cylinder,) = messages["/obstacles"][0][1].entities[0].cylinders
    assert (cylinder.pose.position.x, cylinder.pose.position.y, cylinder.size.x) == pytest.approx(
        (1.7, -0.25, 0.24)
    )


def test_behaviors_and_absent_people(behaviors_run: Path, tmp_path: Path) -> None:
    z = trajectory(behaviors_run)
    _, messages = read(write_mcap(load_run(behaviors_run), tmp_path / "b.mcap"))
    # a person absent (NaN) is deleted, present is a cylinder
    for i in (0, ABSENT - 1):
        update = messages["/people"][i][1]
        assert len(update.deletions) == 1 and len(update.entities) == 0
    (cylinder,) = messages["/people"][ABSENT][1].entities[0].cylinders
    assert cylinder.pose.position.x == pytest.approx(z["humans"][ABSENT, 0, 0])
    for i in (0, 1, int(np.flatnonzero(z["behaviors"][:, 2])[0])):
        expected = [b.value for b, on in zip(Behavior, z["behaviors"][i], strict=True) if on]
        assert messages["/supervisor"][i][1]["behaviors"] == expected
        assert messages["/supervisor"][i][1]["active"] == ", ".join(expected)


def test_fullbody_joint_states(fullbody_run: Path, tmp_path: Path) -> None:
    z = trajectory(fullbody_run)
    topics, messages = read(write_mcap(load_run(fullbody_run), tmp_path / "fb.mcap"))
    assert topics["/joint_states"] == ("foxglove.JointStates", z["t"].size)
    assert "/people" not in topics
    # a walk is the loop with the supervisor off: always in locomotion, nothing active
    assert {m[1]["state"] for m in messages["/supervisor"]} == {"locomotion"}
    model = mujoco.MjModel.from_xml_path(str(get_fullbody("nao").model_path))
    hinges = [model.joint(j).name for j in range(1, model.njnt)]
    i = z["t"].size // 2
    joints = messages["/joint_states"][i][1].joints
    assert [j.name for j in joints] == hinges
    np.testing.assert_allclose([j.position for j in joints], z["q"][i, 7:])
    base = {tr.child_frame_id: tr for tr in messages["/tf"][i][1].transforms}["base"]
    assert base.translation.z == pytest.approx(z["q"][i, 2])
    assert base.rotation.w == pytest.approx(z["q"][i, 3])


def test_layout_panels_read_topics_the_file_has(framework_mcap: Path) -> None:
    layout = json.loads(LAYOUT.read_text())
    topics, messages = read(framework_mcap)
    paths = [
        p["value"] for config in layout["configById"].values() for p in config.get("paths", [])
    ]
    paths += list(layout["configById"]["3D!top"]["topics"])
    paths.append(layout["configById"]["Image!video"]["imageMode"]["imageTopic"])
    assert paths
    only_some_runs = {"/video"}  # runs with video.mp4 (test_video.py)
    for path in paths:
        topic, *fields = path.split(".")
        assert topic in set(topics) | only_some_runs, path
        if fields and isinstance(messages[topic][0][1], dict):  # JSON: the field is there
            value = messages[topic][0][1]
            for field in fields:
                value = value[field]
            assert isinstance(value, str | float | int), path
    panels = set(layout["configById"])

    def leaves(node: Any) -> set[str]:
        return {node} if isinstance(node, str) else leaves(node["first"]) | leaves(node["second"])

    assert leaves(layout["layout"]) == panels
