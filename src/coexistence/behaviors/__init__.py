"""Safety behaviors (thesis ch. 5).

- :mod:`coexistence.behaviors.evasion`: planning-based evasion of a moving obstacle (sec. 5.1.1).
- :mod:`coexistence.behaviors.pursuit_evasion`: pursuit-evasion feedback laws (sec. 5.1.2).
"""
