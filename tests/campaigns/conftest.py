"""A tiny campaign over a short emergency-stop walk (about 1 s of wall time per episode)."""

from pathlib import Path

import pytest

TINY = """
[campaign]
name = "tiny"
scenario = "estop_double_support"
seed = 7
metrics = ["min_zmp_margin_m", "navigation.path_length_m"]

[overrides]
"scenario.duration" = 3.0

[[grid]]
name = "stop_time"
key = "emergency_stop.time"
values = [1.5, 1.8]

[[random]]
name = "vx"
key = "commands.0.vx"
distribution = "uniform"
low = 0.1
high = 0.2

[[derived]]
name = "vx_cm"
value = "round(100 * vx, 3)"

[[criteria]]
key = "fell"
equals = false

[[criteria]]
key = "min_zmp_margin_m"
min = {margin}
"""


def write_campaign(folder: Path, margin: float = 0.0, extra: str = "") -> Path:
    path = folder / "tiny.toml"
    path.write_text(TINY.replace("{margin}", repr(margin)) + extra, encoding="utf-8")
    return path


@pytest.fixture
def tiny(tmp_path: Path) -> Path:
    return write_campaign(tmp_path)
