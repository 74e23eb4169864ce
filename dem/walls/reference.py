"""Independent nearest-point reference for the analytic wall shapes (verification only, not used by the kernels).

Each shape is described only by its parametric boundary patches X(a, b) on a box of parameters (the definition of the
surface, not the closed forms of the kernels). The distance from a point P is
    d_ref(P) = min over patches of min over (a, b) |P − X(a, b)|,
found by brute force on a parameter grid followed by brute-force zooming about the best samples (parameters clipped
to the patch bounds, so boundary minima at edges, rims and corners come out exactly). Lengths in m.
"""
from __future__ import annotations

import math

import numpy as np

from .frames import frame_from_axis, helicoid_param, revolution_segment

__all__ = ["patches", "reference_distance", "inside_solid"]


def _cyl_patch(o, u, v, a, rho_fn, z_fn, tb, phi_center, sector=None):
    """Patch (φ, τ) -> o + ρ(τ)(cos φ u + sin φ v) + z(τ) a, φ within ±π of the point's angle (or the sector)."""

    def X(phi, tau):
        phi, tau = np.broadcast_arrays(phi, tau)
        r = rho_fn(tau)
        return (o + (r * np.cos(phi))[..., None] * u + (r * np.sin(phi))[..., None] * v
                + z_fn(tau)[..., None] * a)

    if sector is not None:
        return X, (sector, tb)
    return X, ((phi_center - math.pi, phi_center + math.pi), tb)


def patches(kind, params, P):
    """List of (X, bounds) boundary patches of a shape for the query point P (angle windows follow P)."""
    P = np.asarray(P, float)
    if kind == "plane":
        u, v, a = frame_from_axis(params["normal"])
        c = params["point"]
        L = 10.0

        def X(s, t):
            s, t = np.broadcast_arrays(s, t)
            return c + s[..., None] * u + t[..., None] * v

        su = (P - c) @ u
        sv = (P - c) @ v
        return [(X, ((su - L, su + L), (sv - L, sv + L)))]
    if kind == "rectangle":
        c, e1, e2 = (np.asarray(params[k], float) for k in ("corner", "edge1", "edge2"))

        def X(s, t):
            s, t = np.broadcast_arrays(s, t)
            return c + s[..., None] * e1 + t[..., None] * e2

        return [(X, ((0.0, 1.0), (0.0, 1.0)))]
    if kind in ("cylinder", "cone", "disc", "annulus"):
        o, (u, v, a), (r0, z0, r1, z1, _, phlo, span) = revolution_segment(kind, params)
        phc = math.atan2((P - o) @ v, (P - o) @ u)
        sector = None if span >= 2 * math.pi else (phlo, phlo + span)
        return [_cyl_patch(o, u, v, a, lambda t: r0 + t * (r1 - r0), lambda t: z0 + t * (z1 - z0), (0.0, 1.0), phc,
                           sector)]
    if kind == "roll":
        o = np.asarray(params["center"], float)
        u, v, a = frame_from_axis(params["axis_dir"])
        R, h = params["radius"], 0.5 * params["width"]
        phc = math.atan2((P - o) @ v, (P - o) @ u)
        return [_cyl_patch(o, u, v, a, lambda t: R + 0 * t, lambda t: t, (-h, h), phc),
                _cyl_patch(o, u, v, a, lambda t: t, lambda t: h + 0 * t, (0.0, R), phc),
                _cyl_patch(o, u, v, a, lambda t: t, lambda t: -h + 0 * t, (0.0, R), phc)]
    if kind == "helicoid":
        o = np.asarray(params["axis_point"], float)
        u, v, a = frame_from_axis(params["axis_dir"], params.get("u_dir"))
        RS, RB, th = params["r_inner"], params["r_outer"], 0.5 * params["thickness"]
        lam, ps, pe, zref = helicoid_param(params)

        def pt(s, psi, zeta):
            s, psi, zeta = np.broadcast_arrays(s, psi, zeta)
            return (o + (s * np.cos(psi))[..., None] * u + (s * np.sin(psi))[..., None] * v
                    + (zref + lam * psi + zeta)[..., None] * a)

        out = []
        for zt in (th, -th):
            out.append((lambda s, psi, zt=zt: pt(s, psi, zt), ((RS, RB), (ps, pe))))
        for sr in (RB, RS):
            out.append((lambda psi, zeta, sr=sr: pt(sr, psi, zeta), ((ps, pe), (-th, th))))
        for pend in (ps, pe):
            out.append((lambda s, zeta, pend=pend: pt(s, pend, zeta), ((RS, RB), (-th, th))))
        return out
    raise ValueError(f"reference: unknown kind {kind!r}")


def inside_solid(kind, params, P):
    """True where P lies strictly inside a solid shape (roll, helicoid), from the shape's definition."""
    P = np.asarray(P, float)
    if kind == "roll":
        o = np.asarray(params["center"], float)
        u, v, a = frame_from_axis(params["axis_dir"])
        q = P - o
        z = q @ a
        rho = np.linalg.norm(q - np.outer(np.atleast_1d(z), a).reshape(q.shape), axis=-1)
        return (rho < params["radius"]) & (np.abs(z) < 0.5 * params["width"])
    if kind == "helicoid":
        o = np.asarray(params["axis_point"], float)
        u, v, a = frame_from_axis(params["axis_dir"], params.get("u_dir"))
        lam, ps, pe, zref = helicoid_param(params)
        q = P - o
        x, y, z = q @ u, q @ v, q @ a
        rho = np.hypot(x, y)
        phi = np.arctan2(y, x)
        inside = np.zeros(np.shape(rho), bool)
        for k in range(int(math.floor((ps - math.pi) / (2 * math.pi))) - 1,
                       int(math.ceil((pe + math.pi) / (2 * math.pi))) + 2):
            psi = phi + 2 * math.pi * k
            inside |= ((psi > ps) & (psi < pe) & (np.abs(z - zref - lam * psi) < 0.5 * params["thickness"])
                       & (rho > params["r_inner"]) & (rho < params["r_outer"]))
        return inside
    return np.zeros(np.shape(P)[:-1], bool)


def _zoom(X, P, ba, bb, a0, b0, da, db, levels=14, m=17):
    """Brute-force zoom: best of an m x m grid of ±(da, db) about (a0, b0) (clipped to the bounds), shrunk by 4
    per level; returns (d², a, b)."""
    best = (math.inf, a0, b0)
    for _ in range(levels):
        A = np.clip(a0 + np.linspace(-da, da, m), *ba)
        B = np.clip(b0 + np.linspace(-db, db, m), *bb)
        AA, BB = np.meshgrid(A, B, indexing="ij")
        d2 = np.sum((X(AA, BB) - P) ** 2, axis=-1)
        i = np.unravel_index(np.argmin(d2), d2.shape)
        if d2[i] <= best[0]:
            best = (float(d2[i]), float(AA[i]), float(BB[i]))
        a0, b0 = best[1], best[2]
        da *= 0.25
        db *= 0.25
    return best


def reference_distance(kind, params, P, n_samples=64, n_refine=3):
    """(d_ref, q_ref): distance from P to the shape's boundary and the nearest point, independently computed by
    sampling each patch on an n_samples² grid (more along long helix parameters) and zooming (14 levels of a 17²
    grid shrinking 4x, i.e. to 1e-8 of the first spacing) about the best ``n_refine`` samples."""
    P = np.asarray(P, float)
    best = (math.inf, None)
    for X, (ba, bb) in patches(kind, params, P):
        na = n_samples
        nb = n_samples
        if kind == "helicoid" and (ba[1] - ba[0]) > 2 * math.pi + 1:
            na = int(n_samples * (ba[1] - ba[0]) / (2 * math.pi))
        if kind == "helicoid" and (bb[1] - bb[0]) > 2 * math.pi + 1:
            nb = int(n_samples * (bb[1] - bb[0]) / (2 * math.pi))
        A, B = np.meshgrid(np.linspace(*ba, na), np.linspace(*bb, nb), indexing="ij")
        d2 = np.sum((X(A, B) - P) ** 2, axis=-1).ravel()
        da = 1.5 * (ba[1] - ba[0]) / (na - 1)
        db = 1.5 * (bb[1] - bb[0]) / (nb - 1)
        for i in np.argsort(d2)[:n_refine]:
            val, a, b = _zoom(X, P, ba, bb, A.ravel()[i], B.ravel()[i], da, db)
            if val < best[0]:
                best = (val, X(a, b))
    return math.sqrt(best[0]), best[1]
