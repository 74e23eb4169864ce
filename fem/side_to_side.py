"""Side-to-side difference of the ribbon (traces A and B near the two seals) and its screw-period harmonic.

For a trace pair a(t), b(t) over the last screw period, d = a − b is fitted by least squares with

    d(t) ≈ d̄ + c_s sin(ω_S t) + c_c cos(ω_S t),     A₁ = sqrt(c_s² + c_c²),  φ₁ = atan2(c_c, c_s)

(t the FEM's time, whose origin is the CG inlet field's: φ₁ is the phase relative to the screw's reference of the
CG phase average). The DEM sampling noise comes from G delete-a-group jackknife replicates of the inlet fit, each
run through the FEM (``fem.noise_band``): SE² = (G − 1)/G Σ_g (θ_g − θ̄)² for θ ∈ {d̄, c_s, c_c, A₁}. The mean
is *resolved* when |d̄| > t_{G−1, 0.975} SE; the first harmonic when the 95 % box of (c_s, c_c) excludes 0, each
component at t_{G−1, 1−0.05/4} (Bonferroni; a test on A₁ itself would be biased, since A₁ ≥ 0 under noise alone).
A₁'s own interval (t_{G−1, 0.975} SE of A₁) is reported. Without replicates nothing is resolved.

The inlet-to-gap lag: the first-harmonic phase of the inlet's side-to-side axial-velocity difference φ_in against
that of d, τ = ((φ_in − φ₁) mod 2π)/ω_S (a delay y(t − τ) moves the phase by −ω_S τ). Units: those of the traces;
phases rad, times s.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["first_harmonic", "side_to_side", "lag", "verdict", "side_to_side_record"]


def _fit(t, y, period: float) -> np.ndarray:
    t, y = np.asarray(t, float), np.asarray(y, float)
    w = 2 * np.pi / period
    X = np.column_stack([np.ones_like(t), np.sin(w * t), np.cos(w * t)])
    return np.linalg.lstsq(X, y, rcond=None)[0]


def first_harmonic(t, y, period: float) -> tuple[float, float, float]:
    """(mean, A₁, φ₁) of the least-squares fit y ≈ m + c_s sin ωt + c_c cos ωt, ω = 2π/period."""
    c = _fit(t, y, period)
    return float(c[0]), float(math.hypot(c[1], c[2])), float(math.atan2(c[2], c[1]))


def _jackknife_half_width(values, level: float) -> float:
    """t_{G−1, (1+level)/2} × the delete-a-group jackknife SE of the replicate values."""
    from scipy import stats
    v = np.asarray(values, float)
    G = len(v)
    se = math.sqrt((G - 1) / G * float(np.sum((v - v.mean()) ** 2)))
    return float(stats.t.ppf(0.5 + level / 2, G - 1)) * se


def side_to_side(t, a, b, period: float, replicates_a=None, replicates_b=None, level: float = 0.95) -> dict:
    """The side-to-side record of traces ``a`` and ``b`` over times ``t`` (one screw period), with the jackknife
    replicates (G × len(t) each) of the noise band if given."""
    c = _fit(t, np.asarray(a, float) - np.asarray(b, float), period)
    mean, amp, phase = float(c[0]), float(math.hypot(c[1], c[2])), float(math.atan2(c[2], c[1]))
    out = {"mean_difference": mean, "amplitude": amp, "phase_rad": phase, "level": level, "replicates": 0,
           "mean_half_width": None, "amplitude_half_width": None, "mean_resolved": None, "amplitude_resolved": None}
    if replicates_a is not None and replicates_b is not None and len(replicates_a) >= 2:
        fits = np.array([_fit(t, np.asarray(ra, float) - np.asarray(rb, float), period)
                         for ra, rb in zip(replicates_a, replicates_b)])
        hm = _jackknife_half_width(fits[:, 0], level)
        ha = _jackknife_half_width(np.hypot(fits[:, 1], fits[:, 2]), level)
        box = 1.0 - (1.0 - level) / 2                    # Bonferroni over the two components
        hs, hc = (_jackknife_half_width(fits[:, k], box) for k in (1, 2))
        out.update(replicates=len(fits), mean_half_width=hm, amplitude_half_width=ha,
                   component_half_widths=[hs, hc], mean_resolved=bool(abs(mean) > hm),
                   amplitude_resolved=bool(abs(c[1]) > hs or abs(c[2]) > hc))
    return out


def lag(phase_inlet: float, phase_gap: float, period: float) -> float:
    """The delay τ ∈ [0, period) that turns a first harmonic of phase ``phase_inlet`` into one of ``phase_gap``."""
    return float(((phase_inlet - phase_gap) % (2 * np.pi)) / (2 * np.pi) * period)


def verdict(rec: dict, what: str = "amplitude") -> str:
    """'resolved', 'not resolved' or 'no noise band' for ``rec[what + '_resolved']`` of a :func:`side_to_side`
    record."""
    r = rec.get(f"{what}_resolved")
    return "no noise band" if r is None else ("resolved" if r else "not resolved")


def side_to_side_record(st, series: dict, band: dict | None) -> dict:
    """metrics.json ``side_to_side`` (fem/side_to_side.py): over the last screw period, the first harmonic of the
    ribbon density and roll pressure at A and B and of A − B, resolved against the noise band's replicates, and
    the lag of the ribbon's side-to-side difference behind the inlet's."""
    t = np.asarray(series["times"], float)
    n = max(1, int(round(st.period / st.flow.dt)))
    last = slice(max(0, len(t) - n), None)
    tl = t[last]
    rep = (lambda k: band.get(f"{k}_replicates")) if band else (lambda k: None)
    out = {"times_s": [float(tl[0]), float(tl[-1])], "period_s": st.period}
    for q in ("density", "pressure"):
        a, b = (np.asarray(series[f"{q}_{s}"], float)[last] for s in ("A", "B"))
        zero = np.zeros_like(a)
        z_rep = None if rep(f"{q}_A") is None else [zero] * len(rep(f"{q}_A"))
        out[q] = side_to_side(tl, a, b, st.period, rep(f"{q}_A"), rep(f"{q}_B"))
        out[f"{q}_A"] = side_to_side(tl, a, zero, st.period, rep(f"{q}_A"), z_rep)
        out[f"{q}_B"] = side_to_side(tl, b, zero, st.period, rep(f"{q}_B"), z_rep)
    vz = series.get("inlet_velocity_z")
    if vz is not None and len(vz) == len(t):
        vz = np.asarray(vz, float)[last]                      # (t, y, x) on the inlet plane
        nx = vz.shape[2]
        xs = np.linspace(-0.5, 0.5, nx) * st.geometry.w_roll
        iA = int(np.argmin(np.abs(xs - (-0.5 * st.geometry.w_roll + st.trace_offset))))
        iB = int(np.argmin(np.abs(xs - (0.5 * st.geometry.w_roll - st.trace_offset))))
        d_in = np.nanmean(vz[:, :, iA], axis=1) - np.nanmean(vz[:, :, iB], axis=1)
        m_in, a_in, p_in = first_harmonic(tl, d_in, st.period)
        out["inlet_velocity_z"] = {"mean_difference": m_in, "amplitude": a_in, "phase_rad": p_in}
        out["lag_inlet_to_gap_s"] = lag(p_in, out["density"]["phase_rad"], st.period)
        out["lag_inlet_to_gap_periods"] = out["lag_inlet_to_gap_s"] / st.period
    return out
