"""Harmonic phase average at the known screw frequency, with block-jackknife confidence intervals.

The phase average of eq. 3.11 puts each snapshot into one of n_b phase bins, so a bin holds N snapshots
(N = gathering periods) and its noise is that of N samples. A T_S-periodic field is instead fitted, by least
squares over every snapshot i of the window, with a mean and the first K harmonics of ω_S = 2π/T_S:

    f(r; t) = a_0(r) + Σ_{k=1..K} [a_k(r) cos(k ω_S τ) + b_k(r) sin(k ω_S τ)]  (+ c(r) (τ − τ̄)),   τ = t − t_ref,

or, per harmonic, A_k cos(k ω_S τ − φ_k) with amplitude A_k = √(a_k² + b_k²) and phase φ_k = atan2(b_k, a_k)
(rad; the k-th harmonic peaks at τ = φ_k/(k ω_S) mod T_S/k). The optional linear trend c absorbs a slow drift
of the window; it is zero at the window's mid-time τ̄, where the periodic part is evaluated. The fit uses all
the snapshots, so a coefficient carries the noise of all of them (variance ≈ 2σ²τ_int/n against σ²τ_int N/n for
a bin), and it is defined at any time, so a consumer sampling it at its own phases aliases nothing.

Units: those of the fitted field (kg/m³, kg/(m² s), m/s, …); phases in rad; ω_S in rad/s.

**Uncertainty.** Successive snapshots are correlated (a particle takes several output steps to cross a
kernel), so the ordinary least-squares variance is too small. The covariance of the coefficients is the
delete-one-block jackknife over B contiguous blocks of the window (``blocks_per_period`` per screw period, each
much longer than the correlation time):

    C = (B − 1)/B · Σ_j (β_(−j) − β̄_(·)) (β_(−j) − β̄_(·))ᵀ,

where β_(−j) is the fit without block j. It respects any short-range autocorrelation without a model of it,
and carries ν = B − 1 degrees of freedom, so intervals use Student's t_ν and the test of the first harmonic
uses Hotelling's T² = dᵀ C_d⁻¹ d, d = (a_1, b_1), with (ν − 1) T² / (2ν) ~ F(2, ν − 1) under "no screw signal".
The test's p-value is the probability of a first harmonic at least that strong from noise alone; the signal is
"resolved" at confidence 1 − α where p < α.

A window shorter than two screw periods, or an order K at or above the Nyquist limit T_S/(2 Δt) of the
snapshot spacing Δt, is refused (:class:`HarmonicError`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import stats

__all__ = ["HarmonicError", "HarmonicFit", "harmonic_fit", "design_matrix", "nyquist_order", "cross_validate_order",
           "linearised_velocity", "benjamini_hochberg", "jackknife_stderr", "group_replicates", "MIN_PERIODS"]

#: shortest window the fit accepts, in screw periods
MIN_PERIODS = 2.0


class HarmonicError(ValueError):
    """Bad order, too short a window, too few snapshots."""


def nyquist_order(period: float, spacing: float) -> int:
    """The largest order K whose K-th harmonic lies below the Nyquist frequency 1/(2Δt): K < T_S/(2Δt)."""
    return max(0, int(math.ceil(period / (2.0 * spacing))) - 1)


def design_matrix(times, omega: float, order: int, t_ref: float = 0.0, t_mid: float | None = None):
    """Columns [1, cos ωτ, sin ωτ, …, cos Kωτ, sin Kωτ(, τ − τ̄)] at τ = t − t_ref; the trend column when
    ``t_mid`` (s) is given."""
    tau = np.asarray(times, float) - t_ref
    cols = [np.ones_like(tau)]
    for k in range(1, order + 1):
        cols += [np.cos(k * omega * tau), np.sin(k * omega * tau)]
    if t_mid is not None:
        cols.append(tau - (t_mid - t_ref))
    return np.stack(cols, axis=1)


@dataclass
class HarmonicFit:
    """Coefficients β = [a_0, a_1, b_1, …, a_K, b_K(, c)] of every series, with their jackknife covariance.

    ``coef`` (p, *shape); ``cov`` (p, p, *shape); ``shape`` the field shape (e.g. (ny, nx) or (ny, nx, 3)).
    """

    omega: float          # rad/s
    t_ref: float          # s, τ = t − t_ref
    order: int            # K
    t_mid: float | None   # s, mid-time of the window (trend term), None without trend
    coef: np.ndarray
    cov: np.ndarray
    n_blocks: int         # B, jackknife blocks (ν = B − 1)
    n_samples: int        # snapshots fitted
    replicates: np.ndarray | None = None   # (B, p, *shape) delete-one-block fits

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega

    @property
    def dof(self) -> int:
        return self.n_blocks - 1

    def stderr(self) -> np.ndarray:
        """Standard error of every coefficient, shape of ``coef``."""
        p = self.coef.shape[0]
        return np.sqrt(np.maximum(np.stack([self.cov[i, i] for i in range(p)]), 0.0))

    def periodic_coef(self) -> np.ndarray:
        """The 1 + 2K coefficients of the periodic part (the trend dropped: it is zero at the window's middle)."""
        return self.coef[: 1 + 2 * self.order]

    def evaluate(self, times) -> np.ndarray:
        """The periodic part at ``times`` (s): shape (n_t, *shape) (or *shape for a scalar time)."""
        t = np.asarray(times, float)
        X = design_matrix(np.atleast_1d(t), self.omega, self.order, self.t_ref)
        out = np.tensordot(X, self.periodic_coef(), axes=(1, 0))
        return out[0] if t.ndim == 0 else out

    def amplitude(self, k: int = 1) -> np.ndarray:
        """A_k = √(a_k² + b_k²), unit of the field."""
        return np.hypot(self.coef[2 * k - 1], self.coef[2 * k])

    def phase(self, k: int = 1) -> np.ndarray:
        """φ_k = atan2(b_k, a_k) in (−π, π] rad: the k-th harmonic is A_k cos(k ω τ − φ_k)."""
        return np.arctan2(self.coef[2 * k], self.coef[2 * k - 1])

    def interval(self, level: float = 0.95) -> np.ndarray:
        """Half-width of the two-sided Student-t interval of every coefficient at ``level``."""
        return stats.t.ppf(0.5 + 0.5 * level, self.dof) * self.stderr()

    def p_value(self, k: int = 1) -> np.ndarray:
        """Hotelling test of "no k-th harmonic": the probability of a harmonic at least as strong from noise."""
        i, j = 2 * k - 1, 2 * k
        a, b = self.coef[i], self.coef[j]
        caa, cbb, cab = self.cov[i, i], self.cov[j, j], self.cov[i, j]
        det = caa * cbb - cab * cab
        with np.errstate(divide="ignore", invalid="ignore"):
            t2 = (cbb * a * a - 2.0 * cab * a * b + caa * b * b) / det
        nu = self.dof
        f = (nu - 1.0) / (2.0 * nu) * t2
        p = stats.f.sf(f, 2, nu - 1)
        # a series without any variation (empty node) has det = 0: nothing resolved
        return np.where(np.isfinite(p) & (det > 0), p, 1.0)

    def amplitude_interval(self, k: int = 1, level: float = 0.95) -> np.ndarray:
        """Half-width of an interval of A_k from the delta method (the projection of C on the phase direction)."""
        i, j = 2 * k - 1, 2 * k
        a, b = self.coef[i], self.coef[j]
        A = np.hypot(a, b)
        with np.errstate(divide="ignore", invalid="ignore"):
            var = (a * a * self.cov[i, i] + 2 * a * b * self.cov[i, j] + b * b * self.cov[j, j]) / (A * A)
        var = np.where(A > 0, var, 0.5 * (self.cov[i, i] + self.cov[j, j]))
        return stats.t.ppf(0.5 + 0.5 * level, self.dof) * np.sqrt(np.maximum(var, 0.0))

    def phase_interval(self, k: int = 1, level: float = 0.95) -> np.ndarray:
        """Half-width (rad) of an interval of φ_k from the delta method (π where A_k is not resolved)."""
        i, j = 2 * k - 1, 2 * k
        a, b = self.coef[i], self.coef[j]
        A2 = a * a + b * b
        with np.errstate(divide="ignore", invalid="ignore"):
            var = (b * b * self.cov[i, i] - 2 * a * b * self.cov[i, j] + a * a * self.cov[j, j]) / (A2 * A2)
        hw = stats.t.ppf(0.5 + 0.5 * level, self.dof) * np.sqrt(np.maximum(var, 0.0))
        return np.where((A2 > 0) & np.isfinite(hw), np.minimum(hw, math.pi), math.pi)


def _blocks(t, period: float, blocks_per_period: int) -> np.ndarray:
    """Block index of every sample: contiguous blocks of T_S/blocks_per_period from the first sample."""
    L = period / blocks_per_period
    dt = float(np.median(np.diff(t))) if t.size > 1 else 0.0
    idx = np.floor((t - t[0] + 0.5 * dt) / L + 1e-9).astype(np.int64)
    n = int(round((t[-1] - t[0] + dt) / L))
    return np.minimum(idx, max(n, 1) - 1)


def harmonic_fit(times, values, *, omega: float, order: int, t_ref: float = 0.0, trend: bool = False,
                 blocks_per_period: int = 4, min_periods: float = MIN_PERIODS) -> HarmonicFit:
    """Fit every series of ``values`` (n, *shape), sampled at ``times`` (n,) s, per the module docstring."""
    t = np.asarray(times, float)
    y = np.asarray(values, float)
    if not (math.isfinite(omega) and omega > 0):
        raise HarmonicError(f"omega={omega!r} must be a finite positive angular frequency in rad/s")
    if not (isinstance(order, (int, np.integer)) and order >= 1):
        raise HarmonicError(f"order K={order!r} must be an integer >= 1")
    if t.ndim != 1 or y.shape[:1] != t.shape:
        raise HarmonicError(f"times {t.shape} and values {y.shape}: leading axes must match")
    if t.size < 2 or np.any(np.diff(t) <= 0):
        raise HarmonicError("need at least 2 snapshots at increasing times")
    if not np.all(np.isfinite(y)):
        raise HarmonicError("values contain NaN/inf")
    period = 2.0 * math.pi / omega
    dt = float(np.median(np.diff(t)))
    span = t[-1] - t[0] + dt
    if span < min_periods * period * (1 - 1e-9):
        raise HarmonicError(f"the window covers {span:.6g} s = {span / period:.3g} screw periods; the harmonic fit "
                            f"needs at least {min_periods:g} periods (T_S = {period:.6g} s)")
    kmax = nyquist_order(period, dt)
    if order > kmax:
        raise HarmonicError(f"order K = {order} is above the Nyquist limit of the snapshot spacing "
                            f"{dt:.6g} s: K must be <= {kmax} (< T_S/(2 dt) = {period / (2 * dt):.4g})")
    shape = y.shape[1:]
    Y = y.reshape(t.size, -1)
    t_mid = 0.5 * (t[0] + t[-1]) if trend else None
    X = design_matrix(t, omega, order, t_ref, t_mid)
    p = X.shape[1]
    blk = _blocks(t, period, blocks_per_period)
    B = int(blk.max()) + 1
    if B < 3 or t.size < 2 * p:
        raise HarmonicError(f"{t.size} snapshots in {B} blocks cannot fit {p} coefficients with an error estimate")

    def solve(rows):
        Xr = X[rows]
        G = Xr.T @ Xr
        return np.linalg.solve(G, Xr.T @ Y[rows])

    beta = solve(slice(None))
    reps = np.stack([solve(blk != j) for j in range(B)])      # (B, p, S)
    d = reps - reps.mean(axis=0)
    cov = (B - 1) / B * np.einsum("jas,jbs->abs", d, d)
    return HarmonicFit(float(omega), float(t_ref), int(order), t_mid, beta.reshape((p,) + shape),
                       cov.reshape((p, p) + shape), B, int(t.size), reps.reshape((B, p) + shape))


def group_replicates(times, values, *, omega: float, order: int, t_ref: float = 0.0, groups: int = 4,
                     trend: bool = False) -> np.ndarray:
    """Delete-a-group jackknife fits: the window cut into ``groups`` contiguous parts of equal length, the fit
    repeated without each part in turn. Returns the periodic coefficients (G, 2K + 1, *shape). A quantity θ
    computed from each (e.g. an FEM run on that inlet) has the jackknife variance (G − 1)/G Σ_g (θ_g − θ̄)², with
    G − 1 degrees of freedom: the way to carry the DEM sampling noise through a model too costly to run B times."""
    t = np.asarray(times, float)
    y = np.asarray(values, float)
    Y = y.reshape(t.size, -1)
    if not (isinstance(groups, (int, np.integer)) and 2 <= groups <= t.size // 4):
        raise HarmonicError(f"groups={groups!r} must be an integer between 2 and n/4 = {t.size // 4}")
    t_mid = 0.5 * (t[0] + t[-1]) if trend else None
    X = design_matrix(t, omega, order, t_ref, t_mid)
    dt = float(np.median(np.diff(t)))
    g = np.minimum(np.floor((t - t[0] + 0.5 * dt) / ((t[-1] - t[0] + dt) / groups)).astype(int), groups - 1)
    out = []
    for j in range(groups):
        m = g != j
        out.append(np.linalg.lstsq(X[m], Y[m], rcond=None)[0][: 1 + 2 * order])
    return np.stack(out).reshape((groups, 1 + 2 * order) + y.shape[1:])


def jackknife_stderr(full, replicates, wrap: bool = False) -> np.ndarray:
    """Jackknife standard error of a derived quantity θ: √((B − 1)/B Σ (θ_(−j) − θ̄)²) from its value on the full
    fit and on the B delete-one-block fits (leading axis); ``wrap``: θ is an angle (differences taken mod 2π)."""
    rep = np.asarray(replicates, float)
    d = rep - np.asarray(full, float)
    if wrap:
        d = np.angle(np.exp(1j * d))
    d = d - d.mean(axis=0)
    B = rep.shape[0]
    return np.sqrt((B - 1) / B * np.sum(d * d, axis=0))


def linearised_velocity(times, mass_density, momentum_density, mean_density, mean_momentum, threshold: float):
    """Per-snapshot series whose harmonic fit is the first-order velocity harmonics, v ≈ v_0 + (p' − v_0 ρ')/ρ_0:

    g_i = v_0 + (p_i − v_0 ρ_i)/ρ_0 with v_0 = p_0/ρ_0 from the mean fit (ρ_0 = ``mean_density``, p_0 =
    ``mean_momentum``); its mean is v_0 and its harmonics those of p/ρ to first order in the fluctuations.
    Nodes with ρ_0 below ``threshold`` (kg/m³) get g = 0 (no velocity there). Returns (g (n, ny, nx, 3), valid)."""
    rho0 = np.asarray(mean_density, float)
    valid = rho0 >= threshold
    safe = np.where(valid, rho0, 1.0)
    v0 = np.asarray(mean_momentum, float) / safe[..., None]
    rho = np.asarray(mass_density, float)
    pm = np.asarray(momentum_density, float)
    g = v0 + (pm - v0 * rho[..., None]) / safe[..., None]
    return np.where(valid[None, ..., None], g, 0.0), valid


def cross_validate_order(times, values, *, omega: float, orders=(1, 2, 3, 4), t_ref: float = 0.0) -> dict:
    """Leave-one-period-out prediction error of the fit for each order K (0 = the mean alone), pooled over the
    series of ``values``: mean over held-out periods of Σ (y − ŷ)², relative to K = 0's. Returns
    {"orders": [...], "relative_error": [...], "best": K}. Needs at least 2 whole periods."""
    t = np.asarray(times, float)
    Y = np.asarray(values, float).reshape(t.size, -1)
    period = 2.0 * math.pi / omega
    dt = float(np.median(np.diff(t)))
    per = np.floor((t - t[0] + 0.5 * dt) / period + 1e-9).astype(int)
    n_per = int(per.max()) + 1
    if n_per < 2:
        raise HarmonicError("cross-validation needs at least 2 periods")
    ks = [0] + [int(k) for k in orders if k <= nyquist_order(period, dt)]
    err = []
    for K in ks:
        X = design_matrix(t, omega, K, t_ref)
        e = 0.0
        for j in range(n_per):
            tr, te = per != j, per == j
            beta = np.linalg.lstsq(X[tr], Y[tr], rcond=None)[0]
            e += float(np.sum((Y[te] - X[te] @ beta) ** 2))
        err.append(e / n_per)
    rel = [e / err[0] if err[0] > 0 else float("nan") for e in err]
    best = ks[int(np.nanargmin(rel))]
    return {"orders": ks, "relative_error": rel, "best": int(best)}


def benjamini_hochberg(p_values, alpha: float, valid=None) -> np.ndarray:
    """Benjamini–Hochberg: True where a p-value is significant with the false-discovery rate ≤ ``alpha`` over
    the ``valid`` entries (the expected share of false "resolved" nodes among those reported is at most α)."""
    p = np.asarray(p_values, float)
    m = np.ones(p.shape, bool) if valid is None else np.asarray(valid, bool)
    out = np.zeros(p.shape, bool)
    pv = p[m]
    n = pv.size
    if n == 0:
        return out
    order = np.argsort(pv)
    ok = pv[order] <= alpha * np.arange(1, n + 1) / n
    if ok.any():
        kmax = int(np.flatnonzero(ok)[-1])
        sig = np.zeros(n, bool)
        sig[order[: kmax + 1]] = True
        out[m] = sig
    return out
