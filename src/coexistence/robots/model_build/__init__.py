"""Reproducible generators of the committed robot MJCF files (not imported at run time).

``python -m coexistence.robots.model_build.build_nao`` and ``... .build_jvrc1`` download
nothing themselves: they read the upstream URDF from a path given on the command line (the
module docstrings say which package to ``pip download``) and rewrite
``coexistence/robots/assets/<robot>/<robot>.xml``.
"""
