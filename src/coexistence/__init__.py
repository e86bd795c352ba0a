"""coexistence: safe human-humanoid coexistence.

Gait generation on the Linear Inverted Pendulum (closed-form bounded CoM, IS-MPC), locomotion
safety behaviors, the safety supervisor of the thesis "A Framework for Safe Human-Humanoid
Coexistence", and reduced-model / MuJoCo simulation to validate them.

Data flows one way: perception inputs -> safety supervisor -> behaviors -> task generators
(locomotion, head, manipulation) -> kinematic control -> robot (simulated or real).
"""

from coexistence.errors import CoexistenceError

__version__ = "0.1.0"
__all__ = ["CoexistenceError", "__version__"]
