"""Plots of the evasion behaviors (thesis Fig. 5.3-5.5), matplotlib with the Agg backend.

Every function returns a :class:`matplotlib.figure.Figure` (no pyplot state, no display); save it
with ``fig.savefig(path)``.
"""

from __future__ import annotations

from collections.abc import Sequence

import matplotlib

matplotlib.use("Agg")

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Polygon as PolygonPatch

from coexistence.behaviors.evasion.maneuver import EvasionManeuver
from coexistence.behaviors.evasion.unicycle import EvasionUnicycle
from coexistence.behaviors.pursuit_evasion import PursuitEvasionResult
from coexistence.gait.footsteps import Side
from coexistence.gait.support import foot_rectangle


def plot_unicycle_paths(
    unicycles: Sequence[EvasionUnicycle],
    labels: Sequence[str],
    *,
    duration: float,
    n_obs: Sequence[float] | None = None,
) -> Figure:
    """Evasion unicycle paths in the robot frame (Fig. 5.3): one per unicycle over
    ``duration`` (s of unicycle time), heading arrows along the path, the robot at the origin and
    optionally the approach direction n_obs (2,)."""
    fig = Figure(figsize=(6.0, 5.0))
    ax = fig.add_subplot()
    t = np.linspace(0.0, duration, 400)
    for unicycle, label in zip(unicycles, labels, strict=True):
        pose = unicycle.poses(t)
        (line,) = ax.plot(
            pose[:, 0], pose[:, 1], label=f"{label} (theta_eva = {unicycle.theta_eva:.2f} rad)"
        )
        every = slice(None, None, 50)
        ax.quiver(
            pose[every, 0],
            pose[every, 1],
            np.cos(pose[every, 2]),
            np.sin(pose[every, 2]),
            color=line.get_color(),
            width=0.004,
            scale=25,
        )
    ax.plot([0.0], [0.0], "ko", label="robot at detection")
    if n_obs is not None:
        ax.annotate(
            "n_obs",
            xy=(0.3 * n_obs[0], 0.3 * n_obs[1]),
            xytext=(0.0, 0.0),
            arrowprops={"arrowstyle": "->", "color": "tab:red"},
            color="tab:red",
        )
    ax.set_xlabel("x (m, robot frame)")
    ax.set_ylabel("y (m, robot frame)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title("Evasion unicycle (eq. 5.6-5.11): arrows show the body heading")
    fig.tight_layout()
    return fig


def plot_evasion_footsteps(maneuver: EvasionManeuver, *, sample_period: float = 0.01) -> Figure:
    """Footsteps around the evasion path with the planned CoM and ZMP (Fig. 5.4): left the
    footsteps and the unicycle path, right the CoM and ZMP over the soles (world frame)."""
    fig = Figure(figsize=(11.0, 5.0))
    left, right = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    plan, foot = maneuver.plan, maneuver.params.foot
    feet = [plan.foot(j) for j in range(-1, plan.n_steps + 1)]
    tau = np.linspace(0.0, maneuver.unicycle_duration, 300)
    path = maneuver.unicycle_poses(maneuver.start_time + tau)
    t = np.arange(maneuver.start_time, maneuver.end_time + 1.0, sample_period)
    samples = maneuver.com_samples(t)
    for ax in (left, right):
        for f in feet:
            color = "tab:blue" if f.side is Side.LEFT else "tab:orange"
            ax.add_patch(
                PolygonPatch(foot_rectangle(f, foot), closed=True, fill=False, edgecolor=color)
            )
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.grid(True, alpha=0.3)
    left.plot(path[:, 0], path[:, 1], "k--", label="unicycle path")
    left.plot(maneuver.poses[:, 0], maneuver.poses[:, 1], "k.", label="samples every Delta t")
    left.set_title(f"Footsteps ({maneuver.strategy.value}, {plan.n_steps} steps)")
    left.legend(loc="best", fontsize="small")
    right.plot(samples.zmp[:, 0], samples.zmp[:, 1], color="tab:green", label="ZMP")
    right.plot(samples.com[:, 0], samples.com[:, 1], color="tab:red", label="CoM (bounded)")
    right.set_title("Planned CoM and ZMP")
    right.legend(loc="best", fontsize="small")
    fig.tight_layout()
    return fig


def plot_pursuit_evasion(result: PursuitEvasionResult) -> Figure:
    """Pursuer (red) and evader (blue) paths (Fig. 5.5), start marked by a circle."""
    fig = Figure(figsize=(6.0, 6.0))
    ax = fig.add_subplot()
    for poses, color, label in (
        (result.pursuer, "tab:red", "pursuer"),
        (result.evader, "tab:blue", "evader"),
    ):
        ax.plot(poses[:, 0], poses[:, 1], color=color, label=label)
        ax.plot(poses[0, 0], poses[0, 1], "o", color=color)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best")
    ax.set_title("Pursuit-evasion with unicycles")
    fig.tight_layout()
    return fig
