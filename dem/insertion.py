"""Non-overlapping random placement of spheres in a box (rate-based insertion, see :class:`dem.setup.Insertion`).

Each new sphere of radius r_k gets up to ``attempts`` uniform random centres in [lo + r_k, hi − r_k]; a centre is
accepted when it overlaps neither an existing particle nor a sphere placed before it (|x − x_j| ≥ r_k + r_j).
Candidates are checked against a cell grid of the existing particles near the box. Seeded through the caller's
``numpy.random.Generator``: the same seed and state give the same particles.
"""
from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["place_spheres"]


@njit(cache=True)
def _place(xe, re, lo, hi, rr, trials, cs, L):
    n_new = rr.shape[0]
    n_try = trials.shape[1]
    nc = np.empty(3, np.int64)
    for d in range(3):
        nc[d] = max(1, int((hi[d] - lo[d]) / cs) + 1)
    ne = xe.shape[0]
    ntot = ne + n_new
    cell = np.full(ntot, -1, np.int64)
    head = np.full(nc[0] * nc[1] * nc[2], -1, np.int64)
    nxt = np.full(ntot, -1, np.int64)
    allx = np.zeros((ntot, 3))
    allr = np.zeros(ntot)
    for i in range(ne):
        allx[i] = xe[i]
        allr[i] = re[i]
        c = np.empty(3, np.int64)
        inside = True
        for d in range(3):
            c[d] = int(np.floor((xe[i, d] - lo[d]) / cs))
            if c[d] < -1 or c[d] > nc[d]:
                inside = False
            c[d] = min(nc[d] - 1, max(0, c[d]))
        if inside:
            k = (c[2] * nc[1] + c[1]) * nc[0] + c[0]
            nxt[i] = head[k]
            head[k] = i
    pos = np.zeros((n_new, 3))
    ok = np.zeros(n_new, np.bool_)
    m = ne
    for q in range(n_new):
        r = rr[q]
        for a in range(n_try):
            x = np.empty(3)
            for d in range(3):
                x[d] = lo[d] + r + trials[q, a, d] * max(0.0, hi[d] - lo[d] - 2 * r)
            c = np.empty(3, np.int64)
            for d in range(3):
                c[d] = min(nc[d] - 1, max(0, int(np.floor((x[d] - lo[d]) / cs))))
            free = True
            for o2 in range(-1, 2):
                for o1 in range(-1, 2):
                    for o0 in range(-1, 2):
                        e0 = c[0] + o0
                        e1 = c[1] + o1
                        e2 = c[2] + o2
                        if e0 < 0 or e1 < 0 or e2 < 0 or e0 >= nc[0] or e1 >= nc[1] or e2 >= nc[2]:
                            continue
                        j = head[(e2 * nc[1] + e1) * nc[0] + e0]
                        while j >= 0 and free:
                            dz = x[2] - allx[j, 2]
                            if L > 0:
                                dz -= L * np.floor(dz / L + 0.5)
                            d2 = (x[0] - allx[j, 0]) ** 2 + (x[1] - allx[j, 1]) ** 2 + dz * dz
                            if d2 < (r + allr[j]) ** 2:
                                free = False
                            j = nxt[j]
            if free:
                pos[q] = x
                ok[q] = True
                allx[m] = x
                allr[m] = r
                k = (c[2] * nc[1] + c[1]) * nc[0] + c[0]
                nxt[m] = head[k]
                head[k] = m
                m += 1
                break
    return pos, ok


def place_spheres(x_existing, r_existing, lo, hi, radii, rng, attempts=50, periodic_length=0.0):
    """Centres (k,3) and accepted mask (k,) for spheres of ``radii`` placed without overlap in [lo, hi]."""
    radii = np.asarray(radii, float)
    if len(radii) == 0:
        return np.zeros((0, 3)), np.zeros(0, bool)
    rmax = max(float(radii.max()), float(r_existing.max()) if len(r_existing) else 0.0)
    cs = 2.0 * rmax
    near = np.all((x_existing >= lo - cs) & (x_existing <= hi + cs), axis=1) if len(x_existing) else \
        np.zeros(0, bool)
    trials = rng.random((len(radii), int(attempts), 3))
    return _place(np.ascontiguousarray(x_existing[near]), np.ascontiguousarray(r_existing[near]),
                  np.asarray(lo, float), np.asarray(hi, float), radii, trials, cs, float(periodic_length))
