"""The robots the framework loop commands: implementations of
:class:`coexistence.framework.loop.Robot` (measure / apply).

- :mod:`.reduced`: the reduced model (LIPM) with pushes;
- :mod:`.mujoco`: the MuJoCo full body (scene, simulation, sensing, whole-body execution,
  rendering);
- :mod:`.disturbances`: pushes, as both plants apply them.

A real robot adapter implements the same interface and nothing else (docs/architecture.md).
"""
