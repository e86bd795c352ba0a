"""The static MuJoCo scene: one robot, a floor, people (mocap capsules) and static obstacles.

Built once with :func:`build_scene` (MjSpec), then never modified while the loop runs: the
mutable state lives in :class:`coexistence.plants.mujoco.simulation.FullBodySimulation`.

Collision bits: robot geoms ``contype=1 conaffinity=2`` (from the robot MJCF), the floor,
people and obstacles ``contype=2 conaffinity=1``. The robot touches everything in the scene
but not itself; people and obstacles do not touch the floor or each other.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from functools import cached_property

import mujoco
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError, require_finite, require_positive
from coexistence.plants.mujoco.sensors import add_sensors
from coexistence.robots.fullbody import FullBodyConstants

WORLD_CONTYPE = 2
WORLD_CONAFFINITY = 1
ROBOT_CONTYPE = 1


@dataclass(frozen=True)
class PersonSpec:
    """A person: a vertical capsule standing on the floor, moved kinematically (mocap).

    Attributes:
        name: unique name (the MuJoCo body is ``person_<name>``).
        position: initial (x, y) of the axis (m, world).
        radius: capsule radius (m).
        height: total height (m), > 2 radius.
    """

    name: str
    position: tuple[float, float]
    radius: float = 0.25
    height: float = 1.75

    def __post_init__(self) -> None:
        require_finite("person position (m)", self.position)
        require_positive("person radius (m)", self.radius)
        if not self.height > 2.0 * self.radius:
            raise ParameterError(
                f"person height {self.height} m must exceed twice its radius {self.radius} m"
            )


@dataclass(frozen=True)
class CylinderSpec:
    """A static vertical cylinder: axis at (x, y) (m), radius and height (m)."""

    name: str
    position: tuple[float, float]
    radius: float
    height: float

    def __post_init__(self) -> None:
        require_finite("cylinder position (m)", self.position)
        require_positive("cylinder radius (m)", self.radius)
        require_positive("cylinder height (m)", self.height)


@dataclass(frozen=True)
class BoxSpec:
    """A static box on the floor: centre (x, y) (m), size (length, width, height) (m), yaw
    (rad). A wall is a thin, long box (see :func:`wall`)."""

    name: str
    position: tuple[float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0

    def __post_init__(self) -> None:
        require_finite("box position (m)", self.position)
        for s in self.size:
            require_positive("box size (m)", s)
        require_finite("box yaw (rad)", self.yaw)


def wall(
    name: str, start: tuple[float, float], end: tuple[float, float], *, thickness: float = 0.1,
    height: float = 2.0,
) -> BoxSpec:  # fmt: skip
    """A wall from ``start`` to ``end`` (m, world xy) as a :class:`BoxSpec`."""
    dx, dy = end[0] - start[0], end[1] - start[1]
    length = math.hypot(dx, dy)
    require_positive("wall length (m)", length)
    centre = ((start[0] + end[0]) / 2.0, (start[1] + end[1]) / 2.0)
    return BoxSpec(name, centre, (length, thickness, height), math.atan2(dy, dx))


@dataclass(frozen=True)
class SceneSpec:
    """What to put around the robot.

    Attributes:
        people: people (mocap capsules).
        cylinders, boxes: static obstacles.
        robot_position: initial (x, y) of the robot (m); robot_yaw: heading (rad).
        timestep: physics step (s), 1-2 ms.
        floor_size: half side of the floor (m).
        sensors: add the IMU, encoders and sole force sensors
            (:func:`~coexistence.plants.mujoco.sensors.add_sensors`).
    """

    people: Sequence[PersonSpec] = ()
    cylinders: Sequence[CylinderSpec] = ()
    boxes: Sequence[BoxSpec] = ()
    robot_position: tuple[float, float] = (0.0, 0.0)
    robot_yaw: float = 0.0
    timestep: float = 0.001
    floor_size: float = 20.0
    sensors: bool = False

    def __post_init__(self) -> None:
        if not 0.0005 <= self.timestep <= 0.002:
            raise ParameterError(f"timestep must be in [0.5, 2] ms, got {self.timestep} s")
        names = [p.name for p in self.people]
        names += [c.name for c in self.cylinders] + [b.name for b in self.boxes]
        if len(set(names)) != len(names):
            raise ParameterError(f"scene object names must be unique, got {names}")


@dataclass(frozen=True)
class FullBodyScene:
    """The compiled scene (static) and the indices the simulation needs.

    Attributes:
        model: the MuJoCo model (do not modify).
        robot: the robot's constants.
        spec: what the scene was built from.
        robot_geoms: ids of the robot's geoms, shape (n,).
        foot_geoms: ids of the left and right foot geoms.
        floor_geom: id of the floor.
        lower_body_bodies: ids of the bodies moved by a leg joint (the rest is upper body).
        person_bodies: person name -> mocap body id; person_geoms: name -> geom id.
        obstacle_geoms: obstacle name -> geom id.
        root_body, torso_body: body ids.
        stand_qpos: the standing configuration with the scene's initial robot pose (nq,).
    """

    model: mujoco.MjModel
    robot: FullBodyConstants
    spec: SceneSpec
    robot_geoms: np.ndarray
    foot_geoms: tuple[int, int]
    floor_geom: int
    lower_body_bodies: frozenset[int]
    person_bodies: dict[str, int] = field(default_factory=dict)
    person_geoms: dict[str, int] = field(default_factory=dict)
    obstacle_geoms: dict[str, int] = field(default_factory=dict)
    root_body: int = 1
    torso_body: int = 1
    stand_qpos: np.ndarray = field(default_factory=lambda: np.zeros(0))

    @cached_property
    def robot_geom_mask(self) -> NDArray[np.bool_]:
        """(ngeom,) True on the robot's geoms (:attr:`robot_geoms`)."""
        mask = np.zeros(self.model.ngeom, dtype=bool)
        mask[np.asarray(self.robot_geoms, dtype=np.int64)] = True
        mask.setflags(write=False)
        return mask

    @cached_property
    def control_substeps(self) -> int:
        """Physics steps per control period (of the model's timestep when first read)."""
        return max(1, round(self.robot.control_period / self.model.opt.timestep))


_SOLE_SITES_SIZE = 8
_SOLE_SITES: dict[int, tuple[FullBodyScene, tuple[int, int]]] = {}


def sole_site_ids(scene: FullBodyScene) -> tuple[int, int]:
    """(left, right) sole site ids of ``scene``'s model (looked up once per scene; the same in
    a simulation's copy of the model)."""
    entry = _SOLE_SITES.get(id(scene))
    if entry is None or entry[0] is not scene:
        robot, model = scene.robot, scene.model
        ids = (model.site(robot.left_foot.sole_site).id, model.site(robot.right_foot.sole_site).id)
        if len(_SOLE_SITES) >= _SOLE_SITES_SIZE:
            _SOLE_SITES.pop(next(iter(_SOLE_SITES)))
        entry = (scene, ids)
        _SOLE_SITES[id(scene)] = entry
    return entry[1]


def look_at_quat(forward: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of a MuJoCo camera looking along ``forward`` (3,), z up."""
    f = forward / np.linalg.norm(forward)
    x = np.cross(f, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(-f, x)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.column_stack([x, y, -f]).ravel())
    return quat


def _yaw_quat(yaw: float) -> list[float]:
    return [math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)]


def build_scene(robot: FullBodyConstants, spec: SceneSpec | None = None) -> FullBodyScene:
    """Compile the robot model of ``robot`` into a scene described by ``spec``."""
    spec = spec or SceneSpec()
    s = mujoco.MjSpec.from_file(str(robot.model_path))
    s.option.timestep = spec.timestep
    s.visual.global_.offwidth = 1920
    s.visual.global_.offheight = 1080
    s.visual.quality.shadowsize = 2048
    s.visual.headlight.ambient = [0.35, 0.35, 0.35]
    s.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    grid = s.add_texture(
        name="grid", type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER, rgb1=[0.82, 0.84, 0.86],
        rgb2=[0.72, 0.74, 0.77], width=512, height=512,
    )  # fmt: skip
    del grid
    s.add_texture(
        name="sky", type=mujoco.mjtTexture.mjTEXTURE_SKYBOX,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_GRADIENT, rgb1=[0.75, 0.82, 0.9],
        rgb2=[0.95, 0.96, 0.98], width=256, height=256,
    )  # fmt: skip
    floor_mat = s.add_material(name="floor", texrepeat=[1.0, 1.0], texuniform=True)
    floor_mat.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    world = s.worldbody
    world.add_geom(
        name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[spec.floor_size, spec.floor_size, 0.1], material="floor",
        contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY, condim=3, friction=[1.0, 0.02, 0.001],
    )  # fmt: skip
    for p in spec.people:
        body = world.add_body(name=f"person_{p.name}", mocap=True, pos=[*p.position, 0.0])
        body.add_geom(
            name=f"person_{p.name}", type=mujoco.mjtGeom.mjGEOM_CAPSULE, size=[p.radius, 0, 0],
            fromto=[0, 0, p.radius, 0, 0, p.height - p.radius], rgba=[0.85, 0.45, 0.35, 1.0],
            contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY,
        )  # fmt: skip
    for c in spec.cylinders:
        world.add_geom(
            name=f"obstacle_{c.name}", type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[c.radius, c.height / 2.0, 0], pos=[*c.position, c.height / 2.0],
            rgba=[0.45, 0.5, 0.6, 1.0], contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY,
        )  # fmt: skip
    for b in spec.boxes:
        world.add_geom(
            name=f"obstacle_{b.name}", type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[b.size[0] / 2.0, b.size[1] / 2.0, b.size[2] / 2.0],
            pos=[*b.position, b.size[2] / 2.0], quat=_yaw_quat(b.yaw),
            rgba=[0.55, 0.5, 0.45, 1.0], contype=WORLD_CONTYPE, conaffinity=WORLD_CONAFFINITY,
        )  # fmt: skip
    root = s.body(robot.root_body)
    # the key light follows the robot (a fixed one left a robot walking away in the dark)
    root.add_light(
        name="key", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM, pos=[0, 0, 4], dir=[0, 0, -1],
        diffuse=[0.6, 0.6, 0.6], castshadow=True,
    )  # fmt: skip
    tracking = root.add_camera(name="tracking", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM)
    distance = 4.0 * robot.standing_com_height
    offset = np.array([0.7 * distance, -0.8 * distance, 0.3 * distance])
    tracking.pos = offset
    tracking.quat = look_at_quat(-offset)
    # A wider, higher view for snapshot strips (thesis figures): the robot and the people and
    # obstacles within a few metres of it.
    overview = root.add_camera(name="overview", mode=mujoco.mjtCamLight.mjCAMLIGHT_TRACKCOM)
    far = np.array([-0.8 * distance, -2.1 * distance, 2.1 * distance])
    overview.pos = far
    overview.quat = look_at_quat(-far + np.array([0.7 * distance, 0.0, 0.0]))
    if spec.sensors:
        add_sensors(s, robot)
    model = s.compile()

    geom_body = model.geom_bodyid
    robot_root = model.body(robot.root_body).id
    in_robot = np.array([_descends(model, b, robot_root) for b in geom_body])
    leg_bodies: set[int] = set()
    for j in robot.leg_joints_left + robot.leg_joints_right:
        leg_bodies.add(int(model.jnt_bodyid[model.joint(j).id]))
    lower = frozenset(
        b for b in range(model.nbody) if any(_descends(model, b, leg) for leg in leg_bodies)
    )
    key = model.key(robot.stand_keyframe).id
    qpos = model.key_qpos[key].copy()
    yaw = spec.robot_yaw
    rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
    qpos[:2] = rot @ qpos[:2] + np.asarray(spec.robot_position)
    q = np.zeros(4)
    mujoco.mju_mulQuat(q, np.array(_yaw_quat(yaw)), qpos[3:7].copy())
    qpos[3:7] = q
    return FullBodyScene(
        model=model,
        robot=robot,
        spec=spec,
        robot_geoms=np.flatnonzero(in_robot),
        foot_geoms=(model.geom(robot.left_foot.geom).id, model.geom(robot.right_foot.geom).id),
        floor_geom=model.geom("floor").id,
        lower_body_bodies=lower,
        person_bodies={p.name: model.body(f"person_{p.name}").id for p in spec.people},
        person_geoms={p.name: model.geom(f"person_{p.name}").id for p in spec.people},
        obstacle_geoms={
            name: model.geom(f"obstacle_{name}").id
            for name in [c.name for c in spec.cylinders] + [b.name for b in spec.boxes]
        },
        root_body=robot_root,
        torso_body=model.body(robot.torso_body).id,
        stand_qpos=qpos,
    )


def _descends(model: mujoco.MjModel, body: int, ancestor: int) -> bool:
    while body > 0:
        if body == ancestor:
            return True
        body = int(model.body_parentid[body])
    return ancestor == 0
