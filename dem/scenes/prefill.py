"""Geometric pre-fill of the device and hopper top-up: non-overlapping spheres placed on a lattice, m.

Candidates are the sites of a face-centred cubic lattice of nearest-neighbour distance s = 2 r_max (1 + ε)
(cube side a = √2 s, 4 sites per cube; packing fraction of the placed spheres 0.74 (r/(r_max (1 + ε)))³ ≈ 0.5 for
±10 % radii), shifted by a seeded random offset. A site is kept when its centre lies in the device's free volume
(:func:`dem.scenes.b050h.inside_device`) and its distance to every wall (the walls' own distance functions, so the
flight, rolls and gate are respected) exceeds the radius drawn for it. Sites at least s apart never overlap, since
every radius is <= r_max. :func:`top_up` keeps only the sites that are also clear of the particles present
(a k-d tree query at r + r_max), so insertion never creates an overlap.
"""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from .b050h import B050HGeometry, inside_device

__all__ = ["fcc_sites", "draw_radii", "prefill", "top_up"]


def fcc_sites(lo, hi, spacing, rng) -> np.ndarray:
    """FCC lattice sites (n, 3) in the box [lo, hi] (m) with nearest-neighbour distance ``spacing`` (m)."""
    lo = np.asarray(lo, float)
    hi = np.asarray(hi, float)
    a = np.sqrt(2.0) * spacing
    off = rng.random(3) * a
    n = np.ceil((hi - lo) / a).astype(int) + 2
    g = np.stack(np.meshgrid(*[np.arange(-1, k) for k in n], indexing="ij"), -1).reshape(-1, 3) * a
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) * a
    P = (g[:, None, :] + basis[None, :, :]).reshape(-1, 3) + lo + off - a
    keep = np.all((P >= lo) & (P <= hi), axis=1)
    return P[keep]


def draw_radii(n, r_mean, polydispersity, rng) -> np.ndarray:
    """Radii uniform in r_mean (1 ± polydispersity) (m) (thesis 3.2.3)."""
    return r_mean * (1.0 + polydispersity * (2.0 * rng.random(n) - 1.0))


def prefill(geom: B050HGeometry, walls, r_mean, polydispersity, rng, *, hopper_fill=0.5, gap=0.02,
            z_max=None) -> tuple[np.ndarray, np.ndarray]:
    """(positions (n, 3), radii (n,)) filling barrel, chamber (up to ``z_max``, default the gate plane z4) and the
    hopper up to ``hopper_fill`` of its height above the casing top; ``walls``: a DeviceWalls (distances at t = 0)."""
    r_max = r_mean * (1 + polydispersity)
    s = 2 * r_max * (1 + gap)
    lo, hi = geom.bounding_box()
    P = fcc_sites(lo, hi, s, rng)
    z_max = geom.z4 if z_max is None else z_max
    ok = inside_device(geom, P) & (P[:, 2] < z_max)
    y_top = geom.R_C + hopper_fill * (geom.hopper_h - geom.R_C)
    ok &= P[:, 1] < max(y_top, geom.w / 2)
    P = P[ok]
    r = draw_radii(len(P), r_mean, polydispersity, rng)
    d = walls.min_distance(P, 0.0)
    keep = d > r * (1 + 1e-3)
    return P[keep], r[keep]


def top_up(geom: B050HGeometry, walls, box_lo, box_hi, present_x, r_mean, polydispersity, rng, n_max: int,
           t: float) -> tuple[np.ndarray, np.ndarray]:
    """Up to ``n_max`` new particles (positions, radii) in the box (m), clear of the walls at time t and of the
    ``present_x`` particles (whose radii are <= r_max)."""
    if n_max <= 0:
        return np.zeros((0, 3)), np.zeros(0)
    r_max = r_mean * (1 + polydispersity)
    P = fcc_sites(box_lo, box_hi, 2 * r_max * 1.02, rng)
    P = P[inside_device(geom, P)]
    if len(P) == 0:
        return np.zeros((0, 3)), np.zeros(0)
    r = draw_radii(len(P), r_mean, polydispersity, rng)
    free = walls.min_distance(P, t) > r * (1 + 1e-3)
    if len(present_x):
        dist, _ = cKDTree(present_x).query(P, k=1, distance_upper_bound=2 * r_max * 1.01)
        free &= dist > r + r_max
    idx = np.flatnonzero(free)
    if len(idx) > n_max:
        idx = np.sort(rng.choice(idx, n_max, replace=False))
    return P[idx], r[idx]
