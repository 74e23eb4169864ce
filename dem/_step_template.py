"""Template body of the per-scene step kernels (see :func:`dem.kernels.make_stepper`; docs in dem/kernels.py).

The block between the two ``build-time names`` markers binds the compile-time choices to one of their values (the
default contact model, the dem.walls kernels, not periodic), so that this file reads, imports and lints as a
module. :func:`dem.kernels.make_stepper` cuts that block out, puts the scene's own header in front (``pair``,
the composed contact kernel; ``PERIODIC``; ``MAX_WALL_CONTACTS``; the wall functions ``w_contacts``,
``w_distance``, ``w_active``, ``w_material``, or no-op stand-ins when the scene has no walls) and appends
dem/neighbour.py (``build_pairs``, ``split_chunks``: same-module calls).
"""
import numpy as np
from numba import njit, prange

# --- build-time names: dem.kernels.make_stepper cuts from here to the end marker ---
from dem.contact.compose import make_pair_kernel
from dem.contact.registry import ContactModel
from dem.kernels import MAX_WALL_CONTACTS
from dem.neighbour import build_pairs, split_chunks
from dem.walls.kernels import (wall_contacts as w_contacts, wall_distance as w_distance,
                               wall_is_active as w_active, wall_material as w_material)

pair = make_pair_kernel(ContactModel())
PERIODIC = False
# --- end of build-time names ---

S = MAX_WALL_CONTACTS
STATUS_OK = 0
STATUS_OVERLAP = 1
STATUS_NONFINITE = 2
NO_BOUND = 1e300        # m: no gap bound, every wall candidate evaluated
GAP_MARGIN = 1e-12      # m: round-off allowance of the gap bound (a distance evaluation is exact to ~1e-16 m)



@njit(parallel=True, cache=True)
def build_walls(x, r, ids, walls, nw, t, skin, o_start, o_w, o_key, o_hist, o_ids, H):
    """Wall candidate list: (particle i, wall w) when w's distance bound d < r_i + skin, with the S contact slots
    (sub-keys, history) of the same (id, wall) carried over from the old list, and the gap bound d − r_i of each
    candidate at the build (wall_particle skips a candidate while that gap cannot have closed). Parallel over
    particles.

    Coarse pre-test (the distance to a surface is 1-Lipschitz and w_distance is a lower bound of it): a wall whose
    bound at the centre of a coarse cell of half-diagonal h is >= h + r_max + skin is farther than r_i + skin from
    every particle in that cell, so it is skipped for them; the rest get one distance evaluation per (particle,
    wall). Skipped pairs cannot touch before the next rebuild (the rebuild criterion bounds every approach by the
    skin), so the contacts are the same as with every pair evaluated."""
    n = x.shape[0]
    start = np.zeros(n + 1, np.int64)
    if n == 0 or nw == 0:
        return start, np.zeros(0, np.int64), np.full(0, -1, np.int64), np.zeros((0, H)), np.zeros(0)
    near = np.zeros((n, nw), np.bool_)
    dist = np.empty((n, nw))
    reach = r.max() + skin
    cs = 2.0 * (2.0 * reach - skin)
    lo = np.empty(3)
    ext = np.empty(3)
    for d in range(3):
        lo[d] = x[:, d].min()
        ext[d] = x[:, d].max() - lo[d]
    nc = np.empty(3, np.int64)
    while True:
        for d in range(3):
            nc[d] = int(ext[d] / cs) + 1
        if nc[0] * nc[1] * nc[2] <= 4 * n + 8:
            break
        cs *= 2.0
    h = 0.5 * np.sqrt(3.0) * cs
    cell = np.empty(n, np.int64)
    occupied = np.zeros(nc[0] * nc[1] * nc[2], np.bool_)
    for i in range(n):
        c0 = min(int((x[i, 0] - lo[0]) / cs), nc[0] - 1)
        c1 = min(int((x[i, 1] - lo[1]) / cs), nc[1] - 1)
        c2 = min(int((x[i, 2] - lo[2]) / cs), nc[2] - 1)
        cell[i] = (c2 * nc[1] + c1) * nc[0] + c0
        occupied[cell[i]] = True
    occ = np.flatnonzero(occupied)
    far = np.zeros((occupied.shape[0], nw), np.bool_)
    for q in prange(occ.shape[0]):
        cc = occ[q]
        px = lo[0] + (cc % nc[0] + 0.5) * cs
        py = lo[1] + ((cc // nc[0]) % nc[1] + 0.5) * cs
        pz = lo[2] + (cc // (nc[0] * nc[1]) + 0.5) * cs
        for ww in range(nw):
            far[cc, ww] = w_distance(walls, ww, t, px, py, pz) >= h + reach
    for i in prange(n):
        c = 0
        for ww in range(nw):
            if not far[cell[i], ww]:
                d = w_distance(walls, ww, t, x[i, 0], x[i, 1], x[i, 2])
                if d < r[i] + skin:
                    near[i, ww] = True
                    dist[i, ww] = d - r[i]
                    c += 1
        start[i + 1] = c
    for i in range(n):
        start[i + 1] += start[i]
    K = start[n]
    cw = np.empty(K, np.int64)
    gap = np.empty(K)
    key = np.full(K * S, -1, np.int64)
    hist = np.zeros((K * S, H))
    carry = o_w.shape[0] > 0
    mx = 0
    if carry:
        mx = max(o_ids.max(), ids.max())
    omap = np.full(mx + 1, -1, np.int64)
    if carry:
        for q in range(o_ids.shape[0]):
            omap[o_ids[q]] = q
    for i in prange(n):
        c = start[i]
        for ww in range(nw):
            if near[i, ww]:
                cw[c] = ww
                gap[c] = dist[i, ww]
                c += 1
        if not carry:
            continue
        oi = omap[ids[i]]
        if oi < 0:
            continue
        for c in range(start[i], start[i + 1]):
            for oc in range(o_start[oi], o_start[oi + 1]):
                if o_w[oc] == cw[c]:
                    for s in range(S):
                        key[c * S + s] = o_key[oc * S + s]
                        for h in range(H):
                            hist[c * S + s, h] = o_hist[oc * S + s, h]
                    break
    return start, cw, key, hist, gap


@njit(cache=True, inline="always")
def wall_particle(i, t, x, v, w, r, m, mat, f, tq, wc_start, wc_w, wkey, whist, wgap, walls, Pn, Pt, Pr, dt,
                  s_ov, s_n, s_vw, s_key, s_slot, xref, reach):
    """Contacts of particle i with its candidate walls, history slots matched by sub-key. A candidate whose gap at
    the build exceeds the particle's displacement since then plus ``reach`` (the walls' approach bound times the
    time since the build) is not in contact: its surface is not evaluated."""
    H = whist.shape[1]
    worst = 0.0
    e0 = x[i, 0] - xref[i, 0]
    e1 = x[i, 1] - xref[i, 1]
    e2 = x[i, 2] - xref[i, 2]
    closable = np.sqrt(e0 * e0 + e1 * e1 + e2 * e2) + reach + GAP_MARGIN
    for c in range(wc_start[i], wc_start[i + 1]):
        ww = wc_w[c]
        base = c * S
        nc = 0
        if wgap[c] <= closable and w_active(walls, ww, t):
            nc = w_contacts(walls, ww, t, x[i, 0], x[i, 1], x[i, 2], r[i], s_ov, s_n, s_vw, s_key)
            nc = min(nc, S)
        # match contacts to history slots by sub-key
        for q in range(nc):
            s_slot[q] = -1
            for s in range(S):
                if wkey[base + s] == s_key[q] and wkey[base + s] >= 0:
                    s_slot[q] = s
                    break
        # free the slots no longer in contact
        for s in range(S):
            if wkey[base + s] < 0:
                continue
            keep = False
            for q in range(nc):
                if s_slot[q] == s:
                    keep = True
            if not keep:
                wkey[base + s] = -1
                for h in range(H):
                    whist[base + s, h] = 0.0
        # new contacts take free slots (zero history)
        for q in range(nc):
            if s_slot[q] < 0:
                for s in range(S):
                    if wkey[base + s] < 0:
                        wkey[base + s] = s_key[q]
                        s_slot[q] = s
                        break
        if nc == 0:
            continue
        b = w_material(walls, ww)
        a = mat[i]
        for q in range(nc):
            d = s_ov[q]
            if d <= 0.0:
                continue
            rat = d / r[i]
            if rat > worst:
                worst = rat
            res = pair(Pn, Pt, Pr, a, b, d, r[i], m[i], r[i] - 0.5 * d, 0.0,
                       s_n[q, 0], s_n[q, 1], s_n[q, 2],
                       v[i, 0] - s_vw[q, 0], v[i, 1] - s_vw[q, 1], v[i, 2] - s_vw[q, 2],
                       w[i, 0], w[i, 1], w[i, 2], 0.0, 0.0, 0.0, whist, base + s_slot[q], dt)
            f[i, 0] += res[0]
            f[i, 1] += res[1]
            f[i, 2] += res[2]
            tq[i, 0] += res[3]
            tq[i, 1] += res[4]
            tq[i, 2] += res[5]
    return worst


@njit(cache=True)
def image(dz, L):
    if PERIODIC:
        return dz - L * np.floor(dz / L + 0.5)
    return dz


@njit(parallel=True, cache=True)
def pair_forces(x, v, w, r, m, mat, fbuf, tbuf, start, nbj, hist, chunks, Pn, Pt, Pr, dt, L, ovbuf, ovidx):
    nch = chunks.shape[0] - 1
    H = hist.shape[1]
    for c in prange(nch):
        fb = fbuf[c]        # all zero on entry: sum_forces clears every row it has read
        tb = tbuf[c]
        best = 0.0
        bi = -1
        for i in range(chunks[c], chunks[c + 1]):
            xi0 = x[i, 0]
            xi1 = x[i, 1]
            xi2 = x[i, 2]
            ri = r[i]
            for k in range(start[i], start[i + 1]):
                j = nbj[k]
                dx = xi0 - x[j, 0]
                dy = xi1 - x[j, 1]
                dz = image(xi2 - x[j, 2], L)
                rs = ri + r[j]
                d2 = dx * dx + dy * dy + dz * dz
                if d2 >= rs * rs:
                    for h in range(H):
                        hist[k, h] = 0.0
                    continue
                d = np.sqrt(d2)
                delta = rs - d
                inv = 1.0 / d
                nx = dx * inv
                ny = dy * inv
                nz = dz * inv
                rat = delta / min(ri, r[j])
                if rat > best:
                    best = rat
                    bi = i
                res = pair(Pn, Pt, Pr, mat[i], mat[j], delta, ri * r[j] / rs, m[i] * m[j] / (m[i] + m[j]),
                           ri - 0.5 * delta, r[j] - 0.5 * delta, nx, ny, nz,
                           v[i, 0] - v[j, 0], v[i, 1] - v[j, 1], v[i, 2] - v[j, 2],
                           w[i, 0], w[i, 1], w[i, 2], w[j, 0], w[j, 1], w[j, 2], hist, k, dt)
                fb[i, 0] += res[0]
                fb[i, 1] += res[1]
                fb[i, 2] += res[2]
                fb[j, 0] -= res[0]
                fb[j, 1] -= res[1]
                fb[j, 2] -= res[2]
                tb[i, 0] += res[3]
                tb[i, 1] += res[4]
                tb[i, 2] += res[5]
                tb[j, 0] += res[6]
                tb[j, 1] += res[7]
                tb[j, 2] += res[8]
        ovbuf[c] = best
        ovidx[c] = bi


@njit(parallel=True, cache=True)
def sum_forces(t, x, v, w, r, m, mat, f, tq, fbuf, tbuf, gx, gy, gz, wc_start, wc_w, wkey, whist, wgap, walls,
               Pn, Pt, Pr, dt, wov, wovidx, inertia, kick_dt, xref, reach):
    """F = m g + Σ chunk buffers (each row cleared once read) + wall contacts; then, if kick_dt > 0, the closing
    half kick of velocity Verlet."""
    n = x.shape[0]
    nch = fbuf.shape[0]
    for c in prange(nch):
        s_ov = np.zeros(S)
        s_n = np.zeros((S, 3))
        s_vw = np.zeros((S, 3))
        s_key = np.zeros(S, np.int64)
        s_slot = np.zeros(S, np.int64)
        best = 0.0
        bi = -1
        for i in range((n * c) // nch, (n * (c + 1)) // nch):
            a0 = m[i] * gx
            a1 = m[i] * gy
            a2 = m[i] * gz
            b0 = 0.0
            b1 = 0.0
            b2 = 0.0
            for q in range(nch):        # read and clear (the next pair_forces accumulates into zeros)
                a0 += fbuf[q, i, 0]
                a1 += fbuf[q, i, 1]
                a2 += fbuf[q, i, 2]
                b0 += tbuf[q, i, 0]
                b1 += tbuf[q, i, 1]
                b2 += tbuf[q, i, 2]
                fbuf[q, i, 0] = 0.0
                fbuf[q, i, 1] = 0.0
                fbuf[q, i, 2] = 0.0
                tbuf[q, i, 0] = 0.0
                tbuf[q, i, 1] = 0.0
                tbuf[q, i, 2] = 0.0
            f[i, 0] = a0
            f[i, 1] = a1
            f[i, 2] = a2
            tq[i, 0] = b0
            tq[i, 1] = b1
            tq[i, 2] = b2
            if wc_start[i + 1] > wc_start[i]:
                rat = wall_particle(i, t, x, v, w, r, m, mat, f, tq, wc_start, wc_w, wkey, whist, wgap, walls,
                                    Pn, Pt, Pr, dt, s_ov, s_n, s_vw, s_key, s_slot, xref, reach)
                if rat > best:
                    best = rat
                    bi = i
            if kick_dt > 0.0:
                im = 0.5 * kick_dt / m[i]
                ii = 0.5 * kick_dt / inertia[i]
                v[i, 0] += im * f[i, 0]
                v[i, 1] += im * f[i, 1]
                v[i, 2] += im * f[i, 2]
                w[i, 0] += ii * tq[i, 0]
                w[i, 1] += ii * tq[i, 1]
                w[i, 2] += ii * tq[i, 2]
        wov[c] = best
        wovidx[c] = bi


@njit(cache=True)
def forces(t, S_, NB, WC, P, walls, gx, gy, gz, dt, L, fbuf, tbuf, ovbuf, ovidx, kick_dt=0.0, reach=NO_BOUND):
    """Forces and torques at time t into f, tq (then the half kick if kick_dt > 0); returns
    (largest overlap / radius, its particle). ``reach``: bound (m) of the walls' approach since the last build
    (the default evaluates every wall candidate)."""
    x, v, w, f, tq, r, m, inertia, mat, ids, xref = S_
    start, nbj, hist, chunks = NB
    wc_start, wc_w, wkey, whist, wgap = WC
    Pn, Pt, Pr = P
    pair_forces(x, v, w, r, m, mat, fbuf, tbuf, start, nbj, hist, chunks, Pn, Pt, Pr, dt, L,
                ovbuf[0], ovidx[0])
    sum_forces(t, x, v, w, r, m, mat, f, tq, fbuf, tbuf, gx, gy, gz, wc_start, wc_w, wkey, whist, wgap, walls,
               Pn, Pt, Pr, dt, ovbuf[1], ovidx[1], inertia, kick_dt, xref, reach)
    best = 0.0
    bi = -1
    for a in range(2):
        for c in range(ovbuf.shape[1]):
            if ovbuf[a, c] > best:
                best = ovbuf[a, c]
                bi = ovidx[a, c]
    return best, bi


@njit(cache=True)
def rebuild(t, S_, NB, WC, walls, nw, skin, L, z0, nch, old_ids):
    """Wrap the periodic axis, rebuild pair and wall lists (history transferred), reset the reference."""
    x, v, w, f, tq, r, m, inertia, mat, ids, xref = S_
    start, nbj, hist, chunks = NB
    wc_start, wc_w, wkey, whist, wgap = WC
    n = x.shape[0]
    if PERIODIC:
        for i in range(n):
            x[i, 2] -= L * np.floor((x[i, 2] - z0) / L)
    nstart, nj, nh = build_pairs(x, r, ids, skin, PERIODIC, L, z0, start, nbj, hist, old_ids)
    ws, ww, wk, wh, wg = build_walls(x, r, ids, walls, nw, t, skin, wc_start, wc_w, wkey, whist, old_ids,
                                     whist.shape[1])
    for i in range(n):
        xref[i, 0] = x[i, 0]
        xref[i, 1] = x[i, 1]
        xref[i, 2] = x[i, 2]
    return (nstart, nj, nh, split_chunks(nstart, nch)), (ws, ww, wk, wh, wg)


@njit(parallel=True, cache=True)
def kick_drift(x, v, w, f, tq, m, inertia, xref, dt, dmax):
    """Opening half kick and drift; dmax[c] = the two largest squared displacements since the build in chunk c."""
    n = x.shape[0]
    nch = dmax.shape[0]
    h = 0.5 * dt
    for c in prange(nch):
        best = 0.0
        second = 0.0
        for i in range((n * c) // nch, (n * (c + 1)) // nch):
            im = h / m[i]
            ii = h / inertia[i]
            v[i, 0] += im * f[i, 0]
            v[i, 1] += im * f[i, 1]
            v[i, 2] += im * f[i, 2]
            w[i, 0] += ii * tq[i, 0]
            w[i, 1] += ii * tq[i, 1]
            w[i, 2] += ii * tq[i, 2]
            x[i, 0] += dt * v[i, 0]
            x[i, 1] += dt * v[i, 1]
            x[i, 2] += dt * v[i, 2]
            d0 = x[i, 0] - xref[i, 0]
            d1 = x[i, 1] - xref[i, 1]
            d2 = x[i, 2] - xref[i, 2]
            dd = d0 * d0 + d1 * d1 + d2 * d2
            if dd > best:
                second = best
                best = dd
            elif dd > second:
                second = dd
        dmax[c, 0] = best
        dmax[c, 1] = second


@njit(cache=True)
def largest_two(dmax):
    """The two largest displacements (m) over all chunks, from their squared per-chunk top two."""
    a = 0.0
    b = 0.0
    for c in range(dmax.shape[0]):
        for k in range(2):
            d = dmax[c, k]
            if d > a:
                b = a
                a = d
            elif d > b:
                b = d
    return np.sqrt(a), np.sqrt(b)


@njit(cache=True)
def first_bad(a):
    for i in range(a.shape[0]):
        for d in range(a.shape[1]):
            if not np.isfinite(a[i, d]):
                return i
    return -1


@njit(cache=True)
def advance(nsteps, step0, dt, S_, NB, WC, P, walls, nw, gx, gy, gz, skin, L, z0, wall_speed, t_build,
            max_overlap, check_every, fbuf, tbuf, ovbuf, ovidx, dmax, stats):
    """Run up to ``nsteps`` steps from step ``step0`` (t = step dt, independent of how a run is chunked). Returns (status, steps done, particle, value, NB, WC, t_build).

    ``stats`` (int64 array) counts [rebuilds, steps]; status STATUS_OVERLAP / STATUS_NONFINITE stop the loop
    after the offending step (particle index and the overlap ratio / −1 returned).
    """
    x, v, w, f, tq, r, m, inertia, mat, ids, xref = S_
    nch = fbuf.shape[0]
    for s in range(nsteps):
        t = (step0 + s + 1) * dt
        kick_drift(x, v, w, f, tq, m, inertia, xref, dt, dmax)
        d1, d2 = largest_two(dmax)
        if d1 + d2 > skin or d1 + wall_speed * (t - t_build) > skin:
            NB, WC = rebuild(t, S_, NB, WC, walls, nw, skin, L, z0, nch, ids)
            t_build = t
            stats[0] += 1
        worst, wi = forces(t, S_, NB, WC, P, walls, gx, gy, gz, dt, L, fbuf, tbuf, ovbuf, ovidx, dt,
                           wall_speed * (t - t_build))
        stats[1] += 1
        if worst > max_overlap:
            return STATUS_OVERLAP, s + 1, wi, worst, NB, WC, t_build
        if (s + 1) % check_every == 0 or s == nsteps - 1:
            for a in (x, v, w, f):
                bi = first_bad(a)
                if bi >= 0:
                    return STATUS_NONFINITE, s + 1, bi, -1.0, NB, WC, t_build
    return STATUS_OK, nsteps, -1, 0.0, NB, WC, t_build
