"""Triangle-mesh wall (STL): contact of a sphere with a triangle soup, one contact per touching surface region.

For every triangle near the centre p (from a uniform grid built at compile time) the exact closest point q_T is
computed (face, edge or vertex; Ericson, Real-Time Collision Detection, 5.1.5). Triangles with |p − q_T| < r touch.
Two touching triangles belong to the same contact region when they share an edge whose segment lies within the sphere
(distance from p to the edge < r), or a vertex inside the sphere. Each region gives one contact, at its nearest
point: overlap δ = r − min_T |p − q_T| (m), normal n = (p − q)/|p − q|. So a sphere crossing a shared edge or vertex
(of a flat or convex surface: the shared feature is the nearest point, within the sphere) feels one continuous contact,
never two, and a sphere in a concave corner (edge outside the sphere) feels one contact per face. For a faceted
concave surface the merge is jump-free while the facet angle α obeys α < sqrt(2 δ / r) (the edge is inside the sphere
before the neighbour facet's contact can start); coarser facets make a real second contact appear at a finite depth.
Thin shells are two-sided (the normal always points from the nearest point to the centre).

History key: the smooth-patch id of the triangle giving the nearest point. Patches are the connected sets of
triangles joined across edges whose dihedral angle is below 30° (built at compile time), so a sphere sliding across
the edges of a smooth, finely meshed surface keeps its tangential history; crossing a sharp edge starts a new one.
A second region of the same patch in one call gets key + 2^20 k.

``mesh_distance`` is a lower bound: max(distance to the mesh box, min(h, exact distance to the triangles of the
3x3x3 cells around p), (c − 1) h) with h the cell size and c the Chebyshev cell distance to the nearest occupied cell.
"""
import math

import numpy as np
from numba import njit

__all__ = ["closest_point_triangle", "mesh_contacts", "mesh_distance", "MAX_TOUCH"]

MAX_TOUCH = 256
_KEY_STRIDE = 1 << 20


@njit(cache=True, inline="always")
def closest_point_triangle(px, py, pz, T):
    """Closest point of the triangle T (3x3 array of vertices) to p."""
    ax, ay, az = T[0, 0], T[0, 1], T[0, 2]
    bx, by, bz = T[1, 0], T[1, 1], T[1, 2]
    cx, cy, cz = T[2, 0], T[2, 1], T[2, 2]
    abx, aby, abz = bx - ax, by - ay, bz - az
    acx, acy, acz = cx - ax, cy - ay, cz - az
    apx, apy, apz = px - ax, py - ay, pz - az
    d1 = abx * apx + aby * apy + abz * apz
    d2 = acx * apx + acy * apy + acz * apz
    if d1 <= 0.0 and d2 <= 0.0:
        return ax, ay, az
    bpx, bpy, bpz = px - bx, py - by, pz - bz
    d3 = abx * bpx + aby * bpy + abz * bpz
    d4 = acx * bpx + acy * bpy + acz * bpz
    if d3 >= 0.0 and d4 <= d3:
        return bx, by, bz
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return ax + v * abx, ay + v * aby, az + v * abz
    cpx, cpy, cpz = px - cx, py - cy, pz - cz
    d5 = abx * cpx + aby * cpy + abz * cpz
    d6 = acx * cpx + acy * cpy + acz * cpz
    if d6 >= 0.0 and d5 <= d6:
        return cx, cy, cz
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return ax + w * acx, ay + w * acy, az + w * acz
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and (d4 - d3) >= 0.0 and (d5 - d6) >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return bx + w * (cx - bx), by + w * (cy - by), bz + w * (cz - bz)
    den = 1.0 / (va + vb + vc)
    v = vb * den
    w = vc * den
    return ax + abx * v + acx * w, ay + aby * v + acy * w, az + abz * v + acz * w


@njit(cache=True, inline="always")
def _seg_dist2(px, py, pz, ax, ay, az, bx, by, bz):
    ex, ey, ez = bx - ax, by - ay, bz - az
    L2 = ex * ex + ey * ey + ez * ez
    t = 0.0
    if L2 > 0.0:
        t = ((px - ax) * ex + (py - ay) * ey + (pz - az) * ez) / L2
        t = min(max(t, 0.0), 1.0)
    dx = px - ax - t * ex
    dy = py - ay - t * ey
    dz = pz - az - t * ez
    return dx * dx + dy * dy + dz * dz


@njit(cache=True, inline="always")
def _find(parent, i):
    while parent[i] != i:
        parent[i] = parent[parent[i]]
        i = parent[i]
    return i


@njit(cache=True, inline="always")
def _cell_range(W, m, px, py, pz, reach):
    h = W.grid_h[m]
    i0 = int(math.floor((px - reach - W.grid_lo[m, 0]) / h))
    i1 = int(math.floor((px + reach - W.grid_lo[m, 0]) / h))
    j0 = int(math.floor((py - reach - W.grid_lo[m, 1]) / h))
    j1 = int(math.floor((py + reach - W.grid_lo[m, 1]) / h))
    k0 = int(math.floor((pz - reach - W.grid_lo[m, 2]) / h))
    k1 = int(math.floor((pz + reach - W.grid_lo[m, 2]) / h))
    nx, ny, nz = W.grid_n[m, 0], W.grid_n[m, 1], W.grid_n[m, 2]
    return (max(i0, 0), min(i1, nx - 1), max(j0, 0), min(j1, ny - 1), max(k0, 0), min(k1, nz - 1))


@njit(cache=True)
def mesh_contacts(W, m, px, py, pz, r, out_overlap, out_normal, out_key):
    """Contacts (body frame) of the sphere (p, r) with mesh m; see the module docstring. Returns their number."""
    cap = out_overlap.shape[0]
    if cap == 0:
        return 0
    if (px + r < W.mesh_lo[m, 0] or px - r > W.mesh_hi[m, 0] or py + r < W.mesh_lo[m, 1]
            or py - r > W.mesh_hi[m, 1] or pz + r < W.mesh_lo[m, 2] or pz - r > W.mesh_hi[m, 2]):
        return 0
    i0, i1, j0, j1, k0, k1 = _cell_range(W, m, px, py, pz, r)
    nx, ny = W.grid_n[m, 0], W.grid_n[m, 1]
    base = W.grid_c0[m] + m
    r2 = r * r
    ibuf = np.empty((3, MAX_TOUCH), np.int64)   # rows: triangle id, union-find parent, region's nearest member
    tid = ibuf[0]
    tq = np.empty((MAX_TOUCH, 4), np.float64)
    nt = 0
    for k in range(k0, k1 + 1):
        for j in range(j0, j1 + 1):
            for i in range(i0, i1 + 1):
                g = base + i + nx * (j + ny * k)
                for it in range(W.cell_start[g], W.cell_start[g + 1]):
                    tri = W.cell_items[it]
                    # visit each triangle once: in the first cell of (its cell range ∩ the query range)
                    if (i != max(W.tri_cell0[tri, 0], i0) or j != max(W.tri_cell0[tri, 1], j0)
                            or k != max(W.tri_cell0[tri, 2], k0)):
                        continue
                    qx, qy, qz = closest_point_triangle(px, py, pz, W.tri_x[tri])
                    d2 = (px - qx) ** 2 + (py - qy) ** 2 + (pz - qz) ** 2
                    if not (d2 < r2):  # also skips NaN
                        continue
                    slot = nt
                    if nt == MAX_TOUCH:
                        slot = 0
                        for a in range(1, nt):
                            if tq[a, 3] > tq[slot, 3]:
                                slot = a
                        if d2 >= tq[slot, 3]:
                            continue
                    else:
                        nt += 1
                    tid[slot] = tri
                    tq[slot, 0] = qx
                    tq[slot, 1] = qy
                    tq[slot, 2] = qz
                    tq[slot, 3] = d2
    if nt == 0:
        return 0
    parent = ibuf[1]
    for a in range(nt):
        parent[a] = a
    V = W.tri_v
    X = W.tri_x
    for a in range(nt):
        ta = tid[a]
        for b in range(a + 1, nt):
            tb = tid[b]
            nsh = 0
            sa0 = -1
            sa1 = -1
            for ia in range(3):
                for ib in range(3):
                    if V[ta, ia] == V[tb, ib]:
                        if nsh == 0:
                            sa0 = ia
                        else:
                            sa1 = ia
                        nsh += 1
            if nsh == 0:
                continue
            if nsh == 1:
                joined = ((px - X[ta, sa0, 0]) ** 2 + (py - X[ta, sa0, 1]) ** 2 + (pz - X[ta, sa0, 2]) ** 2) < r2
            else:
                joined = _seg_dist2(px, py, pz, X[ta, sa0, 0], X[ta, sa0, 1], X[ta, sa0, 2],
                                    X[ta, sa1, 0], X[ta, sa1, 1], X[ta, sa1, 2]) < r2
            if joined:
                ra = _find(parent, a)
                rb = _find(parent, b)
                if ra != rb:
                    parent[max(ra, rb)] = min(ra, rb)
    # nearest member of each region
    best = ibuf[2]
    for a in range(nt):
        best[a] = -1
    for a in range(nt):
        ra = _find(parent, a)
        if best[ra] < 0 or tq[a, 3] < tq[best[ra], 3]:
            best[ra] = a
    n = 0
    for ra in range(nt):
        a = best[ra]
        if a < 0:
            continue
        d = math.sqrt(tq[a, 3])
        if d > 0.0:
            ux = (px - tq[a, 0]) / d
            uy = (py - tq[a, 1]) / d
            uz = (pz - tq[a, 2]) / d
        else:
            T = X[tid[a]]
            e1x, e1y, e1z = T[1, 0] - T[0, 0], T[1, 1] - T[0, 1], T[1, 2] - T[0, 2]
            e2x, e2y, e2z = T[2, 0] - T[0, 0], T[2, 1] - T[0, 1], T[2, 2] - T[0, 2]
            ux, uy, uz = e1y * e2z - e1z * e2y, e1z * e2x - e1x * e2z, e1x * e2y - e1y * e2x
            L = math.sqrt(ux * ux + uy * uy + uz * uz)
            ux /= L
            uy /= L
            uz /= L
        key = W.tri_patch[tid[a]]
        for c in range(n):
            if out_key[c] == key:
                key += _KEY_STRIDE
        slot = n
        if n == cap:
            slot = 0
            for c in range(1, n):
                if out_overlap[c] < out_overlap[slot]:
                    slot = c
            if r - d <= out_overlap[slot]:
                continue
        else:
            n += 1
        out_overlap[slot] = r - d
        out_normal[slot, 0] = ux
        out_normal[slot, 1] = uy
        out_normal[slot, 2] = uz
        out_key[slot] = key
    return n


@njit(cache=True)
def mesh_distance(W, m, px, py, pz):
    """Lower bound (m) of the distance from p (body frame) to mesh m."""
    ex = max(W.mesh_lo[m, 0] - px, 0.0, px - W.mesh_hi[m, 0])
    ey = max(W.mesh_lo[m, 1] - py, 0.0, py - W.mesh_hi[m, 1])
    ez = max(W.mesh_lo[m, 2] - pz, 0.0, pz - W.mesh_hi[m, 2])
    dbox = math.sqrt(ex * ex + ey * ey + ez * ez)
    h = W.grid_h[m]
    nx, ny, nz = W.grid_n[m, 0], W.grid_n[m, 1], W.grid_n[m, 2]
    ci = int(math.floor((px - W.grid_lo[m, 0]) / h))
    cj = int(math.floor((py - W.grid_lo[m, 1]) / h))
    ck = int(math.floor((pz - W.grid_lo[m, 2]) / h))
    if ci < 0 or cj < 0 or ck < 0 or ci >= nx or cj >= ny or ck >= nz:
        return dbox
    far = W.cell_far[W.grid_c0[m] + ci + nx * (cj + ny * ck)]
    if far >= 2:
        return max(dbox, (far - 1) * h)
    best2 = h * h
    base = W.grid_c0[m] + m
    for k in range(max(ck - 1, 0), min(ck + 1, nz - 1) + 1):
        for j in range(max(cj - 1, 0), min(cj + 1, ny - 1) + 1):
            for i in range(max(ci - 1, 0), min(ci + 1, nx - 1) + 1):
                g = base + i + nx * (j + ny * k)
                for it in range(W.cell_start[g], W.cell_start[g + 1]):
                    qx, qy, qz = closest_point_triangle(px, py, pz, W.tri_x[W.cell_items[it]])
                    d2 = (px - qx) ** 2 + (py - qy) ** 2 + (pz - qz) ** 2
                    if d2 < best2:
                        best2 = d2
    return max(dbox, math.sqrt(best2))
