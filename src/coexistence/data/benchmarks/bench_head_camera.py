"""Head-camera perception time per frame (visual tracking, thesis sec. 6.2): render (RGB,
segmentation and depth passes, no shadows) and detect (blobs of the scene's people), each robot
at 160x120 and 320x240, one person 2 m ahead. Median and p99 in milliseconds; the CPU OpenGL
(Mesa llvmpipe under ``MUJOCO_GL=egl``) dominates.
"""

from __future__ import annotations

import argparse

import numpy as np

from coexistence.plants.mujoco import FullBodySimulation, PersonSpec, SceneSpec, build_scene
from coexistence.plants.mujoco.head_camera import HeadCamera, scene_candidates
from coexistence.robots import fullbody_names, get_fullbody
from timing import print_results, timed_samples  # benchmarks/ is on sys.path

SIZES = ((160, 120), (320, 240))


def _bench(name: str, width: int, height: int, repeat: int) -> dict[str, float]:
    robot = get_fullbody(name)
    scene = build_scene(robot, SceneSpec(people=[PersonSpec("p", (2.0, 0.3))]))
    sim = FullBodySimulation(scene)
    candidates = scene_candidates(scene)
    key = f"{name}_{width}x{height}"
    with HeadCamera(sim, robot.head_camera, width=width, height=height) as camera:
        render = timed_samples(camera.render, repeat=repeat) * 1e3
        frame = camera.render()
        detect = timed_samples(lambda: camera.detect(frame, candidates), repeat=repeat) * 1e3
    return {
        f"{key}_render_median_ms": float(np.median(render)),
        f"{key}_render_p99_ms": float(np.percentile(render, 99)),
        f"{key}_detect_median_ms": float(np.median(detect)),
        f"{key}_detect_p99_ms": float(np.percentile(detect, 99)),
    }


def run_benchmark(repeat: int = 50) -> dict[str, float]:
    """Render and detect times (ms) per robot and image size over ``repeat`` frames."""
    results: dict[str, float] = {}
    for name in fullbody_names():
        for width, height in SIZES:
            results.update(_bench(name, width, height, repeat))
    return results


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeat", type=int, default=50, help="frames timed per case")
    parser.add_argument("--json", action="store_true", help="print a JSON object")
    args = parser.parse_args()
    print_results(run_benchmark(args.repeat), as_json=args.json)


if __name__ == "__main__":
    main()
