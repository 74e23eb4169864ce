"""``profiles.h5`` (format ``rollcomp.cg_profiles``, version 1): the CG stage's diagnostics for the figures.

Written atomically with provenance (``pipeline.contracts.common``). Every group is optional; SI units.

=============================  ===============  ========  ==========================================
dataset                        shape            unit      meaning
=============================  ===============  ========  ==========================================
throughput/times               (nt,)            s         output times of throughput.h5
throughput/plane_z             (np,)            m         monitoring planes (Table 3.3)
throughput/rate                (nt, np)         m³/s      V̇(z;t), smoothed as attr ``smooth`` (s) says
throughput/deviation           (nt, np)         -         Σ(V̇(z;t)), eq. 3.9
throughput/steady              (np,)            m³/s      V̇^steady over [attr window_start, window_end]
cylindrical/z_edges, z         (nb+1,), (nb,)   m         axial slices and their centres
cylindrical/v_r, v_phi, v_z    (nb,)            m/s       mass-weighted time means, eq. 3.12
cylindrical/mass               (nb,)            kg        mean particle mass per slice
cylindrical/valid              (nb,)            bool      slice held particles
planes/z                       (np,)            m         planes of the time series (z0, z1, z2)
planes/times                   (nt,)            s
planes/velocity                (nt, np, 3)      m/s       mass-weighted mean v within ±attr half_width
planes/mass, planes/count      (nt, np)         kg, -
planes/period, frequency       (np,)            s, 1/s    dominant period of v_x (FFT)
planes/phase_difference        (np,)            rad       φ_x − φ_y at that frequency
screw_signal/coef              (np, 3, p)       m/s       harmonic fit of v_x, v_y, v_z at ω_S (coarse_grain/screw_signal)
screw_signal/band_cov          (np, 3, p, p)    m²/s²     its jackknife covariance
screw_signal/p_value, stability_p (np, 3)       -         first-harmonic test, per-period consistency
screw_signal/amplitude_ci, phase_ci (np, 3)     m/s, rad  95 % half-widths
screw_signal/phase_lag_xy(_ci) (np,)            rad       φ(v_x) − φ(v_y) and its 95 % half-width
screw_signal/throughput_coef   (np, p)          m³/s      the same fit of V̇ on the planes (throughput_p_value)
snapshot/x, snapshot/y         (nx,), (ny,)     m         CG grid of the single snapshot (fig. 3.7)
snapshot/mass_density          (ny, nx)         kg/m³
snapshot/velocity              (ny, nx, 3)      m/s       0 where masked
snapshot/mask                  (ny, nx)         bool
snapshot/particle_position     (n, 3)           m         particles within Δ of the plane
snapshot/particle_velocity     (n, 3)           m/s
snapshot/particle_radius       (n,)             m
=============================  ===============  ========  ==========================================

Root attributes: z_plane (m), period (s), width (m), rotation, rotation_sign, and ``flux_*``
(``flux_cg`` = time mean of ∫∫ p̄_z dA in kg/s, ``flux_crossings`` = ρ_P V̇ at the CG plane in kg/s,
``flux_ratio``) when both are known. Snapshot attributes: time (s), chamber_width (m), grid_length (m).
Groups with invalid planes (no particles) store period = 0 and phase_difference = 0, with
``planes/valid`` False.
"""
from __future__ import annotations

import numpy as np

from pipeline.contracts.common import atomic_h5, open_contract, read_provenance

__all__ = ["FORMAT", "VERSION", "write_profiles", "read_profiles"]

FORMAT = "rollcomp.cg_profiles"
VERSION = 1


def _put(g, name, a):
    a = np.asarray(a)
    if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
        raise ValueError(f"profiles.h5: {g.name}/{name} contains NaN/inf; refusing to write")
    g.create_dataset(name, data=a)


def write_profiles(path, data: dict, scene_text: str = "", attrs: dict | None = None) -> None:
    """Write ``data`` = {group: {dataset: array, "attrs": {...}}} atomically (layout in the module docstring)."""
    clean = {}
    for k, v in (attrs or {}).items():
        if isinstance(v, float) and not np.isfinite(v):
            raise ValueError(f"profiles.h5: attribute {k} is {v}; refusing to write")
        clean[k] = v
    with atomic_h5(path, FORMAT, VERSION, scene_text, clean) as f:
        for gname, content in data.items():
            g = f.create_group(gname)
            for k, v in content.items():
                if k == "attrs":
                    for ak, av in v.items():
                        g.attrs[ak] = av
                else:
                    _put(g, k, v)


def read_profiles(path) -> dict:
    """Read a ``profiles.h5`` into {group: {dataset: array, "attrs": dict}}, root attributes under "attrs"."""
    import h5py

    out = {}
    with open_contract(path, FORMAT, VERSION) as f:
        out["attrs"] = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in f.attrs.items()}
        out["provenance"] = read_provenance(f)
        for gname, g in f.items():
            if isinstance(g, h5py.Group):
                out[gname] = {k: g[k][()] for k in g}
                out[gname]["attrs"] = {k: (v.decode() if isinstance(v, bytes) else v) for k, v in g.attrs.items()}
    return out
