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
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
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


class MotorEnvelope:
    """Applies the torque-speed envelope (module docstring) to a model's ``forcerange``
    before each physics step. Mutable (it writes the simulation's own model)."""

    def __init__(self, model: mujoco.MjModel, limits: ActuatorLimits) -> None:
        self._model = model
        self._limits = limits
        self._inv_speed = 1.0 / limits.no_load_speed
        self._dof = limits.dof
        n = len(limits.names)
        # columns (lower, upper): 1 + s w / w0 with s = (+1, -1), times (-tau_p, tau_p)
        self._sign = np.array([1.0, -1.0])
        self._signed_peak = np.column_stack([-limits.peak, limits.peak])
        self._low = np.column_stack([-limits.peak, -limits.peak])
        self._high = np.column_stack([limits.peak, limits.peak])
        self._ratio = np.empty(n)
        self._bounds = np.empty((n, 2))
        if model.actuator_forcerange.shape != (n, 2):
            raise ParameterError(f"model has {model.nu} actuators, the limits {n}")

    def apply(self, data: mujoco.MjData) -> None:
        """Set the torque range of every actuator for the joint speeds in ``data``: lower
        clip(-tau_p (1 + w / w0)), upper clip(tau_p (1 - w / w0)), both to [-tau_p, tau_p]."""
        ratio, bounds = self._ratio, self._bounds
        np.multiply(data.qvel[self._dof], self._inv_speed, out=ratio)
        np.multiply(ratio[:, None], self._sign, out=bounds)
        bounds += 1.0
        bounds *= self._signed_peak
        np.maximum(bounds, self._low, out=bounds)
        np.minimum(bounds, self._high, out=self._model.actuator_forcerange)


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
        self._dof = limits.dof
        self._abs, self._hit, self._hit2 = np.empty(n), np.empty(n, dtype=bool), np.empty(n, bool)

    def reset(self) -> None:
        """Forget every step folded in so far."""
        for a in (self._peak, self._square, self._speed, self._saturated):
            a[:] = 0.0
        self._steps = 0

    def add(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        """Fold in the actuator torques and joint speeds of ``data`` (after a physics step)."""
        tau = data.actuator_force
        a, hit, hit2 = self._abs, self._hit, self._hit2
        np.maximum(self._peak, np.abs(tau, out=a), out=self._peak)
        np.multiply(tau, tau, out=a)
        self._square += a
        np.maximum(self._speed, np.abs(data.qvel[self._dof], out=a), out=self._speed)
        fr = model.actuator_forcerange
        np.greater_equal(tau, np.subtract(fr[:, 1], 1e-9, out=a), out=hit)
        np.less_equal(tau, np.add(fr[:, 0], 1e-9, out=a), out=hit2)
        self._saturated += np.logical_or(hit, hit2, out=hit)
        self._steps += 1

    def add_steps(
        self, tau: FloatArray, qvel: FloatArray, upper: FloatArray, lower: FloatArray
    ) -> None:
        """Fold in ``n`` physics steps at once, in their order (the same sums as ``n`` calls of
        :meth:`add`): the actuator torques ``tau`` (n, nu) (N m), the joint velocities
        ``qvel`` (n, nv) (rad/s) and the torque range ``lower``, ``upper`` (n, nu) (N m) of
        each step."""
        n = tau.shape[0]
        if n == 0:
            return
        np.maximum(self._peak, np.abs(tau).max(axis=0), out=self._peak)
        stacked = np.empty((n + 1, tau.shape[1]))
        stacked[0] = self._square
        np.multiply(tau, tau, out=stacked[1:])
        np.add.reduce(stacked, axis=0, out=self._square)  # row by row: ((s + t0^2) + t1^2) ...
        np.maximum(self._speed, np.abs(qvel[:, self._dof]).max(axis=0), out=self._speed)
        hit = (tau >= upper - 1e-9) | (tau <= lower + 1e-9)
        self._saturated += hit.sum(axis=0)
        self._steps += n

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
