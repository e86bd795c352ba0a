"""World geometry shared by behaviors, simulation and the MuJoCo scene (plane, world frame, m).

- :mod:`coexistence.world.frames`: angle wrapping, planar poses and frame changes.
- :mod:`coexistence.world.shapes`: obstacle shapes (disc, capsule segment, polygon) with
  closest-point and distance queries.
- :mod:`coexistence.world.motion`: motion models of moving people/obstacles (straight line,
  waypoints, pursuer) and tracked observations (:class:`~coexistence.world.motion.Track`).
"""
