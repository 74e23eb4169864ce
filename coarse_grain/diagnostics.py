"""Flow diagnostics of the DEM run (thesis 3.3, 3.3.2; figures 3.6, 3.9, 3.10).

- Steady-state criterion, eq. 3.9:  Σ(V̇(z;t)) = |V̇(z;t) − V̇^steady(z)| / |V̇^steady(z)|, with V̇^steady the mean
  of V̇(z;t) (m³/s, from ``throughput.h5``) over a window [t_a, t_b]; optionally V̇ is first smoothed by a
  centred moving average of length ``smooth`` (s), because a per-output-interval count is shot noise.
- Cylindrical components along the axis, eq. 3.12 (axis through (x_a, y_a), r = distance from it):
      v_r = (v_x x + v_y y)/r,    v_φ = s (v_x y − v_y x)/r,
  with s = +1 for a screw turning clockwise seen with the flow coming towards the viewer (the thesis,
  so v_φ > 0 along the screw rotation) and s = −1 for counter-clockwise. Profiles are mass-weighted means
  over the particles of axial slices and over all snapshots: ⟨v⟩(z_b) = Σ m_j v_j / Σ m_j.
- Plane time series (fig. 3.10): mass-weighted mean v(t) of the particles within ±h of each plane z_k.
- Periodicity: dominant period of v_x(t) from the peak of its Hann-windowed, zero-padded FFT (parabolic
  refinement, zero frequency excluded) and the phase difference φ_x − φ_y of v_x, v_y at that frequency,
  wrapped to (−π, π] (−π/2 for a clockwise swirl: v_y leads v_x by a quarter period).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["DiagnosticsError", "throughput_deviation", "cylindrical_profiles", "plane_time_series",
           "dominant_period", "rotation_sign"]


class DiagnosticsError(ValueError):
    """Bad input to a diagnostic (empty window, zero steady throughput, non-uniform sampling)."""


def rotation_sign(rotation: str) -> float:
    """+1 for "clockwise" (seen with the flow coming towards the viewer), −1 for "counterclockwise"."""
    if rotation == "clockwise":
        return 1.0
    if rotation == "counterclockwise":
        return -1.0
    raise DiagnosticsError(f"rotation={rotation!r} is unknown; allowed: clockwise, counterclockwise")


def _moving_average(a, n):
    if n <= 1:
        return a
    k = np.ones(n) / n
    pad = n // 2
    ap = np.pad(a, ((pad, n - 1 - pad), (0, 0)), mode="edge")
    return np.stack([np.convolve(ap[:, j], k, mode="valid") for j in range(a.shape[1])], axis=1)


def throughput_deviation(times, volume_rate, window, smooth: float | None = None, plane_z=None) -> dict:
    """Eq. 3.9 for every plane. ``window`` = (t_a, t_b) in s; returns dict with ``steady`` (n_planes,) m³/s,
    ``deviation`` (n_t, n_planes), ``rate`` (the possibly smoothed V̇), ``window``."""
    t = np.asarray(times, float)
    q = np.asarray(volume_rate, float)
    if q.ndim != 2 or q.shape[0] != t.size:
        raise DiagnosticsError(f"volume_rate shape {q.shape} does not match times {t.shape}")
    if smooth:
        dt = float(np.median(np.diff(t)))
        q = _moving_average(q, max(1, int(round(smooth / dt))))
    ta, tb = map(float, window)
    sel = (t >= ta) & (t <= tb)
    if not sel.any():
        raise DiagnosticsError(f"steady window [{ta:.6g}, {tb:.6g}] s contains no throughput sample "
                               f"(record {t[0]:.6g}…{t[-1]:.6g} s)")
    steady = q[sel].mean(axis=0)
    for j, s in enumerate(steady):
        if not (math.isfinite(s) and s != 0):
            name = f"plane z = {plane_z[j]:.6g} m" if plane_z is not None else f"plane {j}"
            raise DiagnosticsError(f"steady throughput V̇^steady at {name} is {s:.3g} m³/s over the window "
                                   f"[{ta:.6g}, {tb:.6g}] s: eq. 3.9 needs a non-zero mean flow")
    return {"steady": steady, "deviation": np.abs(q - steady) / np.abs(steady), "rate": q, "window": (ta, tb)}


def cylindrical_profiles(snapshots, z_edges, *, axis_xy=(0.0, 0.0), rotation: str = "clockwise",
                         r_min: float = 1e-6) -> dict:
    """Mass-weighted mean v_r, v_φ, v_z (m/s) in the axial slices ``z_edges`` (m) over all snapshots.

    ``snapshots``: iterable of (t, columns) with position, velocity, mass. Particles closer than ``r_min``
    to the axis are skipped (v_r, v_φ undefined there). Slices without particles get mass 0 and velocity 0
    and are reported in ``valid`` (False).
    """
    s = rotation_sign(rotation)
    edges = np.asarray(z_edges, float)
    if edges.ndim != 1 or edges.size < 2 or np.any(np.diff(edges) <= 0):
        raise DiagnosticsError("z_edges must be an increasing 1-D array of at least 2 values (m)")
    nb = edges.size - 1
    M = np.zeros(nb); S = np.zeros((nb, 3)); n_snap = 0
    for _, snap in snapshots:
        pos = np.asarray(snap["position"], float); vel = np.asarray(snap["velocity"], float)
        m = np.asarray(snap["mass"], float)
        x = pos[:, 0] - axis_xy[0]; y = pos[:, 1] - axis_xy[1]
        r = np.hypot(x, y)
        b = np.searchsorted(edges, pos[:, 2], side="right") - 1
        ok = (b >= 0) & (b < nb) & (r >= r_min)
        x, y, r, b, m, vel = x[ok], y[ok], r[ok], b[ok], m[ok], vel[ok]
        vr = (vel[:, 0] * x + vel[:, 1] * y) / r
        vphi = s * (vel[:, 0] * y - vel[:, 1] * x) / r
        M += np.bincount(b, m, nb)
        for c, v in enumerate((vr, vphi, vel[:, 2])):
            S[:, c] += np.bincount(b, m * v, nb)
        n_snap += 1
    if n_snap == 0:
        raise DiagnosticsError("no snapshots for the cylindrical profiles")
    valid = M > 0
    V = np.zeros_like(S)
    V[valid] = S[valid] / M[valid, None]
    return {"z_edges": edges, "z": 0.5 * (edges[1:] + edges[:-1]), "v_r": V[:, 0], "v_phi": V[:, 1],
            "v_z": V[:, 2], "mass": M / n_snap, "valid": valid, "n_snapshots": n_snap, "rotation_sign": s}


def plane_time_series(snapshots, planes_z, half_width: float) -> dict:
    """Mass-weighted mean velocity (n_t, n_planes, 3) m/s of the particles with |z − z_k| ≤ ``half_width``."""
    zk = np.asarray(planes_z, float)
    if not (math.isfinite(half_width) and half_width > 0):
        raise DiagnosticsError(f"half_width={half_width!r} must be a finite positive length in m")
    T, V, M, N = [], [], [], []
    for t, snap in snapshots:
        pos = np.asarray(snap["position"], float); vel = np.asarray(snap["velocity"], float)
        m = np.asarray(snap["mass"], float)
        v = np.zeros((zk.size, 3)); mk = np.zeros(zk.size); nk = np.zeros(zk.size, int)
        for k, z in enumerate(zk):
            sel = np.abs(pos[:, 2] - z) <= half_width
            mk[k] = m[sel].sum(); nk[k] = sel.sum()
            if mk[k] > 0:
                v[k] = (m[sel, None] * vel[sel]).sum(axis=0) / mk[k]
        T.append(float(t)); V.append(v); M.append(mk); N.append(nk)
    if not T:
        raise DiagnosticsError("no snapshots for the plane time series")
    return {"times": np.asarray(T), "planes_z": zk, "velocity": np.asarray(V), "mass": np.asarray(M),
            "count": np.asarray(N), "half_width": float(half_width)}


def dominant_period(times, vx, vy=None, pad: int = 8) -> dict:
    """Dominant period (s) of ``vx`` and, with ``vy``, the phase difference φ_x − φ_y (rad) at that frequency."""
    t = np.asarray(times, float); x = np.asarray(vx, float)
    if t.size < 8 or x.shape != t.shape:
        raise DiagnosticsError(f"need ≥ 8 samples of equal length (times {t.shape}, signal {x.shape})")
    dt = np.diff(t)
    h = float(np.median(dt))
    if not h > 0 or np.max(np.abs(dt - h)) > 1e-3 * h:
        raise DiagnosticsError("dominant_period needs uniformly sampled times")
    if not (np.all(np.isfinite(x)) and (vy is None or np.all(np.isfinite(vy)))):
        raise DiagnosticsError("signal contains NaN/inf")
    n = t.size
    w = np.hanning(n)
    nf = pad * n
    X = np.fft.rfft((x - x.mean()) * w, nf)
    f = np.fft.rfftfreq(nf, h)
    a = np.abs(X)
    a[0] = 0.0
    k = int(np.argmax(a[1:]) + 1)
    if 1 <= k < a.size - 1:  # parabolic refinement on log amplitude
        l0, l1, l2 = np.log(a[k - 1] + 1e-300), np.log(a[k] + 1e-300), np.log(a[k + 1] + 1e-300)
        den = l0 - 2 * l1 + l2
        d = 0.5 * (l0 - l2) / den if den != 0 else 0.0
    else:
        d = 0.0
    freq = (k + d) * f[1]
    out = {"frequency": float(freq), "period": float(1.0 / freq) if freq > 0 else math.inf,
           "amplitude": float(2 * a[k] / w.sum())}
    if vy is not None:
        y = np.asarray(vy, float)
        # phases from a single-frequency projection at the refined frequency (windowed)
        e = np.exp(-2j * np.pi * freq * (t - t[0]))
        px = np.sum((x - x.mean()) * w * e); py = np.sum((y - y.mean()) * w * e)
        out["phase_difference"] = float(np.angle(px * np.conj(py)))
    return out
