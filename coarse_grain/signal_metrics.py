"""The screw signal in the CG stage's metrics: the first harmonic at ω_S (rad/s) of the plane-mean velocity (m/s)
and of the throughput (m³/s) on the diagnostic planes (``coarse_grain.screw_signal``), with the v_x − v_y phase
lag against the quarter period of a turning screw, and the share of inlet nodes whose velocity harmonic is
resolved (``coarse_grain.harmonic``)."""
from __future__ import annotations

import math

import numpy as np

from .diagnostics import rotation_sign
from .harmonic import HarmonicError, cross_validate_order
from .screw_signal import STABILITY_LEVEL, phase_lag, series_signal
from .settings import CGSettings

__all__ = ["plane_signal_metrics", "inlet_harmonic_metrics", "COMPONENTS"]


COMPONENTS = ("v_x", "v_y", "v_z")


def _signal_record(sig: dict, k: int) -> dict:
    r = {"amplitude": float(sig["amplitude"][k]), "amplitude_ci95": float(sig["amplitude_ci"][k]),
         "phase_rad": float(sig["phase"][k]), "phase_ci95_rad": float(sig["phase_ci"][k]),
         "mean": float(sig["coef"][k, 0]), "p_value": float(sig["p_value"][k]), "resolved": bool(sig["resolved"][k]),
         "stability_p": float(sig["stability_p"][k])}
    r["stable"] = bool(not math.isfinite(r["stability_p"]) or r["stability_p"] >= STABILITY_LEVEL)
    return r


def plane_signal_metrics(settings: CGSettings, ts: dict, valid, thr, t_ref: float, t_end: float, origin: float):
    """The first harmonic at ω_S of the plane-mean velocity and of the throughput on the diagnostic planes
    (coarse_grain/screw_signal.py): (profiles.h5 group, metrics)."""
    kw = dict(omega=settings.omega, order=settings.harmonics, t_ref=origin, alpha=settings.significance,
              blocks_per_period=settings.blocks_per_period, n_periods=settings.n_periods)
    planes = np.asarray(ts["planes_z"], float)
    npl = planes.size
    group: dict = {}
    met: dict = {"planes_z": planes.tolist(), "order": settings.harmonics, "alpha": settings.significance,
                 "omega_rad_s": settings.omega}
    t = ts["times"]
    if np.all(valid) and t.size >= 8:
        try:
            sv = series_signal(t, ts["velocity"].reshape(t.size, npl * 3), **kw)
        except HarmonicError as exc:
            met["error"] = str(exc)
            return group, met
        lag = np.array([phase_lag(sv, 3 * k, 3 * k + 1) for k in range(npl)])
        group.update({"times": t, "coef": sv["coef"].reshape(npl, 3, -1), "p_value": sv["p_value"].reshape(npl, 3),
                      "amplitude_ci": sv["amplitude_ci"].reshape(npl, 3),
                      "phase_ci": sv["phase_ci"].reshape(npl, 3),
                      "stability_p": np.nan_to_num(sv["stability_p"].reshape(npl, 3), nan=1.0),
                      "band_cov": sv["cov"][:, : 1 + 2 * settings.harmonics, : 1 + 2 * settings.harmonics]
                      .reshape(npl, 3, 1 + 2 * settings.harmonics, 1 + 2 * settings.harmonics),
                      "phase_lag_xy": lag[:, 0], "phase_lag_xy_ci": lag[:, 1],
                      "attrs": {"omega": settings.omega, "t_origin": origin, "order": settings.harmonics,
                                "alpha": settings.significance, "n_blocks": sv["n_blocks"]}})
        for c, name in enumerate(COMPONENTS):
            met[name] = [_signal_record(sv, 3 * k + c) for k in range(npl)]
        quarter = 0.5 * math.pi * rotation_sign(settings.rotation)
        met["phase_lag_vx_minus_vy_rad"] = lag[:, 0].tolist()
        met["phase_lag_vx_minus_vy_ci95_rad"] = lag[:, 1].tolist()
        met["quarter_period_lag_expected_rad"] = quarter
        met["quarter_period_lag_consistent"] = [bool(abs(math.remainder(d - quarter, 2 * math.pi)) <= h)
                                                for d, h in lag]
    if thr is not None:
        zq = np.asarray(thr["plane_z"], float)
        cols = [int(np.argmin(np.abs(zq - z))) for z in planes]
        if all(abs(zq[c] - z) < 1e-6 for c, z in zip(cols, planes)):
            sel = (thr["times"] > t_ref) & (thr["times"] <= t_end + 1e-9 * settings.period)
            try:
                sq = series_signal(thr["times"][sel], thr["volume_rate"][sel][:, cols], **kw)
                met["throughput"] = [_signal_record(sq, k) for k in range(npl)]
                group["throughput_coef"] = sq["coef"]
                group["throughput_p_value"] = sq["p_value"]
            except HarmonicError as exc:
                met["throughput_error"] = str(exc)
    return group, met


def inlet_harmonic_metrics(settings: CGSettings, fields, snaps, t_ref: float, t_end: float, origin: float) -> dict:
    """Share of the inlet nodes whose velocity's first harmonic is resolved, and the cross-validated order."""
    h = fields.harmonic
    valid = h.velocity_nodes
    n = int(valid.sum())
    out = {"order": h.order, "n_blocks": h.n_blocks, "alpha": h.alpha, "valid_nodes": n}
    for c, name in enumerate(COMPONENTS):
        out[f"{name}_resolved_fraction"] = float(h.velocity_resolved[..., c][valid].mean()) if n else 0.0
        amp = np.hypot(h.velocity[1, ..., c], h.velocity[2, ..., c])
        out[f"{name}_first_harmonic_rms_m_s"] = float(np.sqrt(np.mean(amp[valid] ** 2))) if n else 0.0
    eps = 1e-9 * settings.period
    sel = (snaps.times >= t_ref - eps) & (snaps.times < t_end - eps)
    if settings.n_periods >= 2 and sel.sum() > 8:
        flux = snaps.momentum_density[sel][..., 2]
        cv = cross_validate_order(snaps.times[sel], flux, omega=settings.omega, t_ref=origin,
                                  orders=tuple(range(1, 6)))
        out["cross_validation"] = {"orders": cv["orders"], "relative_error": cv["relative_error"],
                                   "best_order": cv["best"], "field": "momentum density p_z at the inlet nodes"}
    return out
