"""Benchmark: 625 snapshots of 8·10^4 particles coarse-grained onto the thesis grid (39 × 25 at z1, Lucy, Δ = 2.25 mm).

Target (issue 5): ≤ 30 s on 2 cores. Synthetic particles fill the screw casing (r < R_C = 1.95 cm) along
0 ≤ z ≤ 0.21 m and turn with the screw between snapshots (a rotation about z and an axial drift), so each snapshot
is fresh data of the real size. Prints the wall time of the CG call, the time of the data generator alone (which
the CG call includes, since it consumes the generator) and their difference, then the time of the phase average
of the stage (the harmonic fit of every field with its jackknife errors, and the bins of eq. 3.11) on those
fields: the CG stage's cost is the sum.

    .venv/bin/python benchmarks/cg_outlet.py [--snapshots 625] [--particles 80000] [--threads 2]
"""
from __future__ import annotations

import argparse
import math
import time

import numpy as np


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--snapshots", type=int, default=625)
    ap.add_argument("--particles", type=int, default=80000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--kernel", default="lucy")
    ap.add_argument("--mode", default="plane")
    ap.add_argument("--harmonics", type=int, default=1)
    a = ap.parse_args(argv)

    import numba

    numba.set_num_threads(min(a.threads, numba.config.NUMBA_NUM_THREADS))
    from coarse_grain.fields import coarse_grain
    from coarse_grain.grid import thesis_grid

    rng = np.random.default_rng(0)
    n = a.particles
    R = 0.0195 * np.sqrt(rng.uniform(0, 1, n))
    th = rng.uniform(0, 2 * math.pi, n)
    z = rng.uniform(0.0, 0.21, n)
    rad = rng.uniform(0.81e-3, 0.99e-3, n)
    mass = 1560.0 * 4 / 3 * math.pi * rad**3
    omega, dt = 48 * 2 * math.pi / 60, 0.01

    def snapshots():
        for k in range(a.snapshots):
            t = k * dt
            ang = th - omega * t
            pos = np.empty((n, 3))
            pos[:, 0] = R * np.cos(ang)
            pos[:, 1] = R * np.sin(ang)
            pos[:, 2] = (z + 0.01 * t) % 0.21
            vel = np.empty((n, 3))
            vel[:, 0] = omega * R * np.sin(ang)
            vel[:, 1] = -omega * R * np.cos(ang)
            vel[:, 2] = 0.01
            yield t, {"position": pos, "velocity": vel, "mass": mass, "radius": rad}

    grid = thesis_grid(0.15)
    # warm-up (loads or compiles the Numba binner) on 2 snapshots, not timed
    coarse_grain(grid, ((t, s) for (t, s), _ in zip(snapshots(), range(2))), kernel=a.kernel, width=2.25e-3,
                 mode=a.mode)
    t0 = time.perf_counter()
    for _ in snapshots():
        pass
    t_gen = time.perf_counter() - t0
    t0 = time.perf_counter()
    f = coarse_grain(grid, snapshots(), kernel=a.kernel, width=2.25e-3, mode=a.mode)
    t_all = time.perf_counter() - t0
    print(f"cg_outlet: {a.snapshots} snapshots x {n} particles, grid {grid.n_x}x{grid.n_y}, kernel {a.kernel}, "
          f"mode {a.mode}, threads {numba.get_num_threads()}")
    print(f"  total (incl. data generation) {t_all:8.2f} s")
    print(f"  data generation alone          {t_gen:8.2f} s")
    print(f"  coarse graining                {t_all - t_gen:8.2f} s   (target <= 30 s for the whole)")
    print(f"  mean particles per node (count) {f.count.mean():.1f}, max density {f.mass_density.max():.0f} kg/m^3")
    from coarse_grain.inlet import inlet_fields_from_snapshots_of
    from coarse_grain.settings import CGSettings

    n_per = int(a.snapshots * dt / (2 * math.pi / omega) + 1e-9)
    if n_per < 2:
        print(f"  phase average: not timed ({a.snapshots} snapshots are {n_per} screw periods; it needs 2)")
        return
    for method in ("harmonic", "bins"):
        st = CGSettings(n_periods=n_per, phase_method=method, harmonics=a.harmonics, chamber_width=None)
        t0 = time.perf_counter()
        inlet_fields_from_snapshots_of(st, f, t_ref=0.0)
        t_ph = time.perf_counter() - t0
        what = f"{n_per} periods" + (f", K = {a.harmonics}" if method == "harmonic" else "")
        print(f"  phase average, {method:8s} ({what}) {t_ph:6.2f} s   -> CG + phase average, data generation included: {t_all + t_ph:6.2f} s "
              f"(target <= 30 s)")


if __name__ == "__main__":
    main()
