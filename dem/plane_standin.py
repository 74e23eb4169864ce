"""A minimal wall provider: infinite planes, fixed, always active (the engine's own stand-in for dem.walls).

Implements the wall API the engine calls (same names and signatures as ``dem.walls``): ``wall_contacts``,
``wall_distance``, ``wall_is_active``, ``wall_material``, ``wall_max_approach_speed``. A plane through point p
with unit normal n: the particle side is (x − p)·n > 0, distance d = (x − p)·n, overlap δ = r − d.
Used by dem/verify.py so the contact-law cases do not depend on the (separately verified) wall shapes.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit

__all__ = ["Planes", "PlaneArrays", "wall_contacts", "wall_distance", "wall_is_active", "wall_material",
           "wall_max_approach_speed"]

PlaneArrays = namedtuple("PlaneArrays", ("kind", "material", "point", "normal"))


class Planes:
    """Builder: ``add_plane(point, normal, material=0)``; ``compile()`` -> PlaneArrays."""

    kernel_module = __name__

    def __init__(self):
        self._p = []

    def add_plane(self, point, normal, *, material=0):
        n = np.asarray(normal, float)
        self._p.append((np.asarray(point, float), n / np.linalg.norm(n), int(material)))
        return len(self._p) - 1

    def compile(self):
        return PlaneArrays(np.zeros(len(self._p), np.int64), np.array([q[2] for q in self._p], np.int64),
                           np.array([q[0] for q in self._p]).reshape(-1, 3),
                           np.array([q[1] for q in self._p]).reshape(-1, 3))


@njit(cache=True)
def wall_distance(W, w, t, px, py, pz):
    return ((px - W.point[w, 0]) * W.normal[w, 0] + (py - W.point[w, 1]) * W.normal[w, 1]
            + (pz - W.point[w, 2]) * W.normal[w, 2])


@njit(cache=True)
def wall_contacts(W, w, t, px, py, pz, r, out_overlap, out_normal, out_vwall, out_key):
    d = wall_distance(W, w, t, px, py, pz)
    if d >= r:
        return 0
    out_overlap[0] = r - d
    for k in range(3):
        out_normal[0, k] = W.normal[w, k]
        out_vwall[0, k] = 0.0
    out_key[0] = 0
    return 1


@njit(cache=True)
def wall_is_active(W, w, t):
    return True


@njit(cache=True)
def wall_material(W, w):
    return W.material[w]


@njit(cache=True)
def wall_max_approach_speed(W, w, t):
    return 0.0
