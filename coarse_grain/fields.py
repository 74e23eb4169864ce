"""What is coarse-grained: mass, momentum, volume fraction and count on a planar grid (eqs. 3.6–3.8).

For nodes r on a ``PlaneGrid`` and particles j (mass m_j kg, velocity v_j m/s, radius a_j m, position r_j):

- mass density            ρ̄(r)  = Σ_j m_j φ(r − r_j, Δ)                      kg/m³     (eq. 3.6, q = m)
- momentum density        p̄(r)  = Σ_j m_j v_j φ(r − r_j, Δ)                  kg/(m² s) (numerator of 3.8)
- velocity                v̄(r)  = p̄(r) / ρ̄(r)   where ρ̄ ≥ ρ_min, else 0 and masked   m/s (eq. 3.8)
- volume fraction         ν̄(r)  = Σ_j (4/3 π a_j³) φ(r − r_j, Δ)              —
- particle count          n(r)   = #{ j : φ(r − r_j, Δ) > 0 }                   — (particles seen by a node)

Two ways to use a kernel on a plane (``mode``):

- ``"plane"`` (default, the thesis' choice): the full 3-D kernel φ_3 evaluated at nodes on the plane,
  i.e. particles with |w_j| < Δ contribute, w_j = signed distance of r_j from the plane;
- ``"slab"``: a 2-D kernel in the plane times a top-hat of thickness h across it,
  φ = φ_2(in-plane distance) · H(h/2 − |w_j|) / h.

Both integrate to one over R³, so ρ̄ is a true mass density. Vector components stay Cartesian (world
x, y, z) whatever the plane orientation. Binning is a Numba scatter over particles into the nodes inside
each particle's support (the grid is its own cell list), run in parallel over snapshots.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

import numpy as np
from numba import njit, prange

from .grid import PlaneGrid
from .kernels import gauss_shape, heaviside_shape, lucy_shape, normalisation, shape_function

__all__ = ["SnapshotFields", "FieldError", "coarse_grain", "coarse_grain_arrays", "velocity_from_densities",
           "MODES"]

MODES = ("plane", "slab")


class FieldError(ValueError):
    """Bad particle data or CG parameters."""


@dataclass
class SnapshotFields:
    """CG fields of a series of snapshots on one grid; arrays indexed [t, y, x(, component)]."""

    times: np.ndarray             # (nt,) s
    mass_density: np.ndarray      # (nt, ny, nx) kg/m³
    momentum_density: np.ndarray  # (nt, ny, nx, 3) kg/(m² s)
    volume_fraction: np.ndarray   # (nt, ny, nx)
    count: np.ndarray             # (nt, ny, nx) int32

    def velocity(self, threshold: float):
        """(velocity (nt, ny, nx, 3) m/s, mask (nt, ny, nx) bool) by eq. 3.8 with the density mask."""
        return velocity_from_densities(self.mass_density, self.momentum_density, threshold)


def velocity_from_densities(mass_density, momentum_density, threshold: float):
    """v̄ = p̄/ρ̄ where ρ̄ ≥ threshold and ρ̄ > 0 (kg/m³), else v̄ = 0; returns (velocity, mask), True = valid.

    Never produces NaN or inf: non-finite input raises FieldError. ``threshold`` ≥ 0 (0: mask only ρ̄ = 0).
    """
    if not (math.isfinite(threshold) and threshold >= 0):
        raise FieldError(f"mask threshold={threshold!r} must be a finite mass density ≥ 0 in kg/m³")
    rho = np.asarray(mass_density, float)
    p = np.asarray(momentum_density, float)
    if not (np.all(np.isfinite(rho)) and np.all(np.isfinite(p))):
        raise FieldError("mass or momentum density contains NaN/inf: check the particle data")
    mask = (rho >= threshold) & (rho > 0.0)
    vel = np.zeros_like(p)
    np.divide(p, rho[..., None], out=vel, where=mask[..., None])
    return vel, mask


@njit(inline="always")
def _scatter(shape, slab, s, offsets, P, gp, nu, nv, rho, mom, volf, cnt):
    """Add the particles of snapshot ``s`` to the nodes inside their support.

    ``P`` rows: u, v, w (plane coordinates, m), m (kg), v_x, v_y, v_z (m/s), particle volume (m³);
    ``gp``: u0, du, v0, dv (first node and spacing, m), Δ (m), normalisation C_d/Δ^d (× 1/h in slab mode),
    h/2 (slab half thickness, m). ``shape`` and ``slab`` are compile-time constants of the callers below.
    """
    u0, du, v0, dv, width, norm, half = gp[0], gp[1], gp[2], gp[3], gp[4], gp[5], gp[6]
    inv_w = 1.0 / width
    for j in range(offsets[s], offsets[s + 1]):
        wj = P[j, 2]
        if slab:
            if abs(wj) > half:
                continue
            reach = width
        else:
            if abs(wj) >= width:
                continue
            reach = math.sqrt(width * width - wj * wj)
        uj = P[j, 0]
        vj = P[j, 1]
        i0 = max(0, int(math.ceil((uj - reach - u0) / du)))
        i1 = min(nu - 1, int(math.floor((uj + reach - u0) / du)))
        k0 = max(0, int(math.ceil((vj - reach - v0) / dv)))
        k1 = min(nv - 1, int(math.floor((vj + reach - v0) / dv)))
        mj = P[j, 3]
        pxj = mj * P[j, 4]
        pyj = mj * P[j, 5]
        pzj = mj * P[j, 6]
        volj = P[j, 7]
        for k in range(k0, k1 + 1):
            dvk = v0 + k * dv - vj
            for i in range(i0, i1 + 1):
                dui = u0 + i * du - uj
                if slab:
                    r = math.sqrt(dui * dui + dvk * dvk)
                else:
                    r = math.sqrt(dui * dui + dvk * dvk + wj * wj)
                f = shape(r * inv_w)
                if f == 0.0:
                    continue
                phi = norm * f
                rho[s, k, i] += mj * phi
                mom[s, k, i, 0] += pxj * phi
                mom[s, k, i, 1] += pyj * phi
                mom[s, k, i, 2] += pzj * phi
                volf[s, k, i] += volj * phi
                cnt[s, k, i] += 1


# One cached, parallel (over snapshots) binner per kernel and mode: the shape and the mode are compile-time
# constants (no run-time kernel branch in the loop), and module-level functions keep Numba's disk cache valid.
@njit(parallel=True, cache=True)
def _bin_lucy_plane(offsets, P, gp, nu, nv, rho, mom, volf, cnt):
    for s in prange(offsets.size - 1):
        _scatter(lucy_shape, False, s, offsets, P, gp, nu, nv, rho, mom, volf, cnt)


@njit(parallel=True, cache=True)
def _bin_lucy_slab(offsets, P, gp, nu, nv, rho, mom, volf, cnt):
    for s in prange(offsets.size - 1):
        _scatter(lucy_shape, True, s, offsets, P, gp, nu, nv, rho, mom, volf, cnt)


@njit(parallel=True, cache=True)
def _bin_gauss_plane(offsets, P, gp, nu, nv, rho, mom, volf, cnt):
    for s in prange(offsets.size - 1):
        _scatter(gauss_shape, False, s, offsets, P, gp, nu, nv, rho, mom, volf, cnt)


@njit(parallel=True, cache=True)
def _bin_gauss_slab(offsets, P, gp, nu, nv, rho, mom, volf, cnt):
    for s in prange(offsets.size - 1):
        _scatter(gauss_shape, True, s, offsets, P, gp, nu, nv, rho, mom, volf, cnt)


@njit(parallel=True, cache=True)
def _bin_heaviside_plane(offsets, P, gp, nu, nv, rho, mom, volf, cnt):
    for s in prange(offsets.size - 1):
        _scatter(heaviside_shape, False, s, offsets, P, gp, nu, nv, rho, mom, volf, cnt)


@njit(parallel=True, cache=True)
def _bin_heaviside_slab(offsets, P, gp, nu, nv, rho, mom, volf, cnt):
    for s in prange(offsets.size - 1):
        _scatter(heaviside_shape, True, s, offsets, P, gp, nu, nv, rho, mom, volf, cnt)


_BINNERS = {("lucy", "plane"): _bin_lucy_plane, ("lucy", "slab"): _bin_lucy_slab,
            ("gauss", "plane"): _bin_gauss_plane, ("gauss", "slab"): _bin_gauss_slab,
            ("heaviside", "plane"): _bin_heaviside_plane, ("heaviside", "slab"): _bin_heaviside_slab}


def _check_params(kernel, width, mode, slab_thickness):
    if mode not in MODES:
        raise FieldError(f"mode={mode!r} is unknown; allowed: {', '.join(MODES)}")
    if not (isinstance(width, (int, float)) and math.isfinite(width) and width > 0):
        raise FieldError(f"width Δ={width!r} must be a finite positive length in m")
    shape_function(kernel)  # raises KernelError for unknown names
    if mode == "slab":
        h = 2.0 * width if slab_thickness is None else slab_thickness
        if not (math.isfinite(h) and h > 0):
            raise FieldError(f"slab_thickness={slab_thickness!r} must be a finite positive length in m")
        return normalisation(kernel, 2) / width**2 / h, 0.5 * h
    return normalisation(kernel, 3) / width**3, 0.0


def _prepare(grid: PlaneGrid, snap: dict, reach_w: float):
    try:
        pos = np.asarray(snap["position"], float)
        vel = np.asarray(snap["velocity"], float)
        mass = np.asarray(snap["mass"], float)
        rad = np.asarray(snap["radius"], float)
    except KeyError as e:
        raise FieldError(f"snapshot lacks the column {e.args[0]!r} (need position, velocity, mass, radius)")
    n = mass.shape[0]
    if pos.shape != (n, 3) or vel.shape != (n, 3) or rad.shape != (n,):
        raise FieldError(f"inconsistent snapshot shapes: position {pos.shape}, velocity {vel.shape}, "
                         f"mass {mass.shape}, radius {rad.shape}")
    # signed distance from the plane first (cheap), full plane coordinates only for the particles kept
    w = pos[:, 2] - grid.z_plane if grid.is_z_plane else (pos - np.asarray(grid.origin, float)) @ grid.normal
    if not np.all(np.isfinite(w)):
        raise FieldError("particle position contains NaN/inf: check the DEM output")
    keep = np.flatnonzero(np.abs(w) <= reach_w)
    uvw = grid.to_plane(pos[keep])
    out = (uvw, mass[keep], vel[keep], 4.0 / 3.0 * math.pi * rad[keep] ** 3)
    for name, a in zip(("position", "mass", "velocity", "radius"), out):
        if not np.all(np.isfinite(a)):
            raise FieldError(f"particle {name} contains NaN/inf near the plane: check the DEM output")
    if np.any(out[1] <= 0) or np.any(out[3] < 0):
        raise FieldError("particle mass must be > 0 and radius ≥ 0 near the plane")
    return out


def coarse_grain(grid: PlaneGrid, snapshots: Iterable, *, kernel: str = "lucy", width: float,
                 mode: str = "plane", slab_thickness: float | None = None, chunk: int = 64) -> SnapshotFields:
    """CG fields for every snapshot of an iterable of ``(t, columns)`` pairs.

    ``columns``: dict with ``position`` (n,3) m, ``velocity`` (n,3) m/s, ``mass`` (n,) kg, ``radius`` (n,) m
    (the particles.h5 / LIGGGHTS dump columns). Snapshots are filtered to the particles within reach of the
    plane and binned ``chunk`` at a time (parallel over the snapshots of a chunk). ``width`` Δ in m.
    """
    norm, half = _check_params(kernel, width, mode, slab_thickness)
    if not (isinstance(chunk, int) and chunk >= 1):
        raise FieldError(f"chunk={chunk!r} must be an integer ≥ 1")
    reach_w = half if mode == "slab" else width
    binner = _BINNERS[(kernel, mode)]
    times, parts = [], []
    rho_l, mom_l, vol_l, cnt_l = [], [], [], []

    def flush():
        if not parts:
            return
        counts = np.array([p[1].shape[0] for p in parts], dtype=np.int64)
        offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        P = np.empty((int(counts.sum()), 8))
        a = 0
        for uvw, m, vel, vol in parts:
            b = a + m.shape[0]
            P[a:b, 0:3] = uvw
            P[a:b, 3] = m
            P[a:b, 4:7] = vel
            P[a:b, 7] = vol
            a = b
        ns = len(parts)
        rho = np.zeros((ns, grid.n_y, grid.n_x))
        mom = np.zeros((ns, grid.n_y, grid.n_x, 3))
        volf = np.zeros((ns, grid.n_y, grid.n_x))
        cnt = np.zeros((ns, grid.n_y, grid.n_x), dtype=np.int32)
        gp = np.array([grid.u[0], grid.dx, grid.v[0], grid.dy, width, norm, half], dtype=np.float64)
        binner(offsets, P, gp, grid.n_x, grid.n_y, rho, mom, volf, cnt)
        rho_l.append(rho); mom_l.append(mom); vol_l.append(volf); cnt_l.append(cnt)
        parts.clear()

    for t, snap in snapshots:
        times.append(float(t))
        parts.append(_prepare(grid, snap, reach_w))
        if len(parts) >= chunk:
            flush()
    flush()
    if not times:
        raise FieldError("no snapshots to coarse-grain")
    return SnapshotFields(np.asarray(times), np.concatenate(rho_l), np.concatenate(mom_l),
                          np.concatenate(vol_l), np.concatenate(cnt_l))


def coarse_grain_arrays(grid: PlaneGrid, position, velocity, mass, radius, *, t: float = 0.0, **kw) -> SnapshotFields:
    """One snapshot from plain arrays (convenience wrapper of ``coarse_grain``)."""
    snap = {"position": position, "velocity": velocity, "mass": mass, "radius": radius}
    return coarse_grain(grid, [(t, snap)], **kw)
