"""Gait generation on the Linear Inverted Pendulum (thesis ch. 3).

- :mod:`coexistence.gait.lipm`: LIP dynamics, unstable/stable decomposition, capture point.
- :mod:`coexistence.gait.footsteps`: footstep plans and their timing.
- :mod:`coexistence.gait.zmp`: the reference ZMP trajectory of a footstep plan.
- :mod:`coexistence.gait.support`: support polygons and the ZMP margin.
- :mod:`coexistence.gait.closed_form`: the closed-form bounded CoM trajectory (eq. 3.7-3.9).
- :mod:`coexistence.gait.swing`: swing-foot trajectories.
"""
