"""The outputs of one rung's results folder and their errors against the ladder's reference rung.

Errors are relative: |q − q_ref| / |q_ref| for scalars; for fields the L2 norm of the difference over the grid
divided by the L2 norm of the reference field (both where the reference is valid)."""
from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..contracts.inlet_fields import read_inlet_fields
from ..contracts.nip import read_nip
from ..contracts.throughput import read_throughput
from .ladders import Ladder, Rung

__all__ = ["field_error", "phase_lag", "phase_difference", "ribbon_map_error", "extract_outputs"]

def field_error(field: np.ndarray, ref: np.ndarray, mask: np.ndarray | None = None) -> float:
    """||f − f_ref||_2 / ||f_ref||_2 over the nodes where ``mask`` (default: all) is true."""
    f, g = np.asarray(field, float), np.asarray(ref, float)
    m = np.ones(g.shape, bool) if mask is None else np.asarray(mask, bool)
    den = float(np.sqrt(np.sum(g[m] ** 2)))
    return float(np.sqrt(np.sum((f[m] - g[m]) ** 2)) / den) if den > 0 else float("nan")



def phase_lag(times, inlet, response, period: float) -> float:
    """Lag of ``response`` behind ``inlet`` at the screw period T, in periods (0 ≤ lag < 1): each series is fitted
    by least squares with a + b sin(2πt/T) + c cos(2πt/T), i.e. a + A sin(2πt/T + φ), and lag = (φ_in − φ_resp)/2π
    mod 1 (the FEM output: the density at A behind the inlet mass rate, over the last third of the run)."""
    from fem.metrics import periodic_stats   # the FEM stage, loaded for FEM rungs only; the fit of metrics.json
    t = np.asarray(times, float)
    phi_in, phi_resp = (periodic_stats(t, np.asarray(y, float), period)["phase_rad"] for y in (inlet, response))
    return float(((phi_in - phi_resp) / (2 * np.pi)) % 1.0)



def phase_difference(a: float, b: float) -> float:
    """|a − b| on the circle of one period (phases in periods): at most 0.5 (the error of the phase_lag output,
    in periods, not relative)."""
    return float(abs((a - b + 0.5) % 1.0 - 0.5))



def _last_period(times, dens, period: float):
    """(phase t mod T, density rows) of the samples in the last screw period T of a ribbon map (nt, nx)."""
    t = np.asarray(times, float)
    sel = t > t[-1] - period * (1 - 1e-9)
    return np.mod(t[sel], period), np.asarray(dens, float)[sel]



def ribbon_map_error(rib, ref, period: float) -> float:
    """Relative L2 difference of two ribbon density maps ρ_gap(x, t*) over the last screw period T.

    ``rib``, ``ref``: (x, times, density_gap) of nip.h5. Each map's last period is taken by phase t* = t mod T
    (the CG inlet, hence the FEM's forcing, is periodic in t with period T, so maps of runs of different length are
    compared at the same screw phase); ``rib`` is interpolated linearly onto the reference's x nodes and
    (periodically) its phases:  e = ‖ρ − ρ_ref‖₂ / ‖ρ_ref‖₂ over the reference's (phase, x) samples."""
    xa, ta, da = rib
    xr, tr, dr = ref
    pa, Da = _last_period(ta, da, period)
    pr, Dr = _last_period(tr, dr, period)
    Dx = np.array([np.interp(xr, xa, row) for row in Da])                 # onto the reference's x
    order = np.argsort(pa)
    D = np.array([np.interp(pr, pa[order], Dx[order, j], period=period) for j in range(Dx.shape[1])]).T
    den = float(np.sqrt(np.sum(Dr ** 2)))
    return float(np.sqrt(np.sum((D - Dr) ** 2)) / den) if den > 0 else float("nan")



def extract_outputs(root: Path, period: float | None = None) -> dict[str, Any]:
    """The study outputs of one rung's results folder (whatever of them its files allow).

    ``period``: the screw period T (s), for the ribbon map's last period (default: a third of the FEM run)."""
    out: dict[str, Any] = {}
    tp = root / "dem" / "throughput.h5"
    if tp.exists():
        d = read_throughput(tp)
        sel = d["phase"] == 3 if "phase" in d and np.any(d["phase"] == 3) else slice(len(d["times"]) // 2, None)
        rate = d["volume_rate"][sel]
        out["throughput"] = float(np.mean(rate[:, : min(4, rate.shape[1])]))
    fi = root / "cg" / "inlet_fields.h5"
    if fi.exists():
        f = read_inlet_fields(fi)
        out["_inlet"] = f
        vx = np.array([np.mean(f.velocity[k, ..., 0][f.mask[k]]) if f.mask[k].any() else 0.0
                       for k in range(len(f.phase_times))])
        out["vx_amplitude"] = float((vx.max() - vx.min()) / 2) if len(vx) else float("nan")
    nip = root / "fem" / "nip.h5"
    if nip.exists():
        n = read_nip(nip)
        last = n.times >= n.times[-1] - (n.times[-1] - n.times[0]) / 3 if len(n.times) > 1 else slice(None)
        out["peak_pressure"] = float(max(n.pressure_upper[last].max(), n.pressure_lower[last].max()))
        out["density_mean"] = float(n.density_gap[last].mean())
        dA = n.density_A[last]
        out["density_amplitude"] = float((dA.max() - dA.min()) / 2)
        T = float(period) if period else (n.times[-1] - n.times[0]) / 3
        if "mass_in" in n.extra and len(n.times[last]) >= 4:
            out["phase_lag"] = phase_lag(n.times[last], n.extra["mass_in"][last], dA, T)
        out["_ribbon"] = (np.asarray(n.x, float), np.asarray(n.times, float), np.asarray(n.density_gap, float))
        out["_period"] = T
        out["ribbon_map"] = float(_last_period(n.times, n.density_gap, T)[1].mean())   # its mean (value column)
    return out



def _phase_mean(f) -> np.ndarray:
    """Time mean over the phases of the phase-averaged v_z (where every phase is valid; 0 elsewhere)."""
    m = f.mask.all(0)
    return np.where(m, f.velocity[..., 2].mean(0), 0.0)



def _inlet_error(f, ref, mean: bool = False) -> float:
    """L2 error of the phase-averaged v_z field against the reference, on the reference grid (Keys transfer).

    ``mean``: of the time-mean field over the phases (``inlet_vz_mean``: the steady part, far less noisy)."""
    vz_ref = ref.velocity[..., 2]
    same = f.velocity.shape == ref.velocity.shape and np.allclose(f.x, ref.x) and np.allclose(f.y, ref.y)
    if mean and same:
        return field_error(_phase_mean(f), _phase_mean(ref), ref.mask.all(0) & f.mask.all(0))
    if same:
        return field_error(f.velocity[..., 2], vz_ref, ref.mask & f.mask)
    from coarse_grain.keys import interp2d  # coarse_grain compiles numba kernels on import

    X, Y = np.meshgrid(ref.x, ref.y)
    pts = np.column_stack([X.ravel(), Y.ravel()])
    vals = np.stack([interp2d(f.x, f.y, f.velocity[k, ..., 2], pts, outside="clamp").reshape(X.shape)
                     for k in range(f.velocity.shape[0])])
    if mean or vals.shape != vz_ref.shape:  # different phase counts: compare the time means
        return field_error(vals.mean(0), vz_ref.mean(0), ref.mask.all(0))
    return field_error(vals, vz_ref, ref.mask)



def _rung_rows(lad: Ladder, rung: Rung, i: int, outs: dict, ref_out: dict, timing: dict) -> list[dict]:
    rows = []
    for q in lad.outputs:
        if q in ("inlet_vz", "inlet_vz_mean"):
            if "_inlet" not in outs or "_inlet" not in ref_out:
                continue
            mean = q == "inlet_vz_mean"
            err = 0.0 if i == 0 else _inlet_error(outs["_inlet"], ref_out["_inlet"], mean=mean)
            vz = outs["_inlet"].velocity[..., 2]
            val = float(np.abs(_phase_mean(outs["_inlet"]) if mean else vz).max())
        elif q == "phase_lag":
            if q not in outs or q not in ref_out:
                continue
            val = outs[q]
            err = 0.0 if i == 0 else phase_difference(val, ref_out[q])
        elif q == "ribbon_map":
            if "_ribbon" not in outs or "_ribbon" not in ref_out:
                continue
            val = outs[q]
            err = 0.0 if i == 0 else ribbon_map_error(outs["_ribbon"], ref_out["_ribbon"], ref_out["_period"])
        else:
            if q not in outs or q not in ref_out:
                continue
            val = outs[q]
            err = abs(val - ref_out[q]) / abs(ref_out[q]) if ref_out[q] else float("nan")
        rows.append(dict(stage=lad.stage, knob=lad.knob, rung=rung.label, preset=rung.preset or "", **timing,
                         output=q, value=val, error=err, noise_floor="",
                         status="reference" if i == 0 else "ok"))
    return rows
