"""Local frames and parametrisations of the analytic wall shapes, from the keyword arguments of their
``WallSet.add_*`` call (shared by the builder, the triangulations, the reference distances and the LIGGGHTS mesh
export)."""
from __future__ import annotations

import math

import numpy as np

from .layout import WallInputError

__all__ = ["frame_from_axis", "helicoid_param", "revolution_segment"]


def frame_from_axis(a, u_hint=None):
    """Orthonormal (u, v, a) with a = normalised axis; u along ``u_hint`` projected (or a fixed choice)."""
    a = np.asarray(a, dtype=float)
    a = a / np.linalg.norm(a)
    if u_hint is not None:
        u = np.asarray(u_hint, dtype=float)
        u = u - a * (u @ a)
        if np.linalg.norm(u) < 1e-12:
            raise WallInputError(f"u_dir = {u_hint!r} is parallel to the axis {a.tolist()}; give a perpendicular one")
    else:
        trial = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        u = trial - a * (trial @ a)
    u = u / np.linalg.norm(u)
    v = np.cross(a, u)
    return u, v, a


def helicoid_param(p):
    """(λ, ψ_s, ψ_e, z_ref) of a helicoid from its builder parameters (see WallSet.add_helicoid)."""
    lam = p["handedness"] * p["pitch"] / (2 * math.pi)
    phase = p.get("phase", 0.0)
    zs, ze = p["z_start"], p["z_end"]
    ps = phase
    pe = phase + (ze - zs) / lam
    zref = zs - lam * phase
    if pe < ps:
        ps, pe = pe, ps
    return lam, ps, pe, zref


def revolution_segment(kind, p):
    """(origin, (u, v, a), (ρ0, z0, ρ1, z1, side, φ_lo, span)) of a cylinder / cone / disc / annulus from builder
    params."""
    pr = p.get("phi_range")
    sector = (-math.pi, 2 * math.pi) if pr is None else (pr[0], pr[1] - pr[0])
    if kind in ("cylinder", "cone"):
        origin = np.asarray(p["axis_point"], float)
        frame = frame_from_axis(p["axis_dir"], p.get("u_dir"))
        if kind == "cylinder":
            seg = (p["radius"], p["z_min"], p["radius"], p["z_max"])
        else:
            seg = (p["r_min_z"], p["z_min"], p["r_max_z"], p["z_max"])
        # (dz, −dρ) points away from the axis for z_max > z_min; inner walls face the axis
        side = -1.0 if p.get("inner", True) else 1.0
    else:
        origin = np.asarray(p["center"], float)
        frame = frame_from_axis(p["normal"], p.get("u_dir"))
        rin = p.get("r_inner", 0.0)
        seg = (rin, 0.0, p["radius"] if kind == "disc" else p["r_outer"], 0.0)
        side = -1.0  # (dz, −dρ) = (0, −L) is −a: side −1 orients the normal along +normal
    return origin, frame, (*seg, side, *sector)
