"""Safety behaviors (thesis ch. 5).

- :mod:`coexistence.behaviors.evasion`: planning-based evasion of a moving obstacle (sec. 5.1.1).
- :mod:`coexistence.behaviors.pursuit_evasion`: pursuit-evasion feedback laws (sec. 5.1.2).
- :mod:`coexistence.behaviors.footstep_adaptation`: obstacle terms of the IS-MPC (sec. 5.2,
  eq. 5.13-5.14).
- :mod:`coexistence.behaviors.emergency_stop`: emergency stop with the capture point (sec. 5.3).
- :mod:`coexistence.behaviors.push_recovery`: when a push counts as recovered (sec. 7.2).

Laws and planners only: the runs that exercise them are scenarios of the one loop
(:mod:`coexistence.sim`); the game with two IS-MPC humanoids is played by
:mod:`coexistence.sim.pursuit_humanoids`.
"""
