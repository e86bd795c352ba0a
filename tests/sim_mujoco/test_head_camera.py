"""Head camera (sec. 6.2 perception): frames, detections against an independent pinhole
projection, and a closed visual-tracking loop on NAO's neck."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from coexistence.behaviors.visual_tracking import (
    VisualServoParameters,
    gaze_correction,
    image_error,
)
from coexistence.errors import LifecycleError, ParameterError, UnknownChoiceError
from coexistence.plants.mujoco import FullBodySimulation, PersonSpec, SceneSpec, build_scene
from coexistence.plants.mujoco.head_camera import (
    CameraFrame,
    CameraIntrinsics,
    HeadCamera,
    camera_pose,
    scene_candidates,
)
from coexistence.plants.mujoco.render import RenderingUnavailable
from coexistence.robots import get_fullbody

PERSON = PersonSpec("p", (2.0, 0.3))


def open_camera(sim: FullBodySimulation, **kwargs) -> HeadCamera:
    try:
        return HeadCamera(sim, sim.scene.robot.head_camera, **kwargs)
    except RenderingUnavailable as error:
        pytest.skip(f"no offscreen GL back end: {error}")


@pytest.fixture(scope="module")
def nao():
    scene = build_scene(get_fullbody("nao"), SceneSpec(people=[PERSON]))
    sim = FullBodySimulation(scene)
    camera = open_camera(sim)
    yield sim, camera
    camera.close()


def project_world(frame, point) -> np.ndarray:
    """Pixel (u, v) of a world point: written out here, not via CameraIntrinsics.project."""
    p = frame.rotation.T @ (np.asarray(point, dtype=float) - frame.position)
    f = 0.5 * frame.intrinsics.height / math.tan(0.5 * math.radians(47.6))
    return np.array([80.0 + f * p[0] / -p[2], 60.0 - f * p[1] / -p[2]])


def test_intrinsics_of_the_nao_camera():
    scene = build_scene(get_fullbody("nao"))
    intrinsics = CameraIntrinsics.of(scene.model, "head_camera", 160, 120)
    assert intrinsics.fovy == pytest.approx(math.radians(47.6))
    assert intrinsics.focal == pytest.approx(60.0 / math.tan(math.radians(23.8)))
    np.testing.assert_allclose(intrinsics.project(np.array([0.0, 0.0, -2.0])), [80.0, 60.0])
    np.testing.assert_allclose(
        intrinsics.project(np.array([[0.1, 0.2, -1.0]])),
        [[80.0 + 0.1 * intrinsics.focal, 60.0 - 0.2 * intrinsics.focal]],
    )
    with pytest.raises(ParameterError):
        intrinsics.project(np.array([0.0, 0.0, 1.0]))  # behind the camera
    with pytest.raises(UnknownChoiceError, match="head_camera"):
        CameraIntrinsics.of(scene.model, "eye", 160, 120)
    with pytest.raises(ParameterError):
        CameraIntrinsics(0, 120, 1.0)


def test_frame_shapes_and_pose(nao):
    sim, camera = nao
    frame = camera.render()
    assert frame.rgb.shape == (120, 160, 3) and frame.rgb.dtype == np.uint8
    assert frame.segmentation.shape == (120, 160) and frame.depth.shape == (120, 160)
    assert frame.rgb.std() > 5.0
    assert (frame.segmentation == -1).any()  # the sky
    assert np.all(np.isfinite(frame.depth)) and frame.depth.min() > 0.0
    assert not frame.rgb.flags.writeable and not frame.segmentation.flags.writeable
    position, rotation = camera_pose(sim.model, sim.data, camera.camera_id)
    np.testing.assert_array_equal(frame.position, position)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
    assert -rotation[0, 2] > 0.99  # NAO looks ahead (+x), about 1.4 deg down
    with pytest.raises(ParameterError):
        camera_pose(sim.model, sim.data, sim.model.ncam)


def test_person_is_detected_at_its_projection(nao):
    sim, camera = nao
    frame = camera.render()
    (person,) = camera.detect(frame, scene_candidates(sim.scene))
    assert person.name == "p" and person.geom == sim.scene.person_geoms["p"]
    # u: the person's axis at the camera height; v: the middle of the capsule's image, from
    # its lowest point (the axis on the floor) to its top (1.75 m), clipped by the image
    x, y = PERSON.position
    axis = project_world(frame, [x, y, frame.position[2]])
    assert person.centroid[0] == pytest.approx(axis[0], abs=1.5)
    bottom = project_world(frame, [x, y, 0.0])[1]
    top = project_world(frame, [x, y, PERSON.height])[1]
    middle = 0.5 * (min(bottom, 120.0) + max(top, 0.0))
    assert person.centroid[1] == pytest.approx(middle, abs=2.5)
    u0, v0, u1, v1 = person.bbox
    assert u0 < person.centroid[0] < u1 and v0 < person.centroid[1] < v1
    assert v0 == 0 and v1 == pytest.approx(bottom, abs=2.0)
    # width of the blob: the capsule's diameter seen at its distance
    distance = np.hypot(x - frame.position[0], y - frame.position[1])
    focal = 60.0 / math.tan(math.radians(23.8))
    assert u1 - u0 == pytest.approx(2.0 * PERSON.radius * focal / distance, abs=2.5)
    # depth: the nearest surface point of the capsule, Euclidean, within 5 cm
    nearest_axis = np.array([x, y, frame.position[2]])
    surface = np.linalg.norm(nearest_axis - frame.position) - PERSON.radius
    assert person.depth == pytest.approx(surface, abs=0.05)


def test_person_behind_is_not_detected_and_min_pixels_filters():
    scene = build_scene(get_fullbody("nao"), SceneSpec(people=[PersonSpec("p", (-2.0, 0.0))]))
    sim = FullBodySimulation(scene)
    with open_camera(sim) as camera:
        frame = camera.render()
        assert camera.detect(frame, scene_candidates(scene)) == ()
        # the robot's own geoms, which the camera may see, are not candidates
        assert not set(scene_candidates(scene)) & set(scene.robot_geoms.tolist())
        sim.set_person_position("p", np.array([2.0, 0.3]))
        mujoco.mj_forward(sim.model, sim.data)
        frame = camera.render()
        assert len(camera.detect(frame, scene_candidates(scene))) == 1
    with open_camera(sim, min_pixels=10_000) as picky:
        assert picky.detect(picky.render(), scene_candidates(scene)) == ()


def test_detections_are_sorted_closest_first():
    people = [PersonSpec("far", (3.5, -0.5)), PersonSpec("near", (1.5, 0.45))]
    scene = build_scene(get_fullbody("nao"), SceneSpec(people=people))
    sim = FullBodySimulation(scene)
    with open_camera(sim) as camera:
        detections = camera.detect(camera.render(), scene_candidates(scene))
    assert [d.name for d in detections] == ["near", "far"]
    assert detections[0].depth < detections[1].depth
    assert detections[0].pixels > detections[1].pixels


def test_bad_arguments_and_close():
    scene = build_scene(get_fullbody("nao"))
    sim = FullBodySimulation(scene)
    with pytest.raises(UnknownChoiceError, match="tracking"):
        HeadCamera(sim, "eye")
    with pytest.raises(ParameterError):
        HeadCamera(sim, "head_camera", width=4000)
    with pytest.raises(ParameterError):
        HeadCamera(sim, "head_camera", min_pixels=0)
    camera = open_camera(sim)
    with camera:
        camera.render()
    assert camera.closed
    with pytest.raises(LifecycleError):
        camera.render()
    camera.close()  # idempotent


def test_closed_loop_centres_an_off_centre_person():
    """The law on NAO's neck: pan = HeadYaw rate, tilt = HeadPitch rate (both axes' signs
    agree with the law's: yaw about +z turns left, pitch about the head's +y turns down); the
    camera runs at 25 Hz, the joint targets are integrated every 10 ms period."""
    scene = build_scene(get_fullbody("nao"), SceneSpec(people=[PersonSpec("p", (2.0, 0.8))]))
    sim = FullBodySimulation(scene)
    neck = sim.actuators_of(("HeadYaw", "HeadPitch"))
    params = VisualServoParameters()
    period, frames_every = scene.robot.control_period, 4
    candidates = scene_candidates(scene)
    targets = sim.data.ctrl.copy()
    with open_camera(sim) as camera:

        def error() -> tuple[np.ndarray, CameraFrame]:
            frame = camera.render()
            (person,) = camera.detect(frame, candidates)
            return image_error(person.centroid, frame.intrinsics), frame

        e0, _ = error()
        assert np.linalg.norm(e0) * camera.intrinsics.focal > 0.3 * 160  # clearly off centre
        rates = np.zeros(2)
        for k in range(150):  # 1.5 s
            if k % frames_every == 0:
                e, frame = error()
                c = gaze_correction(e, frame.rotation, params)
                rates = np.array([c.pan_rate, c.tilt_rate])
            targets[neck] += rates * period
            sim.step(targets)
        e, _ = error()
    assert np.linalg.norm(e) * camera.intrinsics.focal < 0.05 * 160
    assert targets[neck][0] > 0.3  # turned left, towards the person at y = 0.8 m
    assert not sim.state().fell
