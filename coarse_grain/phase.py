"""Phase averaging over screw periods (thesis eq. 3.11), done on densities, then divided.

The screw period is T_S = 2π/ω_S. A period is split into n_b phase bins of width δ = T_S/n_b with
phases t*_k = k δ, k = 0 … n_b − 1, measured from a reference time t_ref (default: the first snapshot).
Instead of averaging velocities (eq. 3.11 literally), the mass and momentum densities are averaged over
the N periods at each phase and divided afterwards,

    ⟨ρ̄⟩(r; t*_k) = Σ_i w_ik ρ̄(r; t_i) / Σ_i w_ik,   ⟨p̄⟩ likewise,   ⟨v̄⟩ = ⟨p̄⟩ / ⟨ρ̄⟩   (masked where ⟨ρ̄⟩ < ρ_min),

which is the mass-weighted form of eq. 3.11: it conserves mass and momentum (like eq. 3.8) and never
divides by an instantaneous near-zero density. It reduces to eq. 3.11 when ρ̄ does not vary between
periods.

Rule for output times that are not on the phase grid (``rule``):
- ``"linear"`` (default): a snapshot at fractional phase index φ_i = ((t_i − t_ref) mod T_S)/δ contributes
  to the two neighbouring bins k = ⌊φ_i⌋ and k + 1 (mod n_b) with weights 1 − (φ_i − k) and φ_i − k
  (the tent / cloud-in-cell rule; a snapshot on a bin gets weight 1 there). For a field smooth in t*
  this is second-order accurate in δ and never leaves a bin empty when the sampling step ≤ δ.
- ``"nearest"``: weight 1 to the nearest bin (first order in δ; on-grid data give identical results).

The number of bins defaults to round(T_S/Δt) from the snapshot spacing Δt (125 for the thesis' 0.01 s
and 1.25 s; the thesis quotes T_S/Δt − 1 = 124 — pass ``n_bins=124`` to reproduce that count).
An empty bin is an error naming the bin, never a NaN.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .fields import velocity_from_densities

__all__ = ["PhaseAveraged", "PhaseError", "phase_average", "phase_weights", "bins_from_spacing", "RULES"]

RULES = ("linear", "nearest")


class PhaseError(ValueError):
    """Bad period, too short a record, empty phase bin."""


@dataclass
class PhaseAveraged:
    """Phase-averaged fields; arrays indexed [k (phase), y, x(, component)]."""

    phase_times: np.ndarray      # (n_b,) s, t*_k = k T_S / n_b
    period: float                # T_S, s
    t_ref: float                 # s, time of phase 0
    n_periods: int               # N
    bin_weight: np.ndarray       # (n_b,) Σ_i w_ik (snapshots per bin)
    mass_density: np.ndarray     # (n_b, ny, nx) kg/m³
    momentum_density: np.ndarray  # (n_b, ny, nx, 3) kg/(m² s)
    velocity: np.ndarray         # (n_b, ny, nx, 3) m/s, 0 where masked
    mask: np.ndarray             # (n_b, ny, nx) bool, True = valid
    extra: dict                  # name -> (n_b, ...) phase-averaged extra fields (volume_fraction, count)


def bins_from_spacing(times, period: float) -> int:
    """round(T_S / Δt) with Δt the median snapshot spacing."""
    t = np.asarray(times, float)
    if t.size < 2:
        raise PhaseError("need at least 2 snapshots to infer the number of phase bins")
    dt = float(np.median(np.diff(t)))
    if not dt > 0:
        raise PhaseError(f"snapshot times must increase (median spacing {dt!r} s)")
    return max(1, int(round(period / dt)))


def phase_weights(times, period: float, n_bins: int, t_ref: float, rule: str = "linear"):
    """Sparse weights: (bin index (n, 2), weight (n, 2)) of every snapshot, per the module's rule."""
    if rule not in RULES:
        raise PhaseError(f"rule={rule!r} is unknown; allowed: {', '.join(RULES)}")
    t = np.asarray(times, float)
    ph = np.mod(t - t_ref, period) / (period / n_bins)
    near = np.rint(ph)
    ph = np.where(np.abs(ph - near) < 1e-9, near, ph)  # snap round-off onto the bin
    k = np.floor(ph).astype(np.int64)
    a = ph - k
    if rule == "nearest":
        k = np.where(a >= 0.5, k + 1, k)
        a = np.zeros_like(a)
    idx = np.stack([k % n_bins, (k + 1) % n_bins], axis=1)
    w = np.stack([1.0 - a, a], axis=1)
    return idx, w


def phase_average(times, mass_density, momentum_density, *, period: float, threshold: float,
                  n_bins: int | None = None, n_periods: int | None = None, t_ref: float | None = None,
                  rule: str = "linear", extra: dict | None = None, t_start: float | None = None) -> PhaseAveraged:
    """Phase-average per-snapshot densities (leading axis = snapshot) over N periods; see module docstring.

    ``period`` T_S in s; ``threshold`` ρ_min in kg/m³ for the velocity mask; ``t_ref`` the phase origin;
    ``n_periods`` N uses the snapshots in [t_start, t_start + N T_S) (``t_start`` default ``t_ref``; the phase of
    a snapshot is always measured from ``t_ref``) and requires the record to cover them (default: all complete
    periods of the record); ``extra``: further per-snapshot arrays averaged with the same weights.
    """
    t = np.asarray(times, float)
    rho = np.asarray(mass_density, float)
    p = np.asarray(momentum_density, float)
    if not (isinstance(period, (int, float)) and math.isfinite(period) and period > 0):
        raise PhaseError(f"period={period!r} must be a finite positive time in s")
    if t.ndim != 1 or t.size == 0 or rho.shape[0] != t.size or p.shape[0] != t.size:
        raise PhaseError(f"times {t.shape}, mass_density {rho.shape}, momentum_density {p.shape}: "
                         f"leading axes must match")
    if n_bins is None:
        n_bins = bins_from_spacing(t, period)
    if not (isinstance(n_bins, (int, np.integer)) and n_bins >= 1):
        raise PhaseError(f"n_bins={n_bins!r} must be an integer ≥ 1")
    t_ref = float(t[0]) if t_ref is None else float(t_ref)
    t0 = t_ref if t_start is None else float(t_start)
    dt = float(np.median(np.diff(t))) if t.size > 1 else period / n_bins
    span = t[-1] - t0 + dt
    if n_periods is None:
        n_periods = int(math.floor(span / period + 1e-9))
        if n_periods < 1:
            raise PhaseError(f"the record covers {span:.6g} s from t_start={t0:.6g} s, less than one "
                             f"period T_S = {period:.6g} s")
    elif not (isinstance(n_periods, (int, np.integer)) and n_periods >= 1):
        raise PhaseError(f"n_periods={n_periods!r} must be an integer ≥ 1")
    elif span < n_periods * period - 1e-9 * period:
        raise PhaseError(f"n_periods={n_periods} needs {n_periods * period:.6g} s of data from t_start="
                         f"{t0:.6g} s, the record covers {span:.6g} s")
    t_end = t0 + n_periods * period
    sel = np.flatnonzero((t >= t0 - 1e-9 * period) & (t < t_end - 1e-9 * period))
    idx, w = phase_weights(t[sel], period, n_bins, t_ref, rule)
    W = np.zeros(n_bins)
    np.add.at(W, idx.ravel(), w.ravel())
    empty = np.flatnonzero(W <= 0.0)
    if empty.size:
        raise PhaseError(f"phase bin(s) {empty[:10].tolist()} of {n_bins} received no snapshot "
                         f"(snapshot spacing {dt:.6g} s, bin width {period / n_bins:.6g} s): use fewer bins")

    def avg(a):
        a = np.asarray(a, float)[sel]
        out = np.zeros((n_bins,) + a.shape[1:])
        for c in range(2):
            np.add.at(out, idx[:, c], w[:, c].reshape((-1,) + (1,) * (a.ndim - 1)) * a)
        return out / W.reshape((-1,) + (1,) * (a.ndim - 1))

    rho_m, p_m = avg(rho), avg(p)
    vel, mask = velocity_from_densities(rho_m, p_m, threshold)
    ex = {k: avg(v) for k, v in (extra or {}).items()}
    return PhaseAveraged(np.arange(n_bins) * (period / n_bins), float(period), t_ref, int(n_periods), W,
                         rho_m, p_m, vel, mask, ex)
