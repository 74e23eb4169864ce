"""The measurements of thesis 2.2 as pure functions and meters fed with particle arrays: throughput across
periodic planes, levels h_L and h_R, window means, mean velocities (definitions in the package docstring)."""
from __future__ import annotations

import math

import numpy as np

from .geometry import ConveyorGeometry
from .settings import ConveyorError

__all__ = ["Unwrapper", "plane_crossings", "ThroughputMeter", "slice_levels", "WindowMean", "LevelMeter",
           "velocity_means"]


class Unwrapper:
    """Unwrapped axial positions of particles in a box periodic along z with length L (m): between two samples a
    particle moves by the minimum image of its wrapped displacement (valid while |Δz| < L/2 between samples)."""

    def __init__(self, L: float):
        if not L > 0:
            raise ConveyorError(f"L = {L!r}: the periodic length must be > 0 m")
        self.L = float(L)
        self.ids = None
        self.z_wrapped = None
        self.z = None

    def update(self, ids, z):
        """Feed the wrapped z (n,) of particles ``ids`` (n,); returns (previous unwrapped z, new unwrapped z) in
        the order of ``ids`` (previous is None at the first call). The set of ids must not change."""
        ids = np.asarray(ids, np.int64)
        z = np.asarray(z, float)
        order = np.argsort(ids, kind="stable")
        ids_s, z_s = ids[order], z[order]
        if self.ids is None:
            self.ids, self.z_wrapped, self.z = ids_s, z_s.copy(), z_s.copy()
            prev = None
        else:
            if len(ids_s) != len(self.ids) or np.any(ids_s != self.ids):
                raise ConveyorError("Unwrapper.update: the particle ids changed between samples (the periodic "
                                    "conveyor has no insertion or removal while it is measured)")
            d = z_s - self.z_wrapped
            d -= self.L * np.round(d / self.L)
            prev = self.z.copy()
            self.z = self.z + d
            self.z_wrapped = z_s.copy()
        inv = np.empty_like(order)
        inv[order] = np.arange(len(order))
        return (None if prev is None else prev[inv]), self.z[inv]


def plane_crossings(z_prev, z_now, plane_z, L):
    """Net signed number of crossings (n, n_planes) of the periodic planes z_j + kL by centres moving from the
    unwrapped z_prev to z_now (positive along +z)."""
    zp = np.asarray(plane_z, float)[None, :]
    a = np.floor((np.asarray(z_now, float)[:, None] - zp) / L)
    b = np.floor((np.asarray(z_prev, float)[:, None] - zp) / L)
    return (a - b).astype(np.int64)


class ThroughputMeter:
    """Signed volume throughput (m^3/s) across axial planes of a periodic box, sampled at arbitrary times."""

    def __init__(self, plane_z, L):
        self.plane_z = np.asarray(plane_z, float)
        self.L = float(L)
        self.unwrap = Unwrapper(L)
        self.t_last = None
        self.times = []          # end time of each interval
        self.rates = []          # (n_planes,) m^3/s per interval
        self.flux = []           # Σ V_i Δz_i / (L Δt) per interval (m^3/s)
        self.dts = []            # interval lengths (s)

    def sample(self, t, ids, z, radius):
        prev, now = self.unwrap.update(ids, z)
        if prev is not None:
            dt = t - self.t_last
            if not dt > 0:
                raise ConveyorError(f"ThroughputMeter.sample: time {t!r} does not advance past {self.t_last!r}")
            vol = 4.0 / 3.0 * math.pi * np.asarray(radius, float) ** 3
            n = plane_crossings(prev, now, self.plane_z, self.L)
            self.rates.append((n * vol[:, None]).sum(0) / dt)
            self.flux.append(float(np.sum(vol * (now - prev)) / (self.L * dt)))
            self.times.append(t)
            self.dts.append(dt)
        self.t_last = t

    def mean(self) -> float:
        """Mean over planes and time (m^3/s): total crossed volume over total time."""
        if not self.rates:
            raise ConveyorError("ThroughputMeter.mean: fewer than two samples")
        dts = np.asarray(self.dts)
        r = np.asarray(self.rates)
        return float((r.mean(1) * dts).sum() / dts.sum())

    def per_plane(self) -> np.ndarray:
        r = np.asarray(self.rates)
        return r.mean(0)


def slice_levels(position, z0, L, n_slices, lift_side=-1.0):
    """Highest particle centre y (m) in each of ``n_slices`` equal axial slices of [z0, z0 + L), on the lifting
    side (sign(x) = lift_side; the thesis' left, h_L) and on the other side (h_R). Returns (y_L, y_R), each
    (n_slices,), NaN where a slice side holds no particle."""
    p = np.asarray(position, float)
    k = np.floor((p[:, 2] - z0) / L * n_slices).astype(np.int64) % n_slices
    left = (p[:, 0] * lift_side) > 0
    out = []
    for side in (left, ~left):
        y = np.full(n_slices, -np.inf)
        np.maximum.at(y, k[side], p[side, 1])
        y[np.isneginf(y)] = np.nan
        out.append(y)
    return out[0], out[1]


class WindowMean:
    """Averages of a scalar sampled in time over consecutive windows of ``window`` s; the result is the mean of
    the complete window means (thesis: averaged every 0.5 s) and their standard deviation."""

    def __init__(self, window: float, t_start: float):
        self.window = float(window)
        self.t_start = float(t_start)
        self._acc = {}

    def add(self, t, value):
        if not np.isfinite(value):
            return
        k = int(math.floor((t - self.t_start) / self.window - 1e-9))
        s = self._acc.setdefault(k, [0.0, 0])
        s[0] += float(value)
        s[1] += 1

    def windows(self) -> np.ndarray:
        return np.array([s / n for k, (s, n) in sorted(self._acc.items()) if n > 0])

    def result(self) -> tuple[float, float]:
        w = self.windows()
        if w.size == 0:
            return math.nan, math.nan
        return float(w.mean()), float(w.std(ddof=1)) if w.size > 1 else 0.0


class LevelMeter:
    """h_L, h_R: slice maxima averaged over the slices, window-averaged in time, as y/R_C (thesis 2.2)."""

    def __init__(self, g: ConveyorGeometry, n_slices: int, window: float, t_start: float):
        self.g = g
        self.n_slices = int(n_slices)
        self.left = WindowMean(window, t_start)
        self.right = WindowMean(window, t_start)

    def sample(self, t, position):
        yl, yr = slice_levels(position, self.g.z0, self.g.L, self.n_slices, self.g.lift_side)
        if np.any(np.isfinite(yl)):
            self.left.add(t, np.nanmean(yl) / self.g.R_C)
        if np.any(np.isfinite(yr)):
            self.right.add(t, np.nanmean(yr) / self.g.R_C)

    def result(self):
        hl, sl = self.left.result()
        hr, sr = self.right.result()
        return dict(h_L=hl, h_R=hr, h_L_std=sl, h_R_std=sr)


def velocity_means(velocity):
    """(v̄_z, v̄_r) (m/s): particle means of the axial component and of ||(v_x, v_y)|| (thesis 2.3)."""
    v = np.asarray(velocity, float)
    if len(v) == 0:
        return math.nan, math.nan
    return float(v[:, 2].mean()), float(np.hypot(v[:, 0], v[:, 1]).mean())
