"""Where the CG stage reads its particles: a particles.h5 (series ``plane`` at every output step, ``full`` at a
coarse interval) or in-memory frames (LIGGGHTS dumps), and for frames the throughput V̇(z; t) (m³/s) counted from
plane crossings, the throughput.h5 definition."""
from __future__ import annotations

import math

import numpy as np

from .inputs import particles_series
from .settings import SettingsError

__all__ = ["H5Source", "FramesSource", "crossing_throughput"]


class H5Source:
    """Particle series of an open particles.h5: ``plane`` (every output step) and ``full`` (coarse)."""

    def __init__(self, pf):
        self._pf, self._series = pf, particles_series
        self.plane_name = "plane" if "plane" in pf.groups else "full"
        self.full_name = "full" if "full" in pf.groups else self.plane_name
        self.plane_times = pf.groups[self.plane_name].times
        self.full_times = pf.groups[self.full_name].times

    def plane(self, t0, t1):
        return self._series(self._pf, self.plane_name, t0, t1)

    def full(self, t0, t1):
        return self._series(self._pf, self.full_name, t0, t1)

    def plane_snapshot(self, i):
        return self._pf.groups[self.plane_name].snapshot(i)


class FramesSource:
    """An in-memory list of (t, columns) frames (LIGGGHTS dumps): every frame serves both series."""

    def __init__(self, frames):
        self.frames = list(frames)
        if not self.frames:
            raise SettingsError("no particle frames to coarse-grain")
        self.plane_name = self.full_name = "frames"
        self.plane_times = self.full_times = np.array([t for t, _ in self.frames])

    def plane(self, t0, t1):
        return ((t, c) for t, c in self.frames if t0 <= t <= t1)

    full = plane

    def plane_snapshot(self, i):
        return self.frames[i][1]


def crossing_throughput(frames, planes_z, max_jump: float | None = None) -> dict:
    """V̇(z;t) (m³/s) from consecutive frames: the signed volume of particles (matched by ``ids``) whose z passed
    a plane (z_prev < z_p ≤ z_next counts +, the reverse −) during the interval, divided by its length; the
    throughput.h5 definition, for inputs (LIGGGHTS dumps) that come without one. Particles whose z changed by more
    than ``max_jump`` (m) between frames were wrapped by a periodic boundary or reinserted and are not counted."""
    zp = np.asarray(planes_z, float)
    T, Q = [], []
    prev = None
    for t, c in frames:
        if "ids" not in c:
            raise SettingsError("frames need an 'id' column to count plane crossings")
        cur = (float(t), np.asarray(c["ids"]), np.asarray(c["position"], float)[:, 2],
               4.0 / 3.0 * math.pi * np.asarray(c["radius"], float) ** 3)
        if prev is not None:
            _, ia, ib = np.intersect1d(prev[1], cur[1], return_indices=True)
            za, zb, vol = prev[2][ia], cur[2][ib], cur[3][ib]
            if max_jump is not None:
                ok = np.abs(zb - za) <= max_jump
                za, zb, vol = za[ok], zb[ok], vol[ok]
            up = (za[:, None] < zp) & (zb[:, None] >= zp)
            down = (za[:, None] >= zp) & (zb[:, None] < zp)
            Q.append(((up.astype(float) - down) * vol[:, None]).sum(axis=0) / (cur[0] - prev[0]))
            T.append(cur[0])
        prev = cur
    if not T:
        raise SettingsError("need at least 2 frames to count plane crossings")
    return {"times": np.asarray(T), "plane_z": zp, "volume_rate": np.asarray(Q)}
