"""Linear Inverted Pendulum Mode (thesis sec. 3.1, eq. 3.1-3.8, and eq. 5.15).

One horizontal axis of the LIP obeys (eq. 3.1)::

    x_c'' = eta^2 (x_c - x_z),     eta = sqrt(g / z_CoM)

with the CoM position ``x_c`` (m), its velocity (m/s) and the ZMP ``x_z`` (m). The x and y axes are
identical and decoupled, so every function here accepts arrays whose last axis is the horizontal
axis (shape ``(..., 2)`` for x, y) or plain scalars.

The change of coordinates of eq. 3.3 gives the unstable component ``x_u = x_c + x_c'/eta`` (the
divergent component of motion, which equals the capture point of eq. 5.15) and the stable one
``x_s = x_c - x_c'/eta``; they obey eq. 3.4::

    x_u' =  eta (x_u - x_z),       x_s' = -eta (x_s - x_z).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from coexistence.errors import ParameterError, require_positive

#: Standard gravity (m/s^2).
GRAVITY = 9.81

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class LipModel:
    """The static LIP model: constant CoM height over flat ground.

    Attributes:
        com_height: z_CoM, height of the CoM above the ground (m), > 0.
        gravity: g (m/s^2), > 0.
    """

    com_height: float
    gravity: float = GRAVITY

    def __post_init__(self) -> None:
        require_positive("com_height (m)", self.com_height)
        require_positive("gravity (m/s^2)", self.gravity)

    @property
    def eta(self) -> float:
        """eta = sqrt(g / z_CoM) (1/s), the LIP's unstable eigenvalue (eq. 3.1)."""
        return math.sqrt(self.gravity / self.com_height)


@dataclass(frozen=True)
class LipState:
    """State of the horizontal LIP with dynamic extension (eq. 3.10), world frame.

    Attributes:
        com: CoM position (x, y) (m), shape (2,).
        com_velocity: CoM velocity (m/s), shape (2,).
        zmp: ZMP position (m), shape (2,).
    """

    com: FloatArray
    com_velocity: FloatArray
    zmp: FloatArray

    def __post_init__(self) -> None:
        for name in ("com", "com_velocity", "zmp"):
            value = np.asarray(getattr(self, name), dtype=float)
            if value.shape != (2,):
                raise ParameterError(f"LipState.{name} must have shape (2,), got {value.shape}")
            if not np.isfinite(value).all():
                raise ParameterError(f"LipState.{name} must be finite, got {value}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)

    @classmethod
    def at_rest(cls, position: ArrayLike) -> LipState:
        """CoM at rest above ``position`` (m), ZMP under the CoM."""
        p = np.asarray(position, dtype=float)
        return cls(com=p.copy(), com_velocity=np.zeros(2), zmp=p.copy())

    def com_acceleration(self, model: LipModel) -> FloatArray:
        """CoM acceleration eta^2 (x_c - x_z) (m/s^2), eq. 3.1."""
        return model.eta**2 * (self.com - self.zmp)

    def capture_point(self, model: LipModel) -> FloatArray:
        """Capture point x_c + x_c'/eta (m), eq. 5.15."""
        return capture_point(self.com, self.com_velocity, model.eta)

    def capture_point_at(self, eta: float) -> FloatArray:
        """Capture point x_c + x_c'/eta (m), eq. 5.15, for a given eta (1/s)."""
        return capture_point(self.com, self.com_velocity, eta)


def unstable_component(com: ArrayLike, com_velocity: ArrayLike, eta: float) -> FloatArray:
    """x_u = x_c + x_c'/eta (m), eq. 3.3 (first row)."""
    return np.asarray(com, dtype=float) + np.asarray(com_velocity, dtype=float) / eta


def stable_component(com: ArrayLike, com_velocity: ArrayLike, eta: float) -> FloatArray:
    """x_s = x_c - x_c'/eta (m), eq. 3.3 (second row)."""
    return np.asarray(com, dtype=float) - np.asarray(com_velocity, dtype=float) / eta


def capture_point(com: ArrayLike, com_velocity: ArrayLike, eta: float) -> FloatArray:
    """Capture point x_cp = x_c + x_c'/eta (m), eq. 5.15 (equal to x_u of eq. 3.3)."""
    return unstable_component(com, com_velocity, eta)


def from_components(
    unstable: ArrayLike, stable: ArrayLike, eta: float
) -> tuple[FloatArray, FloatArray]:
    """Invert eq. 3.3: CoM position (m) and velocity (m/s) from (x_u, x_s)."""
    xu = np.asarray(unstable, dtype=float)
    xs = np.asarray(stable, dtype=float)
    return 0.5 * (xu + xs), 0.5 * eta * (xu - xs)


def state_matrices(eta: float) -> tuple[FloatArray, FloatArray]:
    """Continuous-time (A, B) of eq. 3.2 for one axis, state (x_c, x_c'), input x_z."""
    a = np.array([[0.0, 1.0], [eta**2, 0.0]])
    b = np.array([[0.0], [-(eta**2)]])
    return a, b


def extended_discretization(eta: float, delta: float) -> tuple[FloatArray, FloatArray]:
    """Exact discretization of the dynamically extended LIP (eq. 3.10) for one axis.

    State (x_c, x_c', x_z), input the ZMP velocity x_z' held constant over ``delta`` (s).
    Returns (A_d (3, 3), B_d (3,)) with x[k+1] = A_d x[k] + B_d x_z'[k].
    """
    require_positive("delta (s)", delta)
    ch, sh = math.cosh(eta * delta), math.sinh(eta * delta)
    a = np.array(
        [
            [ch, sh / eta, 1.0 - ch],
            [eta * sh, ch, -eta * sh],
            [0.0, 0.0, 1.0],
        ]
    )
    b = np.array([delta - sh / eta, 1.0 - ch, delta])
    return a, b


def propagate(
    state: LipState, model: LipModel, zmp_velocity: ArrayLike, duration: float
) -> LipState:
    """Exact LIP motion over ``duration`` (s) with constant ZMP velocity (m/s), shape (2,).

    Closed form of eq. 3.10 (no numerical integration); used by the reduced-model simulation.
    """
    a, b = extended_discretization(model.eta, duration)
    zdot = np.asarray(zmp_velocity, dtype=float)
    x = np.stack([state.com, state.com_velocity, state.zmp])  # (3, 2): rows c, c', z
    x_next = a @ x + np.outer(b, zdot)
    return LipState(com=x_next[0], com_velocity=x_next[1], zmp=x_next[2])
