"""Cost of the wall kernels per evaluation (µs), B050H screw geometry: ``python -m dem.walls.benchmark``.

Points are random in the barrel annulus R_S < ρ < R_C (so the helicoid search runs in its usual regime), about a
third of them within contact range. Each kernel is timed in an @njit loop (no Python call overhead), in process CPU time (the machine may be shared).
"""
from __future__ import annotations

import math
import time

import numpy as np
from numba import njit

from .builder import WallSet
from .kernels import wall_contacts, wall_distance
from .triangulate import triangulate

__all__ = ["run"]


@njit(cache=True)
def _loop_contacts(W, w, P, r, reps):
    ov = np.zeros(8)
    nn = np.zeros((8, 3))
    vw = np.zeros((8, 3))
    kk = np.zeros(8, np.int64)
    tot = 0
    for _ in range(reps):
        for i in range(P.shape[0]):
            tot += wall_contacts(W, w, 0.1, P[i, 0], P[i, 1], P[i, 2], r, ov, nn, vw, kk)
    return tot


@njit(cache=True)
def _loop_distance(W, w, P, reps):
    s = 0.0
    for _ in range(reps):
        for i in range(P.shape[0]):
            s += wall_distance(W, w, 0.1, P[i, 0], P[i, 1], P[i, 2])
    return s


def run(n_points=20000, reps=5, seed=0, verbose=True):
    """Return {label: µs per evaluation}; prints a table when verbose."""
    RS, RB, RC, pitch, t = 0.0095, 0.0175, 0.0195, 0.0195, 0.005
    r = 0.0009
    om = 2 * math.pi * 48 / 60
    ws = WallSet()
    rot = ((0, 0, 0), (0, 0, 1), om)
    wh = ws.add_helicoid((0, 0, 0), (0, 0, 1), pitch, RS, RB, t, 0.0, 0.15, rotation=rot)
    wc = ws.add_cylinder((0, 0, 0), (0, 0, 1), RC, 0.0, 0.15, inner=True)
    p = ws.walls[wh]["params"]
    Vc, Fc = triangulate("helicoid", p, 2 * r)
    wm = ws.add_mesh(Vc, Fc, rotation=rot)
    Vf, Ff = triangulate("helicoid", p, 2e-4)
    wf = ws.add_mesh(Vf, Ff, cell_size=5e-4, rotation=rot)
    W = ws.compile()
    rng = np.random.default_rng(seed)
    rho = np.sqrt(rng.uniform(RS**2, RC**2, n_points))
    phi = rng.uniform(-math.pi, math.pi, n_points)
    P = np.stack([rho * np.cos(phi), rho * np.sin(phi), rng.uniform(0.01, 0.14, n_points)], 1)
    res = {}
    for label, w in (("helicoid", wh), ("cylinder", wc), (f"mesh helicoid ({len(Fc)} tri, edge {2 * r:.1e} m)", wm),
                     (f"mesh helicoid fine ({len(Ff)} tri, edge 2e-4 m)", wf)):
        _loop_contacts(W, w, P[:10], r, 1)
        _loop_distance(W, w, P[:10], 1)
        t0 = time.process_time()
        hits = _loop_contacts(W, w, P, r, reps)
        t1 = time.process_time()
        _loop_distance(W, w, P, reps)
        t2 = time.process_time()
        n = n_points * reps
        res[label + " wall_contacts"] = (t1 - t0) / n * 1e6
        res[label + " wall_distance"] = (t2 - t1) / n * 1e6
        if verbose:
            print(f"{label:48s} wall_contacts {res[label + ' wall_contacts']:7.3f} µs   wall_distance "
                  f"{res[label + ' wall_distance']:7.3f} µs   contacts/point {hits / n:.3f}")
    return res


if __name__ == "__main__":
    run()
