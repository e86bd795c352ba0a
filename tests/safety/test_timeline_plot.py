"""The timeline plot of a script run."""

from pathlib import Path

from coexistence.safety import SupervisorScript, run_script
from coexistence.viz.timeline_plot import plot_timeline


def test_plot_writes_a_png(tmp_path: Path) -> None:
    script = SupervisorScript.from_mapping(
        {
            "script": {"name": "plot", "dt": 0.01, "duration": 2.0},
            "initial": {"d_uo": 5.0},
            "events": [{"time": 0.5, "d_uo": 2.0}, {"time": 1.0, "d_uo": 0.3}],
        }
    )
    path = plot_timeline(run_script(script), tmp_path / "out" / "timeline.png")
    assert path.exists()
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert path.stat().st_size > 10_000
