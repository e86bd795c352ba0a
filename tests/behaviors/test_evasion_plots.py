"""Smoke tests of coexistence.viz.evasion_plots: each figure renders and saves a PNG."""

import math
from pathlib import Path

from coexistence.behaviors.evasion.maneuver import plan_maneuver
from coexistence.behaviors.evasion.parameters import EvasionParameters
from coexistence.behaviors.evasion.strategy import EvasionStrategy
from coexistence.behaviors.evasion.unicycle import EvasionUnicycle
from coexistence.behaviors.pursuit_evasion import (
    PursuitEvasionParameters,
    simulate_pursuit_evasion,
)
from coexistence.robots.nao import NAO
from coexistence.viz.evasion_plots import (
    plot_evasion_footsteps,
    plot_pursuit_evasion,
    plot_unicycle_paths,
)

from .evasion.helpers import aimed_estimate


def _saved(fig, path: Path) -> bool:  # type: ignore[no-untyped-def]
    fig.savefig(path)
    return path.stat().st_size > 1000 and path.read_bytes()[:4] == b"\x89PNG"


def test_plots_save_pngs(tmp_path: Path) -> None:
    params = EvasionParameters.thesis(NAO)
    theta_obs = 0.3
    unicycles = [
        EvasionUnicycle(params.v_bar, params.k, theta_obs),
        EvasionUnicycle(params.v_bar, params.k, theta_obs - math.pi / 2),
    ]
    fig = plot_unicycle_paths(
        unicycles,
        ["move back", "move aside"],
        duration=20.0,
        n_obs=(math.cos(theta_obs), math.sin(theta_obs)),
    )
    assert _saved(fig, tmp_path / "fig53.png")
    maneuver = plan_maneuver(
        aimed_estimate(0.3), strategy=EvasionStrategy.MOVE_ASIDE, params=params
    )
    assert _saved(plot_evasion_footsteps(maneuver), tmp_path / "fig54.png")
    run = simulate_pursuit_evasion(
        (0.0, 0.0, 0.0),
        (1.0, 0.0, 0.0),
        PursuitEvasionParameters.identical(0.2, 1.0),
        duration=20.0,
    )
    assert _saved(plot_pursuit_evasion(run), tmp_path / "fig55.png")
