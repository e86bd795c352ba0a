"""Gait plots: top view with footprints, and CoM/ZMP against time (like thesis Fig. 3.2)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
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


TIME_MARK_PERIOD = 5.0
"""People's paths are marked every this many seconds (s) in the top view."""


def plot_top_view(
    recording: Recording,
    foot: FootGeometry,
    path: str | Path,
    *,
    title: str = "",
    obstacles: Sequence[Shape] = (),
) -> None:
    """Write :func:`top_view_figure` to ``path``."""
    fig = top_view_figure(recording, foot, title=title, obstacles=obstacles)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def top_view_figure(
    recording: Recording, foot: FootGeometry, *, title: str = "", obstacles: Sequence[Shape] = ()
) -> Figure:
    """Top view: footprints (left green, right grey), CoM and ZMP paths, people's paths with
    time marks every :data:`TIME_MARK_PERIOD`, obstacles (m); the extent fits what is drawn
    (people out of the scene, NaN, are left out)."""
    fig, ax = plt.subplots(figsize=(8, 4.5))
    draw_obstacles(ax, obstacles)
    draw_footprints(ax, recording.footsteps, foot)
    ax.plot(recording.zmp[:, 0], recording.zmp[:, 1], color=ZMP_COLOR, lw=1.0, label="ZMP")
    ax.plot(recording.com[:, 0], recording.com[:, 1], color=COM_COLOR, lw=1.5, label="CoM")
    points = [recording.com[:, :2], recording.zmp, recording.footsteps[:, 1:3]]
    humans = recording.extra.get("humans")
    if humans is not None:
        for i in range(humans.shape[1]):
            walked = humans[:, i]
            ax.plot(walked[:, 0], walked[:, 1], color="tab:orange", lw=1.0, ls="--",
                    label="people" if i == 0 else None)  # fmt: skip
            seen = np.flatnonzero(np.isfinite(walked[:, 0]))
            if not seen.size:
                continue
            points.append(walked[seen])
            ax.plot(*walked[seen[-1]], marker="o", color="tab:orange")
            _time_marks(ax, recording.t[seen], walked[seen])
    handles, _ = ax.get_legend_handles_labels()
    handles += [
        PolygonPatch(np.zeros((3, 2)), fill=False, edgecolor="tab:green", label="left foot"),
        PolygonPatch(np.zeros((3, 2)), fill=False, edgecolor="tab:gray", label="right foot"),
    ]
    if obstacles:
        handles.append(PolygonPatch(np.zeros((3, 2)), color="0.6", alpha=0.7, label="obstacles"))
        points += [_shape_points(shape) for shape in obstacles]
    _fit(ax, np.vstack([p.reshape(-1, 2) for p in points]), margin=0.25)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or "top view")
    ax.legend(handles=handles, loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    return fig


def _time_marks(ax: plt.Axes, t: np.ndarray, xy: np.ndarray) -> None:
    """Dots with their time (s) along a path, every :data:`TIME_MARK_PERIOD`."""
    marks = np.arange(np.ceil(t[0] / TIME_MARK_PERIOD), np.floor(t[-1] / TIME_MARK_PERIOD) + 1)
    for mark in marks * TIME_MARK_PERIOD:
        k = int(np.clip(np.searchsorted(t, mark), 0, len(t) - 1))
        ax.plot(*xy[k], marker=".", color="tab:orange", ms=5)
        ax.annotate(f"{mark:g} s", xy[k], fontsize=6, color="tab:orange",
                    xytext=(3, 3), textcoords="offset points")  # fmt: skip


def _shape_points(shape: Shape) -> np.ndarray:
    """Points (k, 2) (m) bounding a planar shape."""
    if isinstance(shape, Disc):
        r = shape.radius
        return np.asarray(shape.center) + np.array([[-r, -r], [r, r]])
    if isinstance(shape, Segment):
        r = shape.radius
        ends = np.vstack([shape.a, shape.b])
        return np.vstack([ends - r, ends + r])
    if isinstance(shape, Polygon):
        return np.asarray(shape.vertices, dtype=float)
    return np.zeros((0, 2))


def _fit(ax: plt.Axes, points: np.ndarray, *, margin: float) -> None:
    """Equal-aspect limits around ``points`` (k, 2) (m) with ``margin`` (m)."""
    finite = points[np.all(np.isfinite(points), axis=1)]
    if not finite.size:
        return
    lo, hi = finite.min(axis=0) - margin, finite.max(axis=0) + margin
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_aspect("equal", adjustable="box")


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
