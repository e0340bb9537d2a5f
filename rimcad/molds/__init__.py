"""Casting: the mold sets that cast the silicone skins (:mod:`rimcad.skins`), and their checks.

``plan`` says what is cast from the skins' pure-numpy layout (the build plans and hashes it
without a CAD kernel or a mesh library); ``pieces`` makes the mold pieces with manifold3d
from the skin's own triangles, so a mold's cavity is the skin's surface exactly; ``checks``
proves a set castable.
"""
