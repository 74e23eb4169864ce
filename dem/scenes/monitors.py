"""Monitors of a feeder run: signed volume throughput across planes, the steady-state criterion (eq. 3.9), overlaps.

Volume throughput (thesis 3.3): V̇(z; t) is the volume of the particles whose centre crosses the plane z (normal
+z, the flow direction) between two output times t − Δt and t, divided by Δt (m³/s), signed (a backward crossing
counts negative). :class:`CrossingCounter` keeps, for every particle id, the index k of the slab between planes its
centre was in at the last sample (k = number of planes with z_plane <= z). The net signed number of crossings of
plane j by one particle between two samples is [k_now > j] − [k_prev > j], whatever happened in between (crossings
back and forth cancel), so sampling at the output interval is exact, not an approximation: a per-step count would
give the same net volume. Particles that enter or leave between samples are exact too when the scene reports them:
:meth:`insert` records the slab of a new particle at its insertion point, :meth:`remove` counts the crossings from the
last sample to the particle's last position before removal.

Steady state (:class:`SteadyStateDetector`): the per-Δt series is dominated by the discreteness of the crossings
(a few particles per Δt), so the criterion is applied to the throughput averaged over one screw period,
V̇_T(z; t) = mean of V̇ over (t − T_S, t]. The steady estimate is V̇_steady(z) = mean of V̇ over the trailing window
(t − W, t], W = ``window_periods`` T_S, and Σ(V̇(z; t')) = |V̇_T(z; t') − V̇_steady(z)| / V̇_steady(z) (eq. 3.9).
The system is steady at t when Σ < threshold at every plane and every sample t' of the window, with V̇_steady > 0.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["CrossingCounter", "SteadyStateDetector", "Series", "sigma_series", "period_mean"]


class CrossingCounter:
    """Signed volume crossings of the planes ``plane_z`` (m, increasing) by particle centres; see module doc."""

    def __init__(self, plane_z):
        self.plane_z = np.asarray(plane_z, float)
        if np.any(np.diff(self.plane_z) <= 0):
            raise ValueError(f"plane_z = {self.plane_z.tolist()}: must be strictly increasing")
        self.np = len(self.plane_z)
        self._slab = np.full(1024, -1, np.int64)       # by id; -1 = unknown / gone
        self._vol = np.zeros(1024)
        self.pending = np.zeros(self.np)                # m³ crossed since the last sample (signed)
        self.total = np.zeros(self.np)                  # m³ crossed since the start (signed)

    def _grow(self, max_id):
        if max_id >= len(self._slab):
            n = max(2 * len(self._slab), max_id + 1)
            s = np.full(n, -1, np.int64)
            s[:len(self._slab)] = self._slab
            v = np.zeros(n)
            v[:len(self._vol)] = self._vol
            self._slab, self._vol = s, v

    def slab(self, z) -> np.ndarray:
        return np.searchsorted(self.plane_z, np.asarray(z, float), side="right").astype(np.int64)

    def _count(self, k_prev, k_now, vol):
        # plane j crossed forward when k_prev <= j < k_now, backward when k_now <= j < k_prev
        j = np.arange(self.np)[None, :]
        fwd = (k_prev[:, None] <= j) & (j < k_now[:, None])
        bwd = (k_now[:, None] <= j) & (j < k_prev[:, None])
        return ((fwd.astype(float) - bwd.astype(float)) * vol[:, None]).sum(0)

    def insert(self, ids, z, radius) -> None:
        """New particles (ids, centre z in m, radius in m) appear at z."""
        ids = np.asarray(ids, np.int64)
        if ids.size == 0:
            return
        self._grow(int(ids.max()))
        self._slab[ids] = self.slab(z)
        self._vol[ids] = 4.0 / 3.0 * math.pi * np.asarray(radius, float) ** 3

    def remove(self, ids, z) -> None:
        """Particles ``ids`` leave the system, last seen at centre height ``z`` (m)."""
        ids = np.asarray(ids, np.int64)
        if ids.size == 0:
            return
        k_prev = self._slab[ids]
        if np.any(k_prev < 0):
            raise KeyError(f"CrossingCounter.remove: unknown particle ids {ids[k_prev < 0][:5].tolist()}")
        d = self._count(k_prev, self.slab(z), self._vol[ids])
        self.pending += d
        self._slab[ids] = -1

    def sample(self, ids, z) -> np.ndarray:
        """Signed volume (m³) crossed per plane since the last sample, for the particles present now."""
        ids = np.asarray(ids, np.int64)
        k_prev = self._slab[ids]
        if np.any(k_prev < 0):
            raise KeyError(f"CrossingCounter.sample: particles never inserted: {ids[k_prev < 0][:5].tolist()}")
        k_now = self.slab(z)
        moved = k_now != k_prev
        d = self.pending.copy()
        if moved.any():
            d += self._count(k_prev[moved], k_now[moved], self._vol[ids[moved]])
        self._slab[ids] = k_now
        self.pending[:] = 0.0
        self.total += d
        return d


def period_mean(times, values, period):
    """Trailing mean over (t − period, t] of the samples ``values`` (n, ...) at ``times`` (n,), per sample."""
    times = np.asarray(times, float)
    values = np.asarray(values, float)
    c = np.concatenate([np.zeros((1,) + values.shape[1:]), np.cumsum(values, 0)])
    lo = np.searchsorted(times, times - period + 1e-12 * max(period, 1.0), side="left")
    n = np.arange(1, len(times) + 1) - lo
    return (c[1:] - c[lo]) / n.reshape((-1,) + (1,) * (values.ndim - 1))


def sigma_series(times, rate, period, t_ref):
    """Σ(V̇(z; t)) of eq. 3.9 for every sample, with V̇_steady = mean of ``rate`` over times > t_ref, and V̇ the
    one-period trailing mean (for figures: Σ against time relative to the final steady value)."""
    times = np.asarray(times, float)
    rate = np.asarray(rate, float)
    sel = times > t_ref
    if not sel.any():
        return np.full(rate.shape, np.nan)
    vs = rate[sel].mean(0)
    vt = period_mean(times, rate, period)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.abs(vt - vs) / np.abs(vs)


class SteadyStateDetector:
    """Steady when Σ < ``threshold`` at every plane over the trailing window of ``window`` s (module doc).

    Feed one sample per output time with :meth:`add` (volume rates per plane, m³/s); ``t_start`` is the start of
    the transient (samples before it are ignored).
    """

    def __init__(self, period: float, window: float, threshold: float, t_start: float = 0.0):
        if not (period > 0 and window > 0 and threshold > 0):
            raise ValueError(f"SteadyStateDetector: period = {period!r}, window = {window!r}, threshold = "
                             f"{threshold!r}; all must be > 0")
        self.period, self.window, self.threshold, self.t_start = float(period), float(window), float(threshold), \
            float(t_start)
        self.times: list[float] = []
        self.rates: list[np.ndarray] = []
        self.last_sigma: np.ndarray | None = None

    def add(self, t: float, rate) -> bool:
        """Add the sample at t; return True when the criterion holds at t."""
        if t <= self.t_start:
            return False
        self.times.append(float(t))
        self.rates.append(np.asarray(rate, float).copy())
        return self.steady()

    def steady(self) -> bool:
        if not self.times:
            return False
        T = np.array(self.times)
        t = T[-1]
        if t - self.t_start < self.window + self.period - 1e-9:
            return False
        R = np.array(self.rates)
        vt = period_mean(T, R, self.period)
        win = T > t - self.window + 1e-12
        vs = R[win].mean(0)
        if np.any(vs <= 0):
            self.last_sigma = np.full(R.shape[1], np.inf)
            return False
        sig = np.abs(vt[win] - vs) / vs
        self.last_sigma = sig.max(0)
        return bool(np.all(sig < self.threshold))


@dataclass
class Series:
    """The sampled throughput of a run (throughput.h5): times, per-plane rates, phase codes, extra columns."""

    times: list = field(default_factory=list)
    rate: list = field(default_factory=list)
    phase: list = field(default_factory=list)
    extra: dict = field(default_factory=dict)

    def add(self, t, rate, phase, **kw):
        self.times.append(t)
        self.rate.append(rate)
        self.phase.append(phase)
        for k, v in kw.items():
            self.extra.setdefault(k, []).append(v)
