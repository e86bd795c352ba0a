"""``replay.html``: one self-contained page replaying a run in the browser.

The page inlines its script (``static/replay.js``), its style and the run's data (JSON); it
loads nothing from the network. It draws the top view (footprints, CoM and ZMP paths, the
capture point, people with their paths, obstacles, the safety areas of sec. 4.4 around the robot
coloured by its state), the full body's side view (stick figure of the body origins, projected
on the robot's heading) where the run has joint angles, and a timeline of the states, the active
behaviors and ``d_uo`` with the thresholds. Controls: play/pause, a scrubber, the speed, and
``#t=SECONDS`` in the URL to open the page at a time.
"""

from __future__ import annotations

import html
import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from coexistence.export import scene
from coexistence.export.derived import base_pose, capture_point, footprint, support_feet
from coexistence.export.run_data import BEHAVIOR_NAMES, STATE_NAMES, RunData
from coexistence.world.shapes import Disc, Segment

STATIC = Path(__file__).with_name("static")
PAGE = "replay.html"
#: At most this many frames go into the page (the run's samples, strided).
MAX_FRAMES = 6000
#: Stick-figure frames per second of run time.
SKELETON_RATE = 25.0
#: Scalar series shown under the top view (when present).
SHOWN_SERIES = ("d_uo", "scale_factor", "zmp_margin", "r_fall")


def _round(values: np.ndarray, digits: int = 4) -> list[float | None]:
    """Flat list of ``values`` rounded to ``digits`` decimals; non-finite values become None."""
    flat = np.asarray(values, dtype=float).ravel()
    rounded = np.round(flat, digits)
    return [float(v) if math.isfinite(v) else None for v in rounded]


def frame_indices(n: int, max_frames: int = MAX_FRAMES) -> np.ndarray:
    """Sample indices kept in the page: every ``ceil(n / max_frames)``-th, and the last."""
    stride = max(1, math.ceil(n / max_frames))
    idx = np.arange(0, n, stride)
    return idx if idx[-1] == n - 1 else np.append(idx, n - 1)


def page_data(run: RunData) -> dict[str, Any]:
    """Everything the page draws, as JSON-serialisable values (m, s, rad)."""
    idx = frame_indices(run.n)
    feet = support_feet(run.t, run.footsteps)
    base = base_pose(run.com, feet, run.q)
    ground = footprint(base)
    xi = capture_point(run.com, run.com_vel)
    dt = float(np.median(np.diff(run.t[idx]))) if len(idx) > 1 else 0.01
    sup = run.supervisor
    behaviors = None
    if sup is not None and sup.behaviors is not None:
        weights = 1 << np.arange(len(BEHAVIOR_NAMES))
        behaviors = (sup.behaviors[idx].astype(np.int64) @ weights).tolist()
    return {
        "meta": {
            "scenario": run.scenario,
            "robot": run.robot,
            "model": run.model,
            "dt": dt,
            "foot": [run.foot.length, run.foot.width],
            "areas": [{"name": a.name, "r": a.radius} for a in scene.safety_areas(run.thresholds)],
            "states": list(STATE_NAMES),
            "stateColors": {k: list(v) for k, v in scene.STATE_COLORS.items()},
            "behaviors": list(BEHAVIOR_NAMES) if behaviors is not None else [],
            "colors": {
                "com": scene.COM_COLOR,
                "zmp": scene.ZMP_COLOR,
                "capture_point": scene.CAPTURE_POINT_COLOR,
                "person": scene.PERSON_COLOR,
                "obstacle": scene.OBSTACLE_COLOR,
                "left": scene.LEFT_FOOT_COLOR,
                "right": scene.RIGHT_FOOT_COLOR,
                "unknown": scene.UNKNOWN_STATE,
            },
        },
        "t": _round(run.t[idx], 6),
        "com": _round(run.com[idx, :2]),
        "zmp": _round(run.zmp[idx]),
        "cp": _round(xi[idx]),
        "yaw": _round(ground[idx, 2]),
        "state": None if sup is None else sup.state[idx].tolist(),
        "behaviors": behaviors,
        "footsteps": [_round(f) for f in run.footsteps],
        "people": [
            {"name": p.name, "radius": p.radius, "xy": _round(p.positions[idx])} for p in run.people
        ],
        "obstacles": [_obstacle(o.shape) for o in run.obstacles],
        "transitions": []
        if sup is None
        else [
            {"t": e.time, "from": e.from_state, "to": e.to_state, "behavior": e.behavior}
            for e in sup.transitions
        ],
        "series": {k: _round(run.scalars[k][idx]) for k in SHOWN_SERIES if k in run.scalars},
        "skeleton": _skeleton(run, idx, ground),
        "video": _video(run),
    }


def _video(run: RunData) -> dict[str, Any] | None:
    """The run's ``video.mp4`` (linked, not inlined: it sits beside the page) with the run time
    of each frame; None without one."""
    from coexistence.export.video import run_video

    video = run_video(run)
    if video is None:
        return None
    return {"src": video.path.name, "fps": video.fps, "times": _round(video.times, 6)}


def _obstacle(shape: Any) -> dict[str, Any]:
    if isinstance(shape, Disc):
        return {"kind": "disc", "c": _round(shape.center), "r": float(shape.radius)}
    if isinstance(shape, Segment):
        return {"kind": "segment", "a": _round(shape.a), "b": _round(shape.b), "r": shape.radius}
    return {"kind": "polygon", "v": [_round(v) for v in np.asarray(shape.vertices)]}


def _skeleton(run: RunData, idx: np.ndarray, ground: np.ndarray) -> dict[str, Any] | None:
    """Body origins in the sagittal plane (forward along the heading, up), m, at
    :data:`SKELETON_RATE`; None without joint angles."""
    if run.q is None or not run.robot:
        return None
    from coexistence.export.skeleton import skeleton

    duration = float(run.t[-1] - run.t[0])
    count = max(2, min(len(idx), math.ceil(duration * SKELETON_RATE) + 1))
    frames = idx[np.unique(np.linspace(0, len(idx) - 1, count).round().astype(int))]
    sk = skeleton(run.robot, run.q, frames)
    heading = np.stack([np.cos(ground[frames, 2]), np.sin(ground[frames, 2])], axis=1)
    forward = np.einsum("fbk,fk->fb", sk.points[:, :, :2] - ground[frames, None, :2], heading)
    up = sk.points[:, :, 2]
    points = np.stack([forward, up], axis=2)  # (f, b, 2)
    frame_of = np.searchsorted(idx, frames)
    return {
        "bodies": list(sk.body_names),
        "parents": sk.parents.tolist(),
        "frames": frame_of.tolist(),
        "height": float(max(np.max(up), 0.1)),
        "pts": [_round(p) for p in points],
    }


def render_page(run: RunData) -> str:
    """The HTML text of the replay page of ``run``."""
    data = json.dumps(page_data(run), separators=(",", ":"), allow_nan=False)
    data = data.replace("</", "<\\/")  # never closes the script element
    script = (STATIC / "replay.js").read_text(encoding="utf-8")
    style = (STATIC / "replay.css").read_text(encoding="utf-8")
    title = html.escape(f"{run.scenario or run.run_dir.name}: replay")
    verdict = run.metrics.get("expectations_passed")
    verdict_text = ""
    if verdict is True:
        verdict_text = "expectations passed"
    elif verdict is False:
        verdict_text = "an expectation failed"
    subtitle = html.escape(
        " | ".join(
            s
            for s in (run.robot, run.model, str(run.metrics.get("generator", "")), verdict_text)
            if s
        )
    )
    rows = 4 + 17 * ((1 if run.supervisor is not None else 0) + len(page_data_behaviors(run)))
    timeline_h = rows + (90 if "d_uo" in run.scalars else 20)
    legend = "".join(
        f'<span><i style="background:{_css(rgb)}"></i>{html.escape(name)}</span>'
        for name, rgb in (
            ("CoM", scene.COM_COLOR),
            ("ZMP", scene.ZMP_COLOR),
            ("capture point", scene.CAPTURE_POINT_COLOR),
            ("left foot", scene.LEFT_FOOT_COLOR),
            ("right foot", scene.RIGHT_FOOT_COLOR),
            ("person", scene.PERSON_COLOR),
            ("obstacle", scene.OBSTACLE_COLOR),
            *((f"areas: {s}", c) for s, c in scene.STATE_COLORS.items()),
        )
    )
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
{style}
</style>
</head>
<body>
<header><h1>{title}</h1><p>{subtitle}</p></header>
<main>
<div class="views">
<canvas id="top" width="820" height="560" aria-label="top view"></canvas>
<div id="side-box"><canvas id="side" width="260" height="560" aria-label="side view"></canvas></div>
<div id="video-box" hidden>
<video id="video" width="320" muted playsinline preload="auto"></video>
</div>
</div>
<div class="controls">
<button id="play" type="button">play</button>
<input id="scrubber" type="range" value="0" aria-label="time">
<label>speed <select id="speed">
<option value="0.25">0.25x</option><option value="0.5">0.5x</option>
<option value="1" selected>1x</option><option value="2">2x</option>
<option value="4">4x</option><option value="8">8x</option>
</select></label>
<span id="readout"></span>
</div>
<p id="status"></p>
<canvas id="timeline" width="1090" height="{timeline_h}" aria-label="timeline"></canvas>
<p class="legend">{legend}</p>
<pre id="errors" hidden></pre>
</main>
<script id="run-data" type="application/json">{data}</script>
<script>
{script}
</script>
</body>
</html>
"""


def page_data_behaviors(run: RunData) -> tuple[str, ...]:
    """The behavior rows of the timeline (none when the run did not record them)."""
    sup = run.supervisor
    return BEHAVIOR_NAMES if sup is not None and sup.behaviors is not None else ()


def _css(rgb: scene.Rgb) -> str:
    return "rgb({}, {}, {})".format(*(round(255 * c) for c in rgb))


def write_replay_page(run: RunData, path: str | Path | None = None) -> Path:
    """Write the replay page of ``run`` to ``path`` (default ``RUN_DIR/replay.html``)."""
    out = Path(path) if path is not None else run.run_dir / PAGE
    out.write_text(render_page(run), encoding="utf-8")
    return out
