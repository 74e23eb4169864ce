"""Synthetic DEM outputs for the CG stage tests: a steady helical flow through the screw outlet.

Particles in a half annulus R_S < r < R_C (the sector θ ∈ [0, π) at t = 0) turn rigidly with the screw,
clockwise seen from +z (ω_z = −ω_S), and stream along z at constant speeds. The sector's centroid turns with
the screw, so the plane-mean v_x(t), v_y(t) oscillate with T_S and v_y leads v_x by a quarter period
(φ_x − φ_y = −π/2); v_φ = ω_S r > 0 along the screw rotation; the flux is steady.
"""
import math

import numpy as np

from pipeline.contracts.particles import ParticlesWriter
from pipeline.contracts.throughput import write_throughput

PLANES = (0.12, 0.15, 0.165)


def make_dem_outputs(dem_dir, *, n=2500, n_periods=2, dt=0.01, rpm=48.0, seed=3, keep=0.004, t0=20.0,
                     planes=PLANES, r_in=0.0095, r_out=0.0195, radius=0.9e-3):
    rng = np.random.default_rng(seed)
    omega = rpm * 2 * math.pi / 60
    T = 2 * math.pi / omega
    n_int = int(round(n_periods * T / dt))
    duration = n_int * dt
    vz = rng.uniform(0.005, 0.015, n)
    L = 0.015 * duration + 0.01
    z0 = rng.uniform(planes[0] - L, planes[-1] + 0.005, n)
    R = np.sqrt(rng.uniform(r_in**2, r_out**2, n))
    th0 = rng.uniform(0.0, math.pi, n)
    rad = rng.uniform(0.9 * radius, 1.1 * radius, n)
    mass = 1560.0 * 4 / 3 * math.pi * rad**3
    ids = np.arange(n, dtype=np.int64)

    def state(t):
        th = th0 - omega * (t - t0)
        pos = np.c_[R * np.cos(th), R * np.sin(th), z0 + vz * (t - t0)]
        vel = np.c_[omega * R * np.sin(th), -omega * R * np.cos(th), vz]
        return pos, vel

    times = t0 + dt * np.arange(n_int + 1)
    zs = []
    with ParticlesWriter(dem_dir / "particles.h5", scene_text="synthetic") as w:
        for k, t in enumerate(times):
            pos, vel = state(t)
            zs.append(pos[:, 2].copy())
            near = np.min(np.abs(pos[:, 2, None] - np.array(planes)[None]), axis=1) <= keep
            w.add_snapshot(t, ids=ids[near], position=pos[near], velocity=vel[near], omega=np.zeros((near.sum(), 3)),
                           radius=rad[near], mass=mass[near], group="plane")
            if k % 25 == 0:
                w.add_snapshot(t, ids=ids, position=pos, velocity=vel, omega=np.zeros((n, 3)), radius=rad,
                               mass=mass, group="full")
    zs = np.array(zs)
    vol = 4 / 3 * math.pi * rad**3
    rate = np.zeros((n_int, len(planes)))
    for j, zp in enumerate(planes):
        up = (zs[:-1] < zp) & (zs[1:] >= zp)
        rate[:, j] = (up * vol).sum(axis=1) / dt
    write_throughput(dem_dir / "throughput.h5", plane_z=planes, times=times[1:], volume_rate=rate,
                     phase=np.full(n_int, 3, np.int8), scene_text="synthetic")
    return {"omega": omega, "period": T, "t0": t0, "duration": duration, "mass_flow": None}
