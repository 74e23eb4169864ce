"""Triangulations of the analytic wall shapes (for STL export and triangle-mesh runs of the same geometry).

``triangulate(kind, params, resolution) -> (vertices (n, 3) float64 m, faces (m, 3) int64)`` with ``kind`` one of
"plane", "rectangle", "cylinder", "cone", "disc", "annulus", "roll", "helicoid" and ``params`` the keyword arguments
of the matching ``WallSet.add_*`` call (the builder stores them). ``resolution`` is the largest edge length (m).
All vertices lie on the exact surface; closed solids (roll, helicoid) come out closed after vertex merging.
"""
from __future__ import annotations

import math

import numpy as np

from .frames import frame_from_axis, helicoid_param, revolution_segment
from .layout import WallInputError

__all__ = ["triangulate", "KINDS"]

KINDS = ("plane", "rectangle", "cylinder", "cone", "disc", "annulus", "roll", "helicoid")


def _grid(P, closed_u=False):
    """Triangles of a structured (nu, nv, 3) point grid; closed_u wraps the first index."""
    nu, nv = P.shape[:2]
    idx = np.arange(nu * nv).reshape(nu, nv)
    if closed_u:
        idx = np.vstack([idx, idx[:1]])
    a = idx[:-1, :-1].ravel()
    b = idx[1:, :-1].ravel()
    c = idx[1:, 1:].ravel()
    d = idx[:-1, 1:].ravel()
    F = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return P.reshape(-1, 3), F


def _join(parts):
    V = []
    F = []
    off = 0
    for Vi, Fi in parts:
        V.append(Vi)
        F.append(Fi + off)
        off += Vi.shape[0]
    V = np.concatenate(V)
    F = np.concatenate(F).astype(np.int64)
    return _dedupe(V, F)


def _dedupe(V, F):
    size = float(np.max(V.max(0) - V.min(0))) or 1.0
    key = np.round((V - V.min(0)) / (1e-10 * size)).astype(np.int64)
    _, first, inv = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inv = inv.reshape(-1)
    F = inv[F]
    ok = (F[:, 0] != F[:, 1]) & (F[:, 1] != F[:, 2]) & (F[:, 0] != F[:, 2])
    return V[first], F[ok]


def _n(length, res, lo=1):
    return max(int(math.ceil(abs(length) / res)), lo)


def _revolution(origin, u, v, a, r0, z0, r1, z1, res, phlo=0.0, span=2 * math.pi, ntau=None):
    """Surface of revolution of the segment (r0, z0)-(r1, z1); ``ntau`` cells along the generator (default from
    ``res``; 1 is exact for a straight generator)."""
    rmax = max(r0, r1)
    full = span >= 2 * math.pi
    nang = _n(span * rmax, res, 8 if full else 2)
    if ntau is None:
        ntau = _n(math.hypot(r1 - r0, z1 - z0), res)
    ang = phlo + (np.linspace(0.0, span, nang, endpoint=False) if full else np.linspace(0.0, span, nang + 1))
    tau = np.linspace(0.0, 1.0, ntau + 1)
    rho = r0 + tau * (r1 - r0)
    zz = z0 + tau * (z1 - z0)
    P = (origin + rho[None, :, None] * (np.cos(ang)[:, None, None] * u + np.sin(ang)[:, None, None] * v)
         + zz[None, :, None] * a)
    return _grid(P, closed_u=full)


def _rect(c, e1, e2, res):
    n1 = _n(np.linalg.norm(e1), res)
    n2 = _n(np.linalg.norm(e2), res)
    s = np.linspace(0.0, 1.0, n1 + 1)
    t = np.linspace(0.0, 1.0, n2 + 1)
    P = c + s[:, None, None] * e1 + t[None, :, None] * e2
    return _grid(P)


def helicoid_points(origin, u, v, a, lam, zref, s, psi, zeta):
    """Points (s cos ψ, s sin ψ, z_ref + λ ψ + ζ) of the flight, broadcast over s, ψ, ζ."""
    s, psi, zeta = np.broadcast_arrays(s, psi, zeta)
    return (origin + (s * np.cos(psi))[..., None] * u + (s * np.sin(psi))[..., None] * v
            + (zref + lam * psi + zeta)[..., None] * a)


def _helicoid(p, res):
    origin = np.asarray(p["axis_point"], float)
    u, v, a = frame_from_axis(p["axis_dir"], p.get("u_dir"))
    RS, RB, th = p["r_inner"], p["r_outer"], 0.5 * p["thickness"]
    lam, ps, pe, zref = helicoid_param(p)
    npsi = _n((pe - ps) * RB, res, 8)
    ns = _n(RB - RS, res)
    nz = _n(2 * th, res)
    psi = np.linspace(ps, pe, npsi + 1)
    s = np.linspace(RS, RB, ns + 1)
    zeta = np.linspace(-th, th, nz + 1)
    parts = []
    for zt in (th, -th):      # flanks
        parts.append(_grid(helicoid_points(origin, u, v, a, lam, zref, s[None, :], psi[:, None], zt)))
    for sr in (RB, RS):       # rim and inner faces
        parts.append(_grid(helicoid_points(origin, u, v, a, lam, zref, sr, psi[:, None], zeta[None, :])))
    for pe_ in (ps, pe):      # radial end faces
        parts.append(_grid(helicoid_points(origin, u, v, a, lam, zref, s[:, None], pe_, zeta[None, :])))
    return _join(parts)


def triangulate(kind, params, resolution):
    """Triangulate an analytic shape; see the module docstring."""
    res = float(resolution)
    if not (res > 0 and math.isfinite(res)):
        raise WallInputError(f"resolution = {resolution!r}, must be a positive edge length in m")
    p = params
    if kind == "plane":
        u, v, a = frame_from_axis(p["normal"])
        L = float(p.get("extent", 1.0))
        c = np.asarray(p["point"], float) - 0.5 * L * (u + v)
        return _dedupe(*_rect(c, L * u, L * v, res))
    if kind == "rectangle":
        c = np.asarray(p["corner"], float)
        return _dedupe(*_rect(c, np.asarray(p["edge1"], float), np.asarray(p["edge2"], float), res))
    if kind in ("cylinder", "cone", "disc", "annulus"):
        origin, (u, v, a), (r0, z0, r1, z1, _, phlo, span) = revolution_segment(kind, p)
        return _dedupe(*_revolution(origin, u, v, a, r0, z0, r1, z1, res, phlo, span))
    if kind == "roll":
        c = np.asarray(p["center"], float)
        u, v, a = frame_from_axis(p["axis_dir"])
        R, h = p["radius"], 0.5 * p["width"]
        parts = [_revolution(c, u, v, a, R, -h, R, h, res), _revolution(c, u, v, a, 0.0, -h, R, -h, res),
                 _revolution(c, u, v, a, 0.0, h, R, h, res)]
        return _join(parts)
    if kind == "helicoid":
        return _helicoid(p, res)
    raise WallInputError(f"triangulate: kind = {kind!r}; allowed {KINDS}")
