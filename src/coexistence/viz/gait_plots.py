"""Gait plots: top view with footprints, and CoM/ZMP against time (like thesis Fig. 3.2)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle
from matplotlib.patches import Polygon as PolygonPatch

from coexistence.framework.recording import Recording
from coexistence.gait.footsteps import Footstep, Side
from coexistence.gait.support import foot_rectangle
from coexistence.gait.timing import FootGeometry
from coexistence.world.shapes import Disc, Polygon, Segment, Shape

COM_COLOR = "tab:blue"
ZMP_COLOR = "tab:red"


def draw_footprints(ax: plt.Axes, footsteps: np.ndarray, foot: FootGeometry) -> None:
    """Draw footsteps rows (t, x, y, yaw, side) as sole rectangles (left green, right grey)."""
    for row in footsteps:
        step = Footstep(x=row[1], y=row[2], yaw=row[3], side=Side(int(row[4])))
        color = "tab:green" if step.side is Side.LEFT else "tab:gray"
        ax.add_patch(
            PolygonPatch(
                foot_rectangle(step, foot), closed=True, fill=False, edgecolor=color, linewidth=0.8
            )
        )


def draw_obstacles(ax: plt.Axes, shapes: Sequence[Shape]) -> None:
    """Draw planar obstacles (discs, thick segments, polygons) in grey."""
    for shape in shapes:
        if isinstance(shape, Disc):
            ax.add_patch(Circle(tuple(shape.center), shape.radius, color="0.6", alpha=0.7))
        elif isinstance(shape, Segment):
            ax.plot(
                [shape.a[0], shape.b[0]],
                [shape.a[1], shape.b[1]],
                color="0.6",
                lw=max(2.0, 200.0 * shape.radius),
                solid_capstyle="round",
            )
        elif isinstance(shape, Polygon):
            ax.add_patch(PolygonPatch(shape.vertices, closed=True, color="0.6", alpha=0.7))


def plot_top_view(
    recording: Recording,
    foot: FootGeometry,
    path: str | Path,
    *,
    title: str = "",
    obstacles: Sequence[Shape] = (),
) -> None:
    """Top view: footprints, CoM and ZMP paths, people's paths and obstacles (m)."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    draw_obstacles(ax, obstacles)
    draw_footprints(ax, recording.footsteps, foot)
    ax.plot(recording.zmp[:, 0], recording.zmp[:, 1], color=ZMP_COLOR, lw=1.0, label="ZMP")
    ax.plot(recording.com[:, 0], recording.com[:, 1], color=COM_COLOR, lw=1.5, label="CoM")
    humans = recording.extra.get("humans")
    if humans is not None:
        for i in range(humans.shape[1]):
            walked = humans[:, i]
            ax.plot(
                walked[:, 0],
                walked[:, 1],
                color="tab:orange",
                lw=1.0,
                ls="--",
                label="people" if i == 0 else None,
            )
            seen = np.flatnonzero(np.isfinite(walked[:, 0]))
            if seen.size:
                ax.plot(*walked[seen[-1]], marker="o", color="tab:orange")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or "top view")
    ax.legend(loc="best")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_com_zmp_time(recording: Recording, path: str | Path, *, title: str = "") -> None:
    """x(t) and y(t) of the CoM (blue) and the reference ZMP (red), like thesis Fig. 3.2."""
    fig, axes = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    for axis, ax in enumerate(axes):
        name = "xy"[axis]
        ax.plot(recording.t, recording.zmp[:, axis], color=ZMP_COLOR, lw=1.0, label="ZMP")
        ax.plot(recording.t, recording.com[:, axis], color=COM_COLOR, lw=1.5, label="CoM")
        ax.set_ylabel(f"{name} [m]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best")
    axes[0].set_title(title or "CoM and ZMP")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
