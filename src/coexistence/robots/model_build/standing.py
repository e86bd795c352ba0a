"""Solve the nominal standing posture of a robot model by inverse kinematics (build time).

The posture puts both sole centres flat on the ground at ``y = +-foot_separation / 2``, the CoM
at ``(0, 0, com_height)`` (above the midpoint of the soles, at the LIP height of the gait), and
the torso upright; the remaining redundancy is resolved towards ``posture`` (joint name -> rad).
"""

from __future__ import annotations

from collections.abc import Mapping

import mink
import mujoco
import numpy as np


def solve_standing(
    xml: str,
    *,
    left_sole_site: str,
    right_sole_site: str,
    torso_body: str,
    root_body: str,
    com_height: float,
    foot_separation: float,
    posture: Mapping[str, float],
    iterations: int = 600,
    dt: float = 0.02,
) -> np.ndarray:
    """The standing qpos (nq,) of the model in ``xml``; raises if it does not converge."""
    model = mujoco.MjModel.from_xml_string(xml)
    q0 = model.qpos0.copy()
    for name, value in posture.items():
        q0[model.jnt_qposadr[model.joint(name).id]] = value
    configuration = mink.Configuration(model, q0)
    feet = {
        left_sole_site: np.array([0.0, foot_separation / 2.0, 0.0]),
        right_sole_site: np.array([0.0, -foot_separation / 2.0, 0.0]),
    }
    tasks: list[mink.Task] = []
    for site, pos in feet.items():
        task = mink.FrameTask(site, "site", position_cost=10.0, orientation_cost=10.0)
        task.set_target(mink.SE3.from_translation(pos))
        tasks.append(task)
    com = mink.ComTask(cost=10.0)
    com.set_target(np.array([0.0, 0.0, com_height]))
    torso = mink.FrameTask(torso_body, "body", position_cost=0.0, orientation_cost=5.0)
    torso.set_target(mink.SE3.from_rotation(mink.SO3.identity()))
    pelvis = mink.FrameTask(root_body, "body", position_cost=0.0, orientation_cost=5.0)
    pelvis.set_target(mink.SE3.from_rotation(mink.SO3.identity()))
    rest = mink.PostureTask(model, cost=0.01)
    rest.set_target(q0)
    tasks += [com, torso, pelvis, rest]
    constraints = [mink.EqualityConstraintTask(model, cost=100.0)] if model.neq else []
    limits = [mink.ConfigurationLimit(model, min_distance_from_limits=0.02)]
    for _ in range(iterations):
        v = mink.solve_ik(
            configuration,
            tasks,
            dt,
            "daqp",
            damping=1e-3,
            limits=limits,
            constraints=constraints,
        )
        configuration.integrate_inplace(v, dt)
    errors = [float(np.linalg.norm(t.compute_error(configuration))) for t in tasks[:3]]
    errors += [float(np.linalg.norm(t.compute_error(configuration)[3:])) for t in (torso, pelvis)]
    if max(errors) > 1e-3:  # 1 mm, 1 mrad
        raise RuntimeError(f"standing posture did not converge: task errors {errors}")
    return configuration.q.copy()
