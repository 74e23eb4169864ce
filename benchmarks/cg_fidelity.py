"""What CG accuracy costs in time (architecture principle 2): prints three small tables.

1. CG width Δ/r_P: lattice point deviation (the ripple a finite kernel leaves on a simple cubic packing of spacing
   a = 2 r_P, relative), noise of a single-snapshot v_z on a random packing with 10 % velocity noise (relative
   RMS over valid nodes), and wall time per 8·10^4-particle snapshot on a grid refined so eq. 3.10's left side holds.
2. Phase-average periods N: RMS error of the recovered periodic velocity (synthetic, 5 % noise) ~ N^-1/2.
3. Transfer to FEM nodes: Keys (eq. 3.14) against bilinear interpolation, max error on a smooth field sampled at
   the thesis CG spacing (dx = 1.25 mm, dy = 1.92 mm).

    .venv/bin/python benchmarks/cg_fidelity.py
"""
from __future__ import annotations

import math
import time

import numpy as np


def width_table():
    from coarse_grain.fields import coarse_grain
    from coarse_grain.grid import PlaneGrid
    from coarse_grain.verify import _lattice_fields

    rP = 0.9e-3
    rng = np.random.default_rng(0)
    n = 80000
    R = 0.0195 * np.sqrt(rng.uniform(0, 1, n)); th = rng.uniform(0, 2 * math.pi, n)
    pos = np.c_[R * np.cos(th), R * np.sin(th), rng.uniform(0, 0.21, n)]
    vel = np.c_[np.zeros((n, 2)), 0.01 * (1 + 0.1 * rng.normal(size=n))]
    rad = np.full(n, rP); mass = 1560 * 4 / 3 * math.pi * rad**3
    print("Δ/r_P  lattice_ripple  vz_noise  nodes     ms/snapshot")
    for f in (1.5, 2.0, 2.5, 3.0, 4.0):
        W = f * rP
        rho = _lattice_fields(2 * rP, 1.0, f / 2.0, 16)
        ripple = float(np.abs(rho / rho.mean() - 1).max())
        nx = max(39, int(math.ceil(0.05 / (0.9 * W))))  # dx < Δ (eq. 3.10)
        g = PlaneGrid(0.05, 0.05, nx, nx, origin=(0, 0, 0.15))
        snaps = [(k, {"position": pos + [0, 0, 1e-3 * k], "velocity": vel, "mass": mass, "radius": rad})
                 for k in range(20)]
        coarse_grain(g, snaps[:1], width=W)
        t0 = time.perf_counter()
        fl = coarse_grain(g, snaps, width=W)
        dt = (time.perf_counter() - t0) / len(snaps) * 1e3
        v, m = fl.velocity(78.0)
        noise = float(np.sqrt(np.mean((v[..., 2][m] / 0.01 - 1) ** 2)))
        print(f"{f:4.1f}   {ripple:12.2e}  {noise:8.3f}  {nx}x{nx}  {dt:8.2f}")


def periods_table():
    from coarse_grain.verify import case_phase_average_synthetic

    c = case_phase_average_synthetic(False)
    print("\nN    rms_error [m/s]   (slope %.3f, expected -0.5)" % c["measured"])
    for N, e in zip(c["parameters"]["n_periods"], c["parameters"]["rms_errors_m_s"]):
        print(f"{N:3d}  {e:.3e}")


def transfer_table():
    from coarse_grain.keys import interp2d

    L = 0.05
    f = lambda X, Y: np.sin(X / 0.006) * np.cos(Y / 0.008) + (X / L) ** 2
    x = -L / 2 + L / 40 * np.arange(1, 40); y = -L / 2 + L / 26 * np.arange(1, 26)
    X, Y = np.meshgrid(x, y)
    F = f(X, Y)
    q = np.c_[np.random.default_rng(1).uniform(x[0], x[-1], 20000), np.random.default_rng(2).uniform(y[0], y[-1], 20000)]
    t0 = time.perf_counter(); gk = interp2d(x, y, F, q); tk = time.perf_counter() - t0
    from scipy.interpolate import RegularGridInterpolator
    t0 = time.perf_counter(); gl = RegularGridInterpolator((y, x), F)(q[:, ::-1]); tl = time.perf_counter() - t0
    ex = f(q[:, 0], q[:, 1])
    print("\ntransfer   max_error   ms per 20000 points")
    print(f"Keys       {np.abs(gk - ex).max():.3e}   {tk * 1e3:.1f}")
    print(f"bilinear   {np.abs(gl - ex).max():.3e}   {tl * 1e3:.1f}")


if __name__ == "__main__":
    width_table()
    periods_table()
    transfer_table()
