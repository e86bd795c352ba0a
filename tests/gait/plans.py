"""Hypothesis strategies for random footstep plans, shared by the gait tests."""

import numpy as np
from hypothesis import strategies as st

from coexistence.gait.footsteps import FootstepPlan, Side, plan_along_poses
from coexistence.gait.timing import GaitTiming


@st.composite
def random_plans(draw: st.DrawFn, max_steps: int = 40) -> FootstepPlan:
    """Walks of 1..max_steps steps with random step displacements, turns and timing."""
    n = draw(st.integers(1, max_steps))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = np.random.default_rng(seed)
    forward = rng.uniform(-0.08, 0.12, n)
    lateral = rng.uniform(-0.03, 0.03, n)
    turn = rng.uniform(-0.3, 0.3, n)
    poses = [(0.0, 0.0, 0.0)]
    x = y = yaw = 0.0
    for j in range(n - 1):
        yaw += turn[j]
        x += forward[j] * np.cos(yaw) - lateral[j] * np.sin(yaw)
        y += forward[j] * np.sin(yaw) + lateral[j] * np.cos(yaw)
        poses.append((x, y, yaw))
    poses.append(poses[-1])
    timing = GaitTiming(
        single_support=draw(st.floats(0.1, 0.8)), double_support=draw(st.floats(0.05, 0.4))
    )
    return plan_along_poses(
        np.array(poses),
        first_support=draw(st.sampled_from(list(Side))),
        step_width=0.1,
        timing=timing,
        start_time=draw(st.floats(0.0, 2.0)),
    )
