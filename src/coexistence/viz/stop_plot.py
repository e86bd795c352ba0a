"""The emergency stop over time, like thesis Fig. 7.12-7.14: x(t) and y(t) of the CoM, the
ZMP and the capture point xi = c + c_dot / eta (eq. 5.15) inside the extent of the support
polygon, with the stop's trigger and the standstill marked."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from numpy.typing import NDArray

from coexistence.viz.gait_plots import COM_COLOR, ZMP_COLOR

FloatArray = NDArray[np.float64]
CAPTURE_COLOR = "tab:purple"


def plot_emergency_stop(
    t: FloatArray,
    com: FloatArray,
    com_velocity: FloatArray,
    zmp: FloatArray,
    support: FloatArray,
    *,
    eta: float,
    trigger: float,
    standstill: float | None,
    path: str | Path,
    title: str = "",
) -> Path:
    """Write the figure to ``path``.

    Args:
        t: times (n,) (s); com, com_velocity, zmp: (n, 2) (m, m/s, m).
        support: the support polygon's extent per sample, (n, 2, 2): [k, axis] = (min, max)
            (m).
        eta: the LIP's eta = sqrt(g / z_CoM) (1/s).
        trigger: when the stop was requested (s); standstill: when static balance was
            reached (s, None if never).
    """
    capture = com + com_velocity / eta
    fig, axes = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for axis, ax in enumerate(axes):
        ax.fill_between(
            t, support[:, axis, 0], support[:, axis, 1], color="0.85", label="support polygon"
        )
        ax.plot(t, zmp[:, axis], color=ZMP_COLOR, lw=1.0, label="ZMP")
        ax.plot(t, com[:, axis], color=COM_COLOR, lw=1.5, label="CoM")
        ax.plot(t, capture[:, axis], color=CAPTURE_COLOR, lw=1.0, ls="--", label="capture point")
        ax.axvline(trigger, color="k", lw=0.8, ls=":", label="stop requested")
        if standstill is not None:
            ax.axvline(standstill, color="tab:green", lw=0.8, ls="-.", label="standstill")
        ax.set_ylabel(f"{'xy'[axis]} [m]")
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="best", fontsize=7, ncol=3)
    axes[0].set_title(title or "emergency stop")
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    out = Path(path)
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
