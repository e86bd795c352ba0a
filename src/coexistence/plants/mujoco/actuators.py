"""The robot's motors in the simulator: torque-speed envelope and the load they carry.

Every actuator of a robot model (``robots/assets/<robot>/<robot>.xml``, written from the robot's
:class:`~coexistence.robots.constants.JointActuator` table) is a position servo whose torque is
limited, every physics step, to the envelope of a DC motor at its supply voltage behind its
gear, with tau_p the peak (stall) torque (the MJCF ``forcerange``) and w0 the no-load speed
(custom numeric ``actuator_no_load_speed``) at the joint speed w:

    -tau_p (1 + w / w0) <= tau <= tau_p (1 - w / w0),   clipped to |tau| <= tau_p,

so the motor gives its full torque at rest, none in the direction of motion at w0 (the joint
speed limit) and brakes with up to tau_p. :class:`ActuatorLoad` folds the torque and speed of
every physics step into peak and rms figures, against tau_p, the rated (continuous) torque
(custom numeric ``actuator_rated_torque``) and w0.

Both run at every physics step (10 per control period), so their arithmetic is compiled
(numba, explicit signatures, cached on disk: compiled when the module is first imported); it
is the formulas above, operation for operation, with the results of the numpy expressions
written in the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numba as nb
import numpy as np
from numpy.typing import NDArray

from coexistence.errors import ParameterError

FloatArray = NDArray[np.float64]


def _numeric(model: mujoco.MjModel, name: str) -> FloatArray | None:
    try:
        values = np.array(model.numeric(name).data, dtype=float)
    except KeyError:
        return None
    if values.shape != (model.nu,):
        raise ParameterError(f"custom numeric {name!r} must have nu = {model.nu} values, got "
                             f"{values.shape}")  # fmt: skip
    return values


@dataclass(frozen=True)
class ActuatorLimits:
    """The motors of a model, per actuator (nu,), at the joint: ``peak`` torque (N m),
    ``rated`` continuous torque (N m), ``no_load_speed`` (rad/s); ``names`` (nu,) the
    actuators; ``dof`` (nu,) the velocity index of each one's joint."""

    names: tuple[str, ...]
    peak: FloatArray
    rated: FloatArray
    no_load_speed: FloatArray
    dof: NDArray[np.int64]

    @classmethod
    def of(cls, model: mujoco.MjModel) -> ActuatorLimits | None:
        """The limits of ``model``, None when its actuators carry none (no ``forcerange`` on
        some actuator, or no ``actuator_no_load_speed``): then nothing is limited."""
        speed = _numeric(model, "actuator_no_load_speed")
        if speed is None or not np.all(model.actuator_forcelimited):
            return None
        peak = np.asarray(model.actuator_forcerange[:, 1], dtype=float).copy()
        rated = _numeric(model, "actuator_rated_torque")
        if np.any(peak <= 0.0) or np.any(speed <= 0.0):
            raise ParameterError("actuator peak torques and no-load speeds must be > 0")
        names = tuple(model.actuator(i).name for i in range(model.nu))
        dof = model.jnt_dofadr[model.actuator_trnid[:, 0]].astype(np.int64)
        return cls(names, peak, peak.copy() if rated is None else rated, speed, dof)


_VEC = nb.float64[::1]
_ROWS = nb.int64[::1]


@nb.njit(nb.void(nb.float64[:], _ROWS, _VEC, _VEC, nb.float64[:, ::1]), cache=True)
def _envelope(qvel, dof, inv_speed, peak, forcerange):  # pragma: no cover - compiled
    """forcerange[i] = (clip(-tau_p (1 + w / w0)), clip(tau_p (1 - w / w0))), w = qvel[dof]."""
    for i in range(dof.shape[0]):
        ratio = qvel[dof[i]] * inv_speed[i]
        p = peak[i]
        low = (ratio + 1.0) * -p
        high = (-ratio + 1.0) * p
        forcerange[i, 0] = min(max(low, -p), p)
        forcerange[i, 1] = min(max(high, -p), p)


@nb.njit(
    nb.void(nb.float64[:], nb.float64[:], _ROWS, nb.float64[:, ::1], _VEC, _VEC, _VEC, _VEC),
    cache=True,
)
def _fold(tau, qvel, dof, forcerange, peak, square, speed, saturated):  # pragma: no cover
    """Fold one step's torques ``tau`` and joint speeds ``qvel[dof]`` into the running peak,
    sum of squares, peak speed and count of steps at the torque range."""
    for i in range(tau.shape[0]):
        t = tau[i]
        peak[i] = max(peak[i], abs(t))
        square[i] += t * t
        speed[i] = max(speed[i], abs(qvel[dof[i]]))
        if t >= forcerange[i, 1] - 1e-9 or t <= forcerange[i, 0] + 1e-9:
            saturated[i] += 1.0


class MotorEnvelope:
    """Applies the torque-speed envelope (module docstring) to a model's ``forcerange``
    before each physics step. Mutable (it writes the simulation's own model)."""

    def __init__(self, model: mujoco.MjModel, limits: ActuatorLimits) -> None:
        self._model = model
        self._limits = limits
        self._inv_speed = 1.0 / limits.no_load_speed
        self._dof = np.ascontiguousarray(limits.dof, dtype=np.int64)
        self._peak = np.ascontiguousarray(limits.peak, dtype=float)
        n = len(limits.names)
        if model.actuator_forcerange.shape != (n, 2):
            raise ParameterError(f"model has {model.nu} actuators, the limits {n}")

    def apply(self, data: mujoco.MjData) -> None:
        """Set the torque range of every actuator for the joint speeds in ``data``: lower
        clip(-tau_p (1 + w / w0)), upper clip(tau_p (1 - w / w0)), both to [-tau_p, tau_p]."""
        _envelope(
            data.qvel, self._dof, self._inv_speed, self._peak, self._model.actuator_forcerange
        )


class ActuatorLoad:
    """Peak and rms actuator torque and peak joint speed over the physics steps folded in
    (:meth:`add` after each step). Mutable."""

    def __init__(self, limits: ActuatorLimits) -> None:
        self.limits = limits
        n = len(limits.names)
        self._peak = np.zeros(n)
        self._square = np.zeros(n)
        self._speed = np.zeros(n)
        self._saturated = np.zeros(n)
        self._steps = 0
        self._dof = np.ascontiguousarray(limits.dof, dtype=np.int64)

    def reset(self) -> None:
        """Forget every step folded in so far."""
        for a in (self._peak, self._square, self._speed, self._saturated):
            a[:] = 0.0
        self._steps = 0

    def add(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Fold in the actuator torques and joint speeds of ``data`` (after a physics step)."""
        _fold(data.actuator_force, data.qvel, self._dof, model.actuator_forcerange,
              self._peak, self._square, self._speed, self._saturated)  # fmt: skip
        self._steps += 1

    @property
    def steps(self) -> int:
        """Physics steps folded in."""
        return self._steps

    def summary(self) -> dict[str, dict[str, float]]:
        """Per actuator (by name): ``peak_torque_nm``, ``rms_torque_nm``, ``peak_limit_nm``,
        ``rated_nm``, ``peak_ratio`` (peak / peak limit), ``rms_ratio`` (rms / rated),
        ``saturated_share`` (share of the steps at the envelope), ``peak_speed_rad_s``,
        ``speed_limit_rad_s``, ``speed_ratio``."""
        lim = self.limits
        n = max(self._steps, 1)
        rms = np.sqrt(self._square / n)
        out = {}
        for i, name in enumerate(lim.names):
            out[name] = {
                "peak_torque_nm": float(self._peak[i]),
                "rms_torque_nm": float(rms[i]),
                "peak_limit_nm": float(lim.peak[i]),
                "rated_nm": float(lim.rated[i]),
                "peak_ratio": float(self._peak[i] / lim.peak[i]),
                "rms_ratio": float(rms[i] / lim.rated[i]),
                "saturated_share": float(self._saturated[i] / n),
                "peak_speed_rad_s": float(self._speed[i]),
                "speed_limit_rad_s": float(lim.no_load_speed[i]),
                "speed_ratio": float(self._speed[i] / lim.no_load_speed[i]),
            }
        return out
