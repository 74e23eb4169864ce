"""Is the screw's period in the flow? The harmonic fit (coarse_grain/harmonic.py) of plane time series at the
known screw frequency ω_S, its significance, its stability across gathering periods, and the v_x–v_y lag.

For each series y(t) (plane-mean v_x, v_y, v_z on z0, z1, z2, and the throughput V̇(z; t) there):

- the fit a_0 + Σ_k a_k cos kω_Sτ + b_k sin kω_Sτ over the whole window, with A_1 = √(a_1² + b_1²) and
  φ_1 = atan2(b_1, a_1) (y peaks at τ = φ_1/ω_S), their 95 % intervals and the p-value of "no first harmonic";
- **stability**: the first harmonic fitted on each gathering period alone, c_p = (a_1, b_1)_p, against the
  pooled c̄ with the pooled covariance C scaled to one period, Q = Σ_p (c_p − c̄)ᵀ (P C)⁻¹ (c_p − c̄) ~ χ²_{2(P−1)};
  a p-value below 0.01 says the signal's amplitude or phase changed between periods;
- **lag**: Δφ = φ_1(v_x) − φ_1(v_y) (rad, wrapped to (−π, π]) with its jackknife interval; Δφ > 0 means v_x
  peaks Δφ/ω_S after v_y. The thesis reads v_y leading v_x by a quarter period in a screw turning clockwise
  (seen with the flow coming towards the viewer): Δφ = +π/2, and −π/2 counter-clockwise. (The FFT phase of
  coarse_grain/diagnostics.py has the opposite sign: there the same lag reads −π/2.)
"""
from __future__ import annotations

import math

import numpy as np
from scipy import stats

from .harmonic import HarmonicError, harmonic_fit, jackknife_stderr

__all__ = ["series_signal", "phase_lag", "STABILITY_LEVEL"]

#: p-value below which the per-period first harmonics are called inconsistent
STABILITY_LEVEL = 0.01


def series_signal(times, values, *, omega: float, order: int, t_ref: float, alpha: float = 0.05,
                  blocks_per_period: int = 4, n_periods: int | None = None) -> dict:
    """Harmonic fit and tests of the columns of ``values`` (n, m); see the module docstring. Returns arrays over
    the m columns: coef (m, p), cov (m, p, p), amplitude, amplitude_ci, phase, phase_ci, p_value, resolved,
    stability_p, and the fit's n_blocks; plus ``fit`` (the HarmonicFit)."""
    t = np.asarray(times, float)
    y = np.asarray(values, float).reshape(t.size, -1)
    f = harmonic_fit(t, y, omega=omega, order=order, t_ref=t_ref, blocks_per_period=blocks_per_period,
                     min_periods=2.0)
    amp, ph = f.amplitude(1), f.phase(1)
    q = stats.t.ppf(0.975, f.dof)
    amp_ci = q * jackknife_stderr(amp, np.hypot(f.replicates[:, 1], f.replicates[:, 2]))
    ph_ci = np.minimum(q * jackknife_stderr(ph, np.arctan2(f.replicates[:, 2], f.replicates[:, 1]), wrap=True),
                       math.pi)
    pv = f.p_value(1)
    out = {"coef": np.moveaxis(f.coef[: 1 + 2 * order], 0, -1), "cov": np.moveaxis(f.cov, (0, 1), (-2, -1)),
           "amplitude": amp, "amplitude_ci": amp_ci, "phase": ph, "phase_ci": ph_ci, "p_value": pv,
           "resolved": pv < alpha, "n_blocks": f.n_blocks, "fit": f}
    # stability across the gathering periods
    T = 2 * math.pi / omega
    dt = float(np.median(np.diff(t)))
    P = n_periods or int(round((t[-1] - t[0] + dt) / T))
    stab = np.full(y.shape[1], float("nan"))
    if P >= 2:
        per = np.minimum(np.floor((t - t[0] + 0.5 * dt) / T + 1e-9).astype(int), P - 1)
        cs = []
        try:
            for j in range(P):
                m = per == j
                cs.append(harmonic_fit(t[m], y[m], omega=omega, order=1, t_ref=t_ref,
                                       blocks_per_period=blocks_per_period, min_periods=0.99).coef[1:3])
        except HarmonicError:
            cs = []
        if cs:
            c = np.stack(cs)                       # (P, 2, m)
            cbar = f.coef[1:3]
            C = P * f.cov[1:3, 1:3]                # (2, 2, m)
            Q = np.zeros(y.shape[1])
            for j in range(P):
                d = c[j] - cbar
                det = C[0, 0] * C[1, 1] - C[0, 1] ** 2
                with np.errstate(divide="ignore", invalid="ignore"):
                    Q += (C[1, 1] * d[0] ** 2 - 2 * C[0, 1] * d[0] * d[1] + C[0, 0] * d[1] ** 2) / det
            stab = np.where(np.isfinite(Q), stats.chi2.sf(Q, 2 * (P - 1)), float("nan"))
            out["period_amplitude"] = np.hypot(c[:, 0], c[:, 1])
            out["period_phase"] = np.arctan2(c[:, 1], c[:, 0])
    out["stability_p"] = stab
    return out


def phase_lag(sig: dict, i: int, j: int) -> tuple[float, float]:
    """(Δφ, 95 % half-width) of φ_1(column i) − φ_1(column j) of a :func:`series_signal` result, in rad."""
    f = sig["fit"]
    ph = np.arctan2(f.coef[2], f.coef[1])
    rep = np.arctan2(f.replicates[:, 2], f.replicates[:, 1])
    d = float(np.angle(np.exp(1j * (ph[i] - ph[j]))))
    drep = np.angle(np.exp(1j * (rep[:, i] - rep[:, j])))
    hw = float(stats.t.ppf(0.975, f.dof) * jackknife_stderr(d, drep, wrap=True))
    return d, min(hw, math.pi)
