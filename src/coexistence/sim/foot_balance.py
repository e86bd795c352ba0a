"""Balance figures of a full-body run that can fail: per-foot centre of pressure, slip, friction.

The centre of pressure (CoP) of all the contact forces lies inside the contact area by
construction, so "ZMP inside the support polygon" says nothing on the full body. What does:

- **CoP vs plan**: the distance between the measured CoP and the IS-MPC's planned ZMP (both in
  the world, whenever a foot is loaded): rms and 95th percentile;
- **CoP on the edge**: the share of the time a loaded foot has its own CoP within
  :data:`EDGE_DISTANCE` of its sole's border (the foot is about to roll over that edge);
- **slip**: the motion of a loaded sole over one stance (translation of the sole centre and
  yaw, from touch-down to lift-off; summed tick to tick while the foot stays loaded);
- **friction-cone use**: max over loaded feet and ticks of |f_t| / (mu f_n) of the foot's
  resultant force (1 = at the Coulomb limit, mu the larger friction coefficient of sole and
  floor, MuJoCo's default combination);
- **tilt**: the largest torso tilt from the vertical (rad).

A foot is *loaded* when its normal force exceeds :data:`LOADED_SHARE` of the robot's weight.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from coexistence.plants.mujoco.simulation import FullBodySimulation
from coexistence.plants.mujoco.state import measure_zmp

FloatArray = NDArray[np.float64]

EDGE_DISTANCE = 0.002
"""A foot's CoP this close to its sole's border (m) counts as on the edge."""
LOADED_SHARE = 0.05
"""Share of the robot's weight above which a foot counts as loaded."""
FRICTION_LIMIT = 0.95
"""A foot using this share of its friction cone or more counts as at the limit (sliding)."""


@dataclass(frozen=True)
class BalanceFigures:
    """Balance figures of a run (module docstring), SI units.

    Attributes:
        cop_vs_plan_rms_m, cop_vs_plan_p95_m, cop_vs_plan_max_m: |measured CoP - planned ZMP|
            over the ticks with a loaded foot (world).
        cop_on_edge_share: share of loaded-foot ticks with that foot's CoP within
            :data:`EDGE_DISTANCE` of its sole border (0..1).
        cop_on_edge_single_support_share: the same over single-support ticks only.
        max_slip_m, max_slip_yaw_rad: the largest translation / yaw of a sole over one stance.
        max_friction_use: max |f_t| / (mu f_n) of a loaded foot's resultant (1 = slipping);
            friction_use_p99: its 99th percentile over loaded-foot ticks;
            friction_limit_share: the share of loaded-foot ticks at :data:`FRICTION_LIMIT` or
            more of the cone.
        max_tilt_rad: the largest torso tilt.
    """

    cop_vs_plan_rms_m: float
    cop_vs_plan_p95_m: float
    cop_vs_plan_max_m: float
    cop_on_edge_share: float
    cop_on_edge_single_support_share: float
    max_slip_m: float
    max_slip_yaw_rad: float
    max_friction_use: float
    friction_use_p99: float
    friction_limit_share: float
    max_tilt_rad: float


def border_distance(local: FloatArray, half: FloatArray) -> float:
    """Distance (m) of a point ``local`` (2,) (sole frame, m) to the border of the sole
    rectangle of half extents ``half`` (2,): positive inside, negative outside (the inside
    distance exactly; outside, the larger of the two per-axis excesses)."""
    return float(np.min(half - np.abs(local)))


class FootBalance:
    """Accumulates :class:`BalanceFigures` tick by tick (:meth:`record`). Mutable."""

    def __init__(self, simulation: FullBodySimulation) -> None:
        self._sim = simulation
        scene = simulation.scene
        model = simulation.model
        robot = scene.robot
        self._geoms = scene.foot_geoms
        self._sites = tuple(model.site(f.sole_site).id for f in (robot.left_foot, robot.right_foot))
        self._half = tuple(model.geom_size[g][:2].copy() for g in self._geoms)
        floor_mu = float(model.geom_friction[scene.floor_geom][0])
        self._mu = tuple(max(floor_mu, float(model.geom_friction[g][0])) for g in self._geoms)
        self._loaded_force = LOADED_SHARE * simulation.weight
        self._cop_error: list[float] = []
        self._edge = [0, 0]  # on-edge ticks, loaded-foot ticks
        self._edge_single = [0, 0]
        self._slip = [np.zeros(2), np.zeros(2)]  # per foot, this stance: sum |dxy|, sum |dyaw|
        self._previous: list[tuple[FloatArray, float] | None] = [None, None]
        self._max_slip = 0.0
        self._max_slip_yaw = 0.0
        self._friction: list[float] = []
        self._tilt = 0.0

    def record(self, planned_zmp: FloatArray | None, cop: FloatArray | None, tilt: float) -> None:
        """Fold in the state at the end of one tick: the planned ZMP (2,) and the measured CoP
        (2,) (m, world; None when not defined) and the torso tilt (rad)."""
        sim = self._sim
        data = sim.data
        contacts = sim.floor_contacts()  # the ones of the last physics step, computed once
        self._tilt = max(self._tilt, float(tilt))
        on_edge = []
        for i, geom in enumerate(self._geoms):
            own = [c for c in contacts if c[0] == geom]  # (geom, point, force) of this foot
            force = np.zeros(3)
            if own:  # the contacts' forces summed in their order (as np.sum over axis 0)
                force = own[0][2].copy()
                for _, _, f in own[1:]:
                    force += f
            loaded = float(force[2]) > self._loaded_force
            site = self._sites[i]
            centre = data.site_xpos[site]
            rot = data.site_xmat[site].reshape(3, 3)
            self._update_slip(i, loaded, centre[:2].copy(), math.atan2(rot[1, 0], rot[0, 0]))
            if not loaded:
                continue
            tangential = math.hypot(float(force[0]), float(force[1]))
            self._friction.append(tangential / (self._mu[i] * float(force[2])))
            own_cop = measure_zmp(own)  # this foot's CoP (2,) (m, world)
            assert own_cop is not None  # the foot is loaded
            local = rot[:2, :2].T @ (own_cop - centre[:2])
            on_edge.append(border_distance(local, self._half[i]) < EDGE_DISTANCE)
        self._edge[0] += sum(on_edge)
        self._edge[1] += len(on_edge)
        if len(on_edge) == 1:
            self._edge_single[0] += on_edge[0]
            self._edge_single[1] += 1
        if on_edge and cop is not None and planned_zmp is not None:
            self._cop_error.append(float(np.linalg.norm(np.asarray(cop) - planned_zmp)))

    def _update_slip(self, i: int, loaded: bool, xy: FloatArray, yaw: float) -> None:
        previous = self._previous[i]
        acc = self._slip[i]
        if loaded and previous is not None:
            acc[0] += float(np.linalg.norm(xy - previous[0]))
            acc[1] += abs(math.remainder(yaw - previous[1], 2.0 * math.pi))
            self._max_slip = max(self._max_slip, float(acc[0]))
            self._max_slip_yaw = max(self._max_slip_yaw, float(acc[1]))
        if not loaded:
            acc[:] = 0.0
        self._previous[i] = (xy, yaw) if loaded else None

    def figures(self) -> BalanceFigures:
        """The figures over every tick recorded."""
        errors = np.array(self._cop_error) if self._cop_error else np.zeros(1)
        return BalanceFigures(
            cop_vs_plan_rms_m=float(np.sqrt(np.mean(errors**2))),
            cop_vs_plan_p95_m=float(np.percentile(errors, 95)),
            cop_vs_plan_max_m=float(np.max(errors)),
            cop_on_edge_share=self._edge[0] / max(self._edge[1], 1),
            cop_on_edge_single_support_share=self._edge_single[0] / max(self._edge_single[1], 1),
            max_slip_m=self._max_slip,
            max_slip_yaw_rad=self._max_slip_yaw,
            max_friction_use=max(self._friction, default=0.0),
            friction_use_p99=float(np.percentile(self._friction, 99)) if self._friction else 0.0,
            friction_limit_share=(
                float(np.mean(np.array(self._friction) >= FRICTION_LIMIT))
                if self._friction
                else 0.0
            ),
            max_tilt_rad=self._tilt,
        )
