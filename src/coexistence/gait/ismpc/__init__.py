"""Intrinsically Stable MPC gait generation with automatic footstep placement (thesis sec. 3.3).

Data flow: :mod:`.parameters` -> :mod:`.footstep_timing` (which footsteps are in the horizon)
-> :mod:`.orientation_stage` (first stage, eq. 3.11) -> :mod:`.problem` (the cycle's data) ->
:mod:`.constraints` / :mod:`.single_stage` / :mod:`.stability` (eq. 3.13-3.15) -> :mod:`.qp`
(cost eq. 3.12) -> :mod:`.assembly` (dense QP) -> :mod:`.solver` (fast path) or
:mod:`.reference_solver` (dense reference) -> :mod:`.generator` (:class:`IsMpc`, the
locomotion generator).
"""

from coexistence.gait.ismpc.cycle_timing import CycleTiming
from coexistence.gait.ismpc.generator import IsMpc, MpcSolution, PlanningFrame, SolverChoice
from coexistence.gait.ismpc.orientation_stage import OrientationCost
from coexistence.gait.ismpc.parameters import Formulation, MpcParameters, TailKind
from coexistence.gait.ismpc.problem import FootstepHalfPlane, half_plane

__all__ = [
    "CycleTiming",
    "FootstepHalfPlane",
    "Formulation",
    "IsMpc",
    "MpcParameters",
    "MpcSolution",
    "OrientationCost",
    "PlanningFrame",
    "SolverChoice",
    "TailKind",
    "half_plane",
]
