"""Walls of the DEM: analytic shapes with exact distance and triangle meshes, moving rigidly, switchable.

Build with :class:`WallSet` (``add_plane``, ``add_rectangle``, ``add_box_faces``, ``add_cylinder``, ``add_cone``,
``add_disc``, ``add_annulus``, ``add_roll``, ``add_helicoid``, ``add_mesh``, ``add_stl``), ``compile()`` to
:class:`WallArrays` (layout: dem.walls.layout), then call the ``@njit`` kernels from the force loop
(dem.walls.kernels): ``wall_contacts``, ``wall_distance``, ``wall_max_surface_speed``, ``wall_max_approach_speed``,
``wall_is_active``, ``wall_material``. Run-time changes: ``set_omega``, ``set_velocity``, ``set_active``.
Export: ``triangulate``, ``WallSet.to_stl``. Docs: docs/dem-walls.md.
"""
from .builder import WallSet
from .kernels import (wall_contacts, wall_distance, wall_is_active, wall_material, wall_max_approach_speed,
                      wall_max_surface_speed)
from .layout import WallArrays, WallInputError
from .motion import set_active, set_omega, set_velocity
from .triangulate import triangulate

__all__ = ["WallSet", "WallArrays", "WallInputError", "wall_contacts", "wall_distance", "wall_max_surface_speed",
           "wall_max_approach_speed", "wall_is_active", "wall_material", "set_omega", "set_velocity", "set_active",
           "triangulate"]
