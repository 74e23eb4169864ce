"""Filling the annulus: a face-centred cubic lattice of candidates clear of the walls, and the periodic overlap
test of a top-up against the particles already there."""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial import cKDTree

from .geometry import ConveyorGeometry, build_walls
from .settings import ConveyorError

__all__ = ["lattice_fill"]


def lattice_fill(g: ConveyorGeometry, r_mean, polydispersity, rng, *, y_min=None, gap=0.02):
    """Candidate (positions (n, 3), radii (n,)) on a face-centred cubic lattice of nearest-neighbour distance
    s = 2 r_max (1 + gap) (packing 0.74 (r/(r_max (1 + gap)))^3) in the annulus of the periodic box, at least r
    from casing and shaft and clear of the flight at t = 0 (exact flight distance); only sites above ``y_min`` if
    given. The cube side along z is stretched to L / floor(L/a) (a = √2 s), so the lattice is periodic over L and
    no two sites are closer than s."""
    r_max = r_mean * (1 + polydispersity)
    s = 2 * r_max * (1 + gap)
    a = math.sqrt(2.0) * s
    nz = int(math.floor(g.L / a))
    if nz < 1:
        raise ConveyorError(f"periodic length L = {g.L!r} m is shorter than the lattice cube side {a:.4g} m")
    az = g.L / nz
    off = (rng.random(2) - 0.5) * a
    nxy = int(math.ceil(2 * g.R_C / a)) + 2
    ix = np.arange(-nxy // 2 - 1, nxy // 2 + 2)
    I, J, K = np.meshgrid(ix, ix, np.arange(nz), indexing="ij")
    base = np.stack([I.ravel() * a + off[0], J.ravel() * a + off[1], g.z0 + K.ravel() * az], 1)
    basis = np.array([[0, 0, 0], [0.5 * a, 0.5 * a, 0], [0.5 * a, 0, 0.5 * az], [0, 0.5 * a, 0.5 * az]])
    P = (base[:, None, :] + basis[None, :, :]).reshape(-1, 3)
    if y_min is not None:
        P = P[P[:, 1] > y_min]
    r = r_mean * (1.0 + polydispersity * (2.0 * rng.random(len(P)) - 1.0))
    rho = np.hypot(P[:, 0], P[:, 1])
    ok = (rho + r < g.R_C * (1 - 1e-6)) & (rho - r > g.R_S * (1 + 1e-6))
    P, r = P[ok], r[ok]
    ws, _ = build_walls(g)
    arr = ws.compile()
    from ..walls import _min_distance  # dem.scenes.walls loads the numba wall kernels (see build_walls)
    d = _min_distance(arr, len(ws), 0.0, np.ascontiguousarray(P), np.zeros(len(ws), np.int64))
    keep = d > r * (1 + 1e-3)
    return P[keep], r[keep]


def _periodic_clear(P, r, x_old, r_max, L):
    """Mask of candidates P (radii r) that overlap none of the particles at x_old (radii <= r_max), periodic in z."""
    if len(x_old) == 0 or len(P) == 0:
        return np.ones(len(P), bool)
    lo = min(P[:, 2].min(), x_old[:, 2].min())
    box = np.array([np.inf, np.inf, L])
    # cKDTree with periodic z needs coordinates in [0, L) and finite box sizes in every periodic dimension
    span = 10.0 * (np.abs(np.concatenate([P[:, :2], x_old[:, :2]])).max() + 1.0)
    box[:2] = span
    def wrap(a):
        b = a.copy()
        b[:, :2] += span / 2
        b[:, 2] = np.mod(b[:, 2] - lo, L)
        return b
    tree = cKDTree(wrap(x_old), boxsize=box)
    d, _ = tree.query(wrap(P), k=1, distance_upper_bound=2 * r_max * 1.01)
    return d > (r + r_max) * (1 + 1e-6)
