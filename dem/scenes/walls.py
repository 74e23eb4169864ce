"""The B050H walls as a ``dem.walls.WallSet`` plus the engine binding, and the phase switches of their motion.

:func:`build_device_walls` turns the :class:`~dem.scenes.b050h.Part` list into walls: analytic shapes by default
(``effects.dem.walls: analytic``), or every part triangulated and added as a triangle-mesh wall with the same
motion (``mesh``). The casing under the hopper is a cylinder sector (``add_cylinder(..., phi_range=...)``), checked in
tests/dem_scene against the independent sector distance of :mod:`dem.scenes.window_cylinder`.

Motion (rad/s): the screw parts turn about +z, the rolls about +x; θ = 0 at t = 0. :class:`DeviceWalls` switches
the phases in place (``set_omega`` keeps θ continuous): loading = screw at a fraction of ω_S, rolls still, gate on;
operational = ω_S and ω_R, gate off.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

import dem.walls as W
from dem.walls.layout import WallInputError

from .b050h import B050HGeometry

__all__ = ["DeviceWalls", "build_device_walls", "part_triangles"]


@njit(cache=True)
def _min_distance(Wa, nw, t, x, skip):
    """Smallest wall distance of each point x (n, 3) over walls w with skip[w] == 0 (m)."""
    n = x.shape[0]
    out = np.full(n, np.inf)
    for i in range(n):
        for w in range(nw):
            if skip[w]:
                continue
            d = W.wall_distance(Wa, w, t, x[i, 0], x[i, 1], x[i, 2])
            if d < out[i]:
                out[i] = d
    return out


def part_triangles(part, resolution):
    """(vertices, faces) of one part at t = 0 (m)."""
    return W.triangulate(part.kind, part.params, resolution)


@dataclass
class DeviceWalls:
    """Compiled walls of the press, the engine binding and the phase switches."""

    geom: B050HGeometry
    wallset: W.WallSet
    arrays: W.WallArrays
    index: dict                      # part name -> wall index
    roles: dict                      # part name -> role
    omega_op: dict = field(default_factory=dict)   # part name -> operational ω (rad/s)

    def walls_with(self, role: str) -> list[int]:
        return [self.index[n] for n, r in self.roles.items() if r == role]

    def set_loading(self, t: float, screw_fraction: float) -> None:
        """From t: screw at ``screw_fraction`` ω_S, rolls still, gate on (s, -)."""
        for n, role in self.roles.items():
            w = self.index[n]
            if role == "screw":
                W.set_omega(self.arrays, w, screw_fraction * self.omega_op[n], t)
            elif role.startswith("roll"):
                W.set_omega(self.arrays, w, 0.0, t)
            elif role == "gate":
                W.set_active(self.arrays, w, -math.inf, math.inf)

    def set_operational(self, t: float) -> None:
        """From t: ω_S and ω_R, gate switched off."""
        for n, role in self.roles.items():
            w = self.index[n]
            if role == "screw" or role.startswith("roll"):
                W.set_omega(self.arrays, w, self.omega_op[n], t)
            elif role == "gate":
                W.set_active(self.arrays, w, -math.inf, t)

    def min_distance(self, x, t: float = 0.0, include_gate: bool = True) -> np.ndarray:
        """Smallest centre-to-wall distance (m) of the points x (n, 3) at time t (exact for analytic walls)."""
        nw = len(self.wallset)
        skip = np.zeros(nw, np.int64)
        if not include_gate:
            for w in self.walls_with("gate"):
                skip[w] = 1
        return _min_distance(self.arrays, nw, float(t), np.ascontiguousarray(x, float), skip)


def build_device_walls(geom: B050HGeometry, *, mode: str = "analytic", material: int = 1,
                       resolution: float | None = None) -> DeviceWalls:
    """Walls of the press from ``geom.parts``; ``mode`` 'analytic' or 'mesh' (``resolution``: largest triangle
    edge, m, default r_max). Motion starts at rest (call ``set_loading`` / ``set_operational``)."""
    if mode not in ("analytic", "mesh"):
        raise WallInputError(f"effects.dem.walls = {mode!r}; allowed 'analytic' or 'mesh'")
    res = float(resolution or geom.r_max)
    ws = W.WallSet()
    index, roles, omega_op = {}, {}, {}
    for part in geom.parts:
        rot = None
        if part.rot_axis is not None:
            rot = (part.rot_point, part.rot_axis, 0.0)
        kw = dict(material=material, rotation=rot, name=part.name)
        if mode == "mesh":
            V, F = part_triangles(part, res)
            w = ws.add_mesh(V, F, **kw)
        else:
            w = getattr(ws, f"add_{part.kind}")(**part.params, **kw)
        index[part.name] = w
        roles[part.name] = part.role
        omega_op[part.name] = part.omega
    arrays = ws.compile()
    return DeviceWalls(geom, ws, arrays, index, roles, omega_op)
