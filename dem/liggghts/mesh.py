"""Lean triangle meshes of the press parts for LIGGGHTS (``lean_triangles(part, resolution)``, m).

LIGGGHTS' cost in the B050H press is set by its mesh walls: every step ``fix move/mesh`` rotates every node and
per-element vector of a moving mesh, and every neighbour-list rebuild bins every triangle (measured with perf on the
tiny scene: ``GeneralContainer::rotate``, ``MultiNodeMesh::rotate``, ``decideRebuild``, ``TrackingMesh::map`` ≈ 35 %,
``FixNeighlistMesh::checkBin``/``handleTriangle`` ≈ 20 % of the run). The general triangulation
(:func:`dem.walls.triangulate.triangulate`) subdivides every direction to the edge length ``resolution``; along a
straight ruling of the surface that subdivision only splits a planar facet into more triangles of the same facet.
This module keeps the angular subdivision of :func:`~dem.walls.triangulate.triangulate` (the same polygon, hence the
same chord error) and drops the redundant one, so the polyhedral surface is identical:

- cylinder (and sector), roll mantle, cone: one cell along the generator (a straight line);
- disc and annulus: one ring (a planar fan / planar ring of quads);
- rectangle: two triangles;
- helicoid flight: rim and inner faces one cell across the thickness (ruled along the axis: the quads are planar
  parallelograms), end faces two triangles; the flanks' quads between two rulings are twisted (the only place where
  the radial subdivision changes the surface): they get the fewest radial cells whose twist error does not exceed
  the rim's chord error (:func:`flank_radial_cells`; tiny scene: 3 cells).
- roll side discs are left out: they lie in the cheek planes x = ±w_R/2 with the particles on the other side of the
  cheeks (unreachable).

Chord error of an angular step h on radius R: sagitta s = R (1 − cos(h / 2R)) ≈ h² / (8 R); for h = r_P = 2 mm in
the tiny scene 1.7e-5 m (roll, R = 3 cm), 2.2e-5 m (casing), 2.9e-5 m (flight rim): ≤ 1.5 % of r_P.
"""

from __future__ import annotations

import math

import numpy as np

from dem.walls.frames import frame_from_axis, helicoid_param, revolution_segment
from dem.walls.triangulate import _dedupe, _grid, _join, _n, _revolution, helicoid_points, triangulate

__all__ = ["lean_triangles", "sagitta", "flank_radial_cells", "helicoid_flank_deviation"]


def sagitta(radius: float, resolution: float) -> float:
    """Largest distance (m) between a circle of ``radius`` and its chords, with the angular count of
    :func:`~dem.walls.triangulate.triangulate` (``ceil(2πR/h)`` segments, at least 8)."""
    n = max(int(math.ceil(2 * math.pi * radius / resolution)), 8)
    return radius * (1 - math.cos(math.pi / n))


def _helicoid(p, res, n_s=None):
    origin = np.asarray(p["axis_point"], float)
    u, v, a = frame_from_axis(p["axis_dir"], p.get("u_dir"))
    RS, RB, th = p["r_inner"], p["r_outer"], 0.5 * p["thickness"]
    lam, ps, pe, zref = helicoid_param(p)
    npsi = _n((pe - ps) * RB, res, 8)
    ns = flank_radial_cells(p, res) if n_s is None else int(n_s)
    psi = np.linspace(ps, pe, npsi + 1)
    s = np.linspace(RS, RB, ns + 1)
    zeta = np.array([-th, th])
    parts = []
    for zt in (th, -th):      # flanks (twisted quads: keep the radial cells)
        parts.append(_grid(helicoid_points(origin, u, v, a, lam, zref, s[None, :], psi[:, None], zt)))
    for sr in (RB, RS):       # rim and inner faces: planar parallelograms across the thickness
        parts.append(_grid(helicoid_points(origin, u, v, a, lam, zref, sr, psi[:, None], zeta[None, :])))
    s2 = np.array([RS, RB])
    for pe_ in (ps, pe):      # radial end faces: planar rectangles
        parts.append(_grid(helicoid_points(origin, u, v, a, lam, zref, s2[:, None], pe_, zeta[None, :])))
    return _join(parts)


def flank_radial_cells(p, resolution: float) -> int:
    """Fewest radial cells of the flight flanks whose twist error (:func:`helicoid_flank_deviation`) does not exceed
    the chord error of the rim, ``sagitta(r_outer, resolution)``; at most the uniform count ceil((R_B − R_S)/h)."""
    n_max = _n(p["r_outer"] - p["r_inner"], resolution)
    tol = sagitta(p["r_outer"], resolution)
    for n in range(1, n_max):
        if helicoid_flank_deviation(p, resolution, n) <= tol:
            return n
    return n_max


def lean_triangles(part, resolution: float, *, helicoid_radial_cells: int | None = None):
    """(vertices (n, 3) m, faces (m, 3)) of a press part (``dem.scenes.b050h`` part) at t = 0; see the module
    docstring. Shapes not listed there fall back to :func:`~dem.walls.triangulate.triangulate`."""
    res = float(resolution)
    kind, p = part.kind, part.params
    if kind == "rectangle":
        c = np.asarray(p["corner"], float)
        e1, e2 = np.asarray(p["edge1"], float), np.asarray(p["edge2"], float)
        V = np.array([c, c + e1, c + e1 + e2, c + e2])
        return V, np.array([[0, 1, 2], [0, 2, 3]], np.int64)
    if kind in ("cylinder", "cone", "disc", "annulus"):
        origin, (u, v, a), (r0, z0, r1, z1, _, phlo, span) = revolution_segment(kind, p)
        return _dedupe(*_revolution(origin, u, v, a, r0, z0, r1, z1, res, phlo, span, ntau=1))
    if kind == "roll":
        c = np.asarray(p["center"], float)
        u, v, a = frame_from_axis(p["axis_dir"])
        R, h = p["radius"], 0.5 * p["width"]
        return _dedupe(*_revolution(c, u, v, a, R, -h, R, h, res, ntau=1))
    if kind == "helicoid":
        return _helicoid(p, res, helicoid_radial_cells)
    return triangulate(kind, p, res)


def helicoid_flank_deviation(p, resolution: float, n_s: int | None = None, samples: int = 6) -> float:
    """Largest normal distance (m) between the flank triangles of :func:`lean_triangles` (``n_s`` radial cells) and
    the exact flank z = z_ref + λψ ± t/2, sampled on a barycentric grid of every triangle; the normal distance of a
    point at radius s is |Δz| s / sqrt(s² + λ²)."""
    o = np.asarray(p["axis_point"], float)
    u, v, a = frame_from_axis(p["axis_dir"], p.get("u_dir"))
    RS, RB, th = p["r_inner"], p["r_outer"], 0.5 * p["thickness"]
    lam, ps, pe, zref = helicoid_param(p)
    npsi = _n((pe - ps) * RB, resolution, 8)
    ns = _n(RB - RS, resolution) if n_s is None else int(n_s)
    psi = np.linspace(ps, pe, npsi + 1)
    s = np.linspace(RS, RB, ns + 1)
    P = helicoid_points(o, u, v, a, lam, zref, s[None, :], psi[:, None], th)
    V, F = _grid(P)
    psi_v = np.repeat(psi, ns + 1)
    B = np.array([(1 - x / samples - y / samples, x / samples, y / samples)
                  for x in range(samples + 1) for y in range(samples + 1 - x)])
    X = np.einsum("kb,fbd->fkd", B, V[F]) - o          # (faces, samples, 3)
    xu, xv, xa = X @ u, X @ v, X @ a
    rad = np.hypot(xu, xv)
    ang = np.arctan2(xv, xu)
    ref = psi_v[F].mean(1)[:, None]
    ang = ang + 2 * math.pi * np.round((ref - ang) / (2 * math.pi))
    dz = xa - (zref + lam * ang + th)
    return float(np.max(np.abs(dz) * rad / np.hypot(rad, lam)))
