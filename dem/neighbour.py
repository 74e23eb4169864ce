"""Neighbour search: cell list + Verlet half list with skin, contact history carried across rebuilds.

* Cells of size ≥ 2 r_max + skin over the particles' bounding box (the periodic axis z over [z0, z0 + L)),
  filled by a counting sort: O(N) and insensitive to polydispersity (the cell size follows the largest particle;
  with ±10 % sizes the number of candidates per cell hardly changes).
* Half list: pair (i, j) is stored once, under the particle with the smaller **id** (not index), so the pair's
  orientation (n from j to i, the sign of the spring history) never changes when particles are inserted, removed
  or reordered.
* A pair is listed when |x_i − x_j| < r_i + r_j + skin; the list stays valid while every particle moved less than
  skin/2 since the build (the engine checks this every step and rebuilds).
* History transfer: the new row of pair (i, j) copies the old row found in the old list of the particle with the
  same id as i whose partner has the same id as j (zeros if none).
* One scan per particle (27 cells) into a row buffer whose width is the old list's longest row + 8 (a second
  scan only if a row overflows), then the rows are packed: O(N), parallel over particles.
* Work split: ``chunks`` splits the owners into ``n_chunks`` ranges of nearly equal numbers of list entries, one per
  thread (per-thread force buffers, no races).

Minimum image along the periodic axis is applied to pair distances (needs L ≥ 2 (2 r_max + skin)).
"""
from __future__ import annotations

import numpy as np
from numba import njit, prange

__all__ = ["build_pairs", "id_index_map", "split_chunks"]


@njit(cache=True)
def id_index_map(ids, max_id):
    """Array ``m`` of size max_id + 1 with m[ids[i]] = i, −1 elsewhere."""
    m = np.full(max_id + 1, -1, np.int64)
    for i in range(ids.shape[0]):
        m[ids[i]] = i
    return m


@njit(cache=True)
def split_chunks(start, n_chunks):
    """Owner ranges [c[k], c[k+1]) with ~equal numbers of list entries."""
    n = start.shape[0] - 1
    total = start[n]
    c = np.empty(n_chunks + 1, np.int64)
    c[0] = 0
    i = 0
    for k in range(1, n_chunks):
        target = (total * k) // n_chunks
        while i < n and start[i] < target:
            i += 1
        c[k] = i
    c[n_chunks] = n
    return c


@njit(cache=True, inline="always")
def _scan(i, x, r, ids, skin, L, periodic, cell, nc, cstart, order, zlo, zhi, out):
    ci = cell[i]
    c0 = ci % nc[0]
    c1 = (ci // nc[0]) % nc[1]
    c2 = ci // (nc[0] * nc[1])
    cap = out.shape[0]
    k = 0
    for o2 in range(zlo, zhi + 1):
        d2c = c2 + o2
        if periodic:
            d2c = d2c % nc[2]
        elif d2c < 0 or d2c >= nc[2]:
            continue
        for o1 in range(-1, 2):
            d1c = c1 + o1
            if d1c < 0 or d1c >= nc[1]:
                continue
            for o0 in range(-1, 2):
                d0c = c0 + o0
                if d0c < 0 or d0c >= nc[0]:
                    continue
                cc = (d2c * nc[1] + d1c) * nc[0] + d0c
                for q in range(cstart[cc], cstart[cc + 1]):
                    j = order[q]
                    if ids[j] <= ids[i]:
                        continue
                    dx = x[i, 0] - x[j, 0]
                    dy = x[i, 1] - x[j, 1]
                    dz = x[i, 2] - x[j, 2]
                    if periodic:
                        dz -= L * np.floor(dz / L + 0.5)
                    rc = r[i] + r[j] + skin
                    if dx * dx + dy * dy + dz * dz < rc * rc:
                        if k < cap:
                            out[k] = j
                        k += 1
    return k


@njit(parallel=True, cache=True)
def build_pairs(x, r, ids, skin, periodic, L, z0, old_start, old_j, old_hist, old_ids):
    """Half list (start, j, hist) with history transferred from the old list (see module docstring)."""
    n = x.shape[0]
    H = old_hist.shape[1]
    if n == 0:
        return np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros((0, H))
    rmax = r.max()
    cut = 2.0 * rmax + skin
    lo = np.empty(3)
    hi = np.empty(3)
    for d in range(3):
        lo[d] = x[:, d].min()
        hi[d] = x[:, d].max()
    nc = np.empty(3, np.int64)
    cs = np.empty(3)
    for d in range(3):
        ext = hi[d] - lo[d]
        nc[d] = max(1, int(ext / cut))
        cs[d] = max(ext / nc[d], cut) * (1.0 + 1e-12)
    if periodic:
        lo[2] = z0
        nc[2] = max(1, int(L / cut))
        cs[2] = L / nc[2]
    # cap the grid at ~8 cells per particle (a stray particle far away must not blow the memory)
    while nc[0] * nc[1] * nc[2] > 8 * n + 27:
        for d in range(2):
            if nc[d] > 1:
                nc[d] = (nc[d] + 1) // 2
                cs[d] = max((hi[d] - lo[d]) / nc[d], cut) * (1.0 + 1e-12)
        if periodic and nc[0] == 1 and nc[1] == 1:
            break
        if not periodic and nc[0] == 1 and nc[1] == 1:
            nc[2] = (nc[2] + 1) // 2
            cs[2] = max((hi[2] - lo[2]) / nc[2], cut) * (1.0 + 1e-12)
    ncell = nc[0] * nc[1] * nc[2]
    cell = np.empty(n, np.int64)
    for i in range(n):
        c0 = min(nc[0] - 1, max(0, int((x[i, 0] - lo[0]) / cs[0])))
        c1 = min(nc[1] - 1, max(0, int((x[i, 1] - lo[1]) / cs[1])))
        zz = x[i, 2] - lo[2]
        if periodic:
            zz -= L * np.floor(zz / L)
        c2 = min(nc[2] - 1, max(0, int(zz / cs[2])))
        cell[i] = (c2 * nc[1] + c1) * nc[0] + c0
    cstart = np.zeros(ncell + 1, np.int64)
    for i in range(n):
        cstart[cell[i] + 1] += 1
    for c in range(ncell):
        cstart[c + 1] += cstart[c]
    fill = cstart[:-1].copy()
    order = np.empty(n, np.int64)
    for i in range(n):
        order[fill[cell[i]]] = i
        fill[cell[i]] += 1
    # z offsets without duplicates for small periodic grids
    zlo = -1
    zhi = 1
    if periodic and nc[2] == 2:
        zlo = 0
    elif periodic and nc[2] == 1:
        zlo = 0
        zhi = 0
    # one scan per particle into a row buffer sized from the old list's longest row (rescan if one overflows)
    cap = 16
    for i in range(old_start.shape[0] - 1):
        cap = max(cap, old_start[i + 1] - old_start[i] + 8)
    count = np.zeros(n + 1, np.int64)
    while True:
        rows = np.empty((n, cap), np.int64)
        for i in prange(n):
            count[i + 1] = _scan(i, x, r, ids, skin, L, periodic, cell, nc, cstart, order, zlo, zhi, rows[i])
        longest = count[1:].max()
        if longest <= cap:
            break
        cap = longest
    for i in range(n):
        count[i + 1] += count[i]
    start = count
    nbj = np.empty(count[n], np.int64)
    for i in prange(n):
        for q in range(start[i + 1] - start[i]):
            nbj[start[i] + q] = rows[i, q]
    m = count[n]
    hist = np.zeros((m, H))
    if old_hist.shape[0] > 0 and H > 0:
        omap = id_index_map(old_ids, max(old_ids.max(), ids.max()))
        for i in prange(n):
            oi = omap[ids[i]] if ids[i] < omap.shape[0] else -1
            if oi < 0:
                continue
            for k in range(start[i], start[i + 1]):
                idj = ids[nbj[k]]
                for q in range(old_start[oi], old_start[oi + 1]):
                    if old_ids[old_j[q]] == idj:
                        for h in range(H):
                            hist[k, h] = old_hist[q, h]
                        break
    return start, nbj, hist
