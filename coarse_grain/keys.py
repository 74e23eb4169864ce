"""Keys cubic-convolution transfer of gridded fields to arbitrary points (thesis 3.4, eqs. 3.13–3.14).

1-D: g(x) = Σ_k c_k u(s − k), s = (x − x_0)/h, with Keys' kernel (a = −1/2, eq. 3.14)

    u(s) = 3/2|s|³ − 5/2|s|² + 1            |s| ≤ 1
           −1/2|s|³ + 5/2|s|² − 4|s| + 2     1 < |s| ≤ 2
           0                                 |s| > 2

and Keys' (1981) boundary rule: the two ghost samples outside a grid of N nodes are extrapolated so the
third difference vanishes there,

    c_{−1} = 3c_0 − 3c_1 + c_2,     c_N = 3c_{N−1} − 3c_{N−2} + c_{N−3},

which keeps the interpolant exact for quadratics up to the edge and third-order accurate overall
(this is not a spline and not a truncate-and-renormalise rule). 2-D is the separable tensor product
(16 samples). Everything is vectorised NumPy.

``InletInterpolator`` evaluates an ``InletFields``-like record (x, y, phase_times, period, velocity,
mass_density, mask, …) at points (x, y) and times t: periodic in the phase t* = (t − t_ref) mod T_S,
linear in time between the two neighbouring phase snapshots, bicubic in space. This is what the FEM
calls for its inlet nodes.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["keys_kernel", "keys_weights", "interp1d", "interp2d", "InletInterpolator", "KeysError", "OUTSIDE"]

OUTSIDE = ("raise", "clamp")


class KeysError(ValueError):
    """Points outside the grid, too few nodes, or a non-uniform grid."""


def keys_kernel(s):
    """Keys' cubic convolution kernel u(s) with a = −1/2 (eq. 3.14)."""
    s = np.abs(np.asarray(s, float))
    s2, s3 = s * s, s * s * s
    return np.where(s <= 1.0, 1.5 * s3 - 2.5 * s2 + 1.0,
                    np.where(s <= 2.0, -0.5 * s3 + 2.5 * s2 - 4.0 * s + 2.0, 0.0))


def _axis(nodes, name):
    nodes = np.asarray(nodes, float)
    if nodes.ndim != 1 or nodes.size < 3:
        raise KeysError(f"{name}: need at least 3 nodes for Keys' boundary rule, got shape {nodes.shape}")
    h = (nodes[-1] - nodes[0]) / (nodes.size - 1)
    if not h > 0 or np.max(np.abs(np.diff(nodes) - h)) > 1e-9 * abs(h) * nodes.size:
        raise KeysError(f"{name}: nodes must be uniformly spaced and increasing")
    return float(nodes[0]), float(h), nodes.size


def keys_weights(q, x0: float, h: float, n: int, outside: str = "raise", name: str = "x"):
    """Indices (m, 4) into the ghost-padded sample array (length n + 2) and weights (m, 4) for points q.

    Padded index p corresponds to node p − 1 (p = 0 is the ghost c_{−1}, p = n + 1 the ghost c_n).
    """
    if outside not in OUTSIDE:
        raise KeysError(f"outside={outside!r} is unknown; allowed: {', '.join(OUTSIDE)}")
    q = np.asarray(q, float)
    s = (q - x0) / h
    tol = 1e-9
    bad = (s < -tol) | (s > n - 1 + tol) | ~np.isfinite(s)
    if np.any(bad):
        if outside == "raise" or not np.all(np.isfinite(s)):
            i = int(np.flatnonzero(bad)[0])
            raise KeysError(f"{name}={q.flat[i]:.6g} lies outside the grid [{x0:.6g}, {x0 + (n - 1) * h:.6g}] "
                            f"({int(bad.sum())} point(s)); use outside='clamp' to project onto the edge")
    s = np.clip(s, 0.0, n - 1.0)
    j = np.minimum(np.floor(s).astype(np.int64), n - 2)  # interval [j, j+1], j ∈ [0, n−2]
    f = s - j
    idx = j[:, None] + np.arange(4)[None, :]              # nodes j−1..j+2 → padded j..j+3
    w = keys_kernel(f[:, None] - np.arange(-1, 3)[None, :])
    return idx, w


def _pad(c, axis):
    """Append Keys' ghost samples along ``axis``."""
    c = np.moveaxis(np.asarray(c, float), axis, 0)
    lo = 3.0 * c[0] - 3.0 * c[1] + c[2]
    hi = 3.0 * c[-1] - 3.0 * c[-2] + c[-3]
    return np.moveaxis(np.concatenate([lo[None], c, hi[None]], axis=0), 0, axis)


def interp1d(nodes, values, q, outside: str = "raise"):
    """Keys interpolation of samples ``values`` (n, ...) on uniform ``nodes`` at points ``q`` (m,)."""
    x0, h, n = _axis(nodes, "x")
    vals = np.asarray(values, float)
    if vals.shape[0] != n:
        raise KeysError(f"values has {vals.shape[0]} samples along axis 0, nodes has {n}")
    idx, w = keys_weights(np.ravel(q), x0, h, n, outside)
    c = _pad(vals, 0)
    return np.einsum("mk,mk...->m...", w, c[idx])


def interp2d(x, y, values, points, outside: str = "raise"):
    """Separable Keys interpolation of ``values`` [y, x, ...] at ``points`` (m, 2) = (x, y) pairs."""
    x0, hx, nx = _axis(x, "x")
    y0, hy, ny = _axis(y, "y")
    vals = np.asarray(values, float)
    if vals.shape[:2] != (ny, nx):
        raise KeysError(f"values shape {vals.shape[:2]} does not match (ny, nx) = {(ny, nx)}")
    pts = np.asarray(points, float).reshape(-1, 2)
    ix, wx = keys_weights(pts[:, 0], x0, hx, nx, outside, "x")
    iy, wy = keys_weights(pts[:, 1], y0, hy, ny, outside, "y")
    c = _pad(_pad(vals, 0), 1)
    g = c[iy[:, :, None], ix[:, None, :]]             # (m, 4, 4, ...)
    return np.einsum("ma,mb,mab...->m...", wy, wx, g)


class InletInterpolator:
    """Evaluate a phase-averaged plane field at FEM inlet points and times.

    ``fields``: an object with ``x`` (nx,), ``y`` (ny,) m, ``phase_times`` (nt,) s (t*_k = k T_S / nt,
    starting at 0 or any uniform offset), ``period`` T_S s, ``velocity`` (nt, ny, nx, 3) m/s,
    ``mass_density`` (nt, ny, nx) kg/m³, ``mask`` (nt, ny, nx) bool — e.g. ``InletFields``.

    Time: t* = (t − t_ref) mod T_S. With a harmonic fit (``fields.harmonic``, coarse_grain/harmonic.py) the
    node fields are the fit at t*: ρ(t*) and p(t*) from their coefficients, v = p/ρ where ρ reaches the fit's
    mask density — defined at every time, so nothing is aliased. Without it the field is linear in t* between
    the two neighbouring phase snapshots (periodically wrapping from the last to the first). Space: Keys
    bicubic.
    ``outside``: ``"raise"`` (default) for points beyond the outer nodes, ``"clamp"`` projects them onto
    the node rectangle (constant extension). ``replicate``: evaluate jackknife replicate g of the harmonic fit.
    """

    def __init__(self, fields, t_ref: float = 0.0, outside: str = "raise", replicate: int | None = None):
        self.x = np.asarray(fields.x, float)
        self.y = np.asarray(fields.y, float)
        _axis(self.x, "x"); _axis(self.y, "y")
        self.period = float(fields.period)
        if not (math.isfinite(self.period) and self.period > 0):
            raise KeysError(f"period={fields.period!r} must be a finite positive time in s")
        self.phase_times = np.asarray(fields.phase_times, float)
        nt = self.phase_times.size
        if nt < 1:
            raise KeysError("phase_times is empty")
        dt = self.period / nt
        if np.max(np.abs(self.phase_times - self.phase_times[0] - dt * np.arange(nt))) > 1e-6 * dt:
            raise KeysError(f"phase_times must be uniform with spacing period/nt = {dt:.6g} s")
        self.t0 = float(self.phase_times[0]) + float(t_ref)
        self.dt = dt
        self.velocity_data = np.asarray(fields.velocity, float)
        self.density_data = np.asarray(fields.mass_density, float)
        self.mask_data = np.asarray(fields.mask, bool)
        if outside not in OUTSIDE:
            raise KeysError(f"outside={outside!r} is unknown; allowed: {', '.join(OUTSIDE)}")
        self.outside = outside
        self.harmonic = getattr(fields, "harmonic", None)
        if replicate is not None:   # a delete-a-group jackknife replicate of the fit (the FEM's noise band)
            if self.harmonic is None or not 0 <= replicate < self.harmonic.n_replicates:
                raise KeysError(f"replicate={replicate!r}: the inlet fields hold "
                                f"{0 if self.harmonic is None else self.harmonic.n_replicates} replicates")
            self.harmonic = self.harmonic.replicate(replicate)
        self._cache = (None, None)

    def _harmonic_nodes(self, t):
        """(velocity (ny, nx, 3), mass density (ny, nx), mask (ny, nx)) of the harmonic fit at time t."""
        if self._cache[0] == t:
            return self._cache[1]
        h = self.harmonic
        b = h.basis((t - self.t0) % self.period)
        rho = np.maximum(np.tensordot(b, h.mass_density, axes=(0, 0)), 0.0)
        mom = np.tensordot(b, h.momentum_density, axes=(0, 0))
        ok = (rho >= h.mask_density) & (rho > 0.0)
        vel = np.zeros_like(mom)
        np.divide(mom, rho[..., None], out=vel, where=ok[..., None])
        out = (vel, rho, ok)
        self._cache = (t, out)
        return out

    def _time_weights(self, t):
        if not math.isfinite(t):
            raise KeysError(f"t={t!r} must be finite")
        nt = self.phase_times.size
        ph = ((t - self.t0) % self.period) / self.dt
        k = int(math.floor(ph)) % nt
        a = ph - math.floor(ph)
        return k, (k + 1) % nt, a

    def _eval(self, data, points, t):
        k0, k1, a = self._time_weights(float(t))
        v0 = interp2d(self.x, self.y, data[k0], points, self.outside)
        if a == 0.0:
            return v0
        v1 = interp2d(self.x, self.y, data[k1], points, self.outside)
        return (1.0 - a) * v0 + a * v1

    def velocity(self, points_xy, t: float) -> np.ndarray:
        """Velocity (m, 3) m/s at points (m, 2) and time t (s)."""
        if self.harmonic is not None:
            return interp2d(self.x, self.y, self._harmonic_nodes(float(t))[0], points_xy, self.outside)
        return self._eval(self.velocity_data, points_xy, t)

    def mass_density(self, points_xy, t: float) -> np.ndarray:
        """Mass density (m,) kg/m³ at points (m, 2) and time t (s)."""
        if self.harmonic is not None:
            return interp2d(self.x, self.y, self._harmonic_nodes(float(t))[1], points_xy, self.outside)
        return self._eval(self.density_data, points_xy, t)

    def mask(self, points_xy, t: float) -> np.ndarray:
        """True where every grid node of the 4 × 4 stencil (and the ghost rule's nodes) is valid in both
        phase snapshots used at time t: there the interpolated velocity involves no masked zeros."""
        if self.harmonic is not None:
            ok = self._harmonic_nodes(float(t))[2]
        else:
            k0, k1, a = self._time_weights(float(t))
            ok = self.mask_data[k0] & (self.mask_data[k1] if a > 0 else True)
        bad = (~ok).astype(float)
        # a point is clean iff the stencil touches no bad node: interpolate the indicator with |weights|
        x0, hx, nx = _axis(self.x, "x"); y0, hy, ny = _axis(self.y, "y")
        pts = np.asarray(points_xy, float).reshape(-1, 2)
        ix, _ = keys_weights(pts[:, 0], x0, hx, nx, self.outside, "x")
        iy, _ = keys_weights(pts[:, 1], y0, hy, ny, self.outside, "y")
        # ghost padded index p → nodes used by the ghost rule: p = 0 uses nodes 0..2, p = n+1 uses n−3..n−1
        bpad = np.pad(bad, 1, mode="constant")
        bpad[0, 1:-1] = bad[:3].max(axis=0); bpad[-1, 1:-1] = bad[-3:].max(axis=0)
        bpad[:, 0] = bpad[:, 1:4].max(axis=1); bpad[:, -1] = bpad[:, -4:-1].max(axis=1)
        return bpad[iy[:, :, None], ix[:, None, :]].reshape(pts.shape[0], -1).max(axis=1) == 0.0
