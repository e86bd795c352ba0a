"""coexistence.export.rosbag2_writer, read back with ``rosbags``' own reader."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pytest
from rosbags.rosbag2 import Reader
from rosbags.typesys import Stores, get_typestore

from coexistence.export.rosbag2_writer import TOPICS, scalar_topic, write_rosbag2
from coexistence.export.run_data import load_run
from coexistence.robots import get_fullbody
from coexistence.safety.states import RobotState
from tests.export.conftest import trajectory

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def read(bag: Path) -> tuple[dict[str, tuple[str, int]], dict[str, list[tuple[int, Any]]]]:
    """Topic -> (type, count from the metadata), topic -> [(bag time ns, message)]."""
    messages: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    with Reader(bag) as reader:
        topics = {c.topic: (c.msgtype, c.msgcount) for c in reader.connections}
        for connection, timestamp, raw in reader.messages():
            msg = TYPESTORE.deserialize_cdr(raw, connection.msgtype)
            messages[connection.topic].append((timestamp, msg))
    return topics, messages


@pytest.fixture(scope="module")
def framework_bag(framework_run: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_rosbag2(load_run(framework_run), tmp_path_factory.mktemp("bag") / "bag")


def test_topics_types_counts_and_stamps(framework_run: Path, framework_bag: Path) -> None:
    z = trajectory(framework_run)
    n, k = z["t"].size, z["footsteps"].shape[0]
    changes = 1 + int(np.count_nonzero(np.diff(z["state"])))
    topics, messages = read(framework_bag)
    counts = {
        "/tf": n,
        "/footsteps": k,
        "/com_path": 1,
        "/com": n,
        "/zmp": n,
        "/capture_point": n,
        "/people": n,
        "/obstacles": 1,
        "/safety_areas": changes,
        "/supervisor/state": n,
        "/supervisor/behaviors": n,
    }
    for topic, count in counts.items():
        assert topics[topic] == (TOPICS[topic][0], count), topic
        assert len(messages[topic]) == count
    assert topics[scalar_topic("d_uo")] == ("std_msgs/msg/Float64", n)
    assert topics["/scalars/reference/omega"][1] == n
    assert "/joint_states" not in topics
    # bag time and header stamp are the run's time
    times = np.array([t for t, _ in messages["/com"]])
    np.testing.assert_array_equal(times, np.round(z["t"] * 1e9).astype(np.int64))
    stamp = messages["/com"][123][1].header.stamp
    assert stamp.sec + stamp.nanosec * 1e-9 == pytest.approx(z["t"][123], abs=1e-9)


def test_values_against_the_trajectory(framework_run: Path, framework_bag: Path) -> None:
    z = trajectory(framework_run)
    _, messages = read(framework_bag)
    for i in (0, 999, z["t"].size - 1):
        p = messages["/com"][i][1].point
        assert (p.x, p.y, p.z) == pytest.approx(z["com"][i])
        eta = math.sqrt(9.81 / z["com"][i, 2])
        cp = messages["/capture_point"][i][1].point
        assert (cp.x, cp.y) == pytest.approx(z["com"][i, :2] + z["com_vel"][i, :2] / eta)
        (person,) = messages["/people"][i][1].poses
        assert (person.position.x, person.position.y) == pytest.approx(z["humans"][i, 0])
        state = messages["/supervisor/state"][i][1].data
        assert state == list(RobotState)[int(z["state"][i])].value
        assert messages[scalar_topic("d_uo")][i][1].data == pytest.approx(z["d_uo"][i])
    # the last footsteps Path holds every footstep, sorted by touch-down
    order = np.argsort(z["footsteps"][:, 0], kind="stable")
    last = messages["/footsteps"][-1][1].poses
    assert len(last) == z["footsteps"].shape[0]
    xy = np.array([(p.pose.position.x, p.pose.position.y) for p in last])
    np.testing.assert_allclose(xy, z["footsteps"][order, 1:3])
    yaw = [2 * math.atan2(p.pose.orientation.z, p.pose.orientation.w) for p in last]
    np.testing.assert_allclose(
        np.remainder(np.array(yaw) - z["footsteps"][order, 3] + np.pi, 2 * np.pi) - np.pi,
        0.0,
        atol=1e-12,
    )
    # the obstacle and the safety areas (circles of the thresholds about base_footprint)
    (cylinder,) = messages["/obstacles"][0][1].markers
    assert cylinder.type == cylinder.CYLINDER
    assert (cylinder.pose.position.x, cylinder.scale.x) == pytest.approx((1.7, 0.24))
    rings = messages["/safety_areas"][0][1].markers
    radii = sorted(float(np.hypot(m.points[0].x, m.points[0].y)) for m in rings)
    assert radii == pytest.approx(
        [0.1, 1.0, 2.5]
    )  # d_stop, d_evasion = d_footstep = d_scale, d_track
    assert {m.header.frame_id for m in rings} == {"base_footprint"}


def test_fullbody_joint_states(fullbody_run: Path, tmp_path: Path) -> None:
    z = trajectory(fullbody_run)
    topics, messages = read(write_rosbag2(load_run(fullbody_run), tmp_path / "fb"))
    assert topics["/joint_states"] == ("sensor_msgs/msg/JointState", z["t"].size)
    model = mujoco.MjModel.from_xml_path(str(get_fullbody("nao").model_path))
    i = z["t"].size - 1
    msg = messages["/joint_states"][i][1]
    assert list(msg.name) == [model.joint(j).name for j in range(1, model.njnt)]
    np.testing.assert_allclose(msg.position, z["q"][i, 7:])


def test_rewriting_replaces_the_bag(fullbody_run: Path, tmp_path: Path) -> None:
    run = load_run(fullbody_run)
    bag = tmp_path / "bag"
    write_rosbag2(run, bag)
    write_rosbag2(run, bag)  # rosbags refuses an existing directory; the writer replaces it
    topics, _ = read(bag)
    assert topics["/tf"][1] == run.n
