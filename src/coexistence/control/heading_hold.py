"""Heading hold: the commanded heading kept in the world when the plan frame drifts.

On a robot whose real soles land a little off the planned footsteps, the frame of the plan
turns in the world (:class:`~coexistence.world.frames.PlanFrame`, the footstep-drift
estimate): the generator walks straight in its frame while the robot curves in the world
(JVRC-1: 0.5 m sideways over 2.6 m). For a reference-velocity task the hold corrects the
turning rate asked of the generator:

    omega_gen = omega + k_psi wrap(psi_goal - psi_measured),

psi_goal the integral of the commanded omega from the heading at the start of the walk,
psi_measured the plan's support-foot heading plus the plan frame's yaw. It acts with a
hysteresis band: on once |error| exceeds ``deadband``, off once below a quarter of it, so
that the footstep yaws stay constant between corrections (which keeps the IS-MPC on its
cached workspaces). Goal reaching needs no hold: its law closes the heading loop itself.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from coexistence.errors import require_non_negative
from coexistence.gait.locomotion import VelocityReference
from coexistence.world.frames import wrap_angle


@dataclass(frozen=True)
class HeadingHoldParameters:
    """``gain`` k_psi (1/s, 0 = off) and the hysteresis ``deadband`` (rad)."""

    gain: float = 0.5
    deadband: float = 0.02

    def __post_init__(self) -> None:
        require_non_negative("heading gain (1/s)", self.gain)
        require_non_negative("heading deadband (rad)", self.deadband)


class HeadingHold:
    """The hold of one walk (module docstring). Mutable: the heading goal and the band."""

    def __init__(self, parameters: HeadingHoldParameters, *, heading: float) -> None:
        self.parameters = parameters
        self.goal = heading
        """The commanded world heading psi_goal (rad)."""
        self._correcting = False

    def correct(
        self, reference: VelocityReference, *, plan_heading: float, frame_yaw: float, dt: float
    ) -> VelocityReference:
        """The reference of this period with its turning rate corrected; ``plan_heading``
        (rad) is the support feet's heading in the plan, ``frame_yaw`` (rad) the plan frame's
        yaw in the world, ``dt`` (s) the period over which ``reference.omega`` acts."""
        p = self.parameters
        error = wrap_angle(self.goal - (plan_heading + frame_yaw))
        self.goal += reference.omega * dt
        band = p.deadband
        self._correcting = abs(error) > band or (self._correcting and abs(error) > 0.25 * band)
        if not self._correcting or p.gain == 0.0:
            return reference
        return dataclasses.replace(reference, omega=reference.omega + p.gain * error)
