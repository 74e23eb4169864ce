"""Compile-time preparation of a triangle mesh wall: vertex merging, smooth patches, and the uniform triangle grid.

* Vertices closer than ``tol`` (default 1e-9 of the mesh size) are merged, so adjacency is topological.
* Degenerate triangles (area below tol²) are dropped.
* Smooth patches: triangles joined across shared edges whose normals differ by less than ``patch_angle``
  (orientation-free, |n1·n2| > cos angle), connected components via scipy.sparse.csgraph.
* Grid: cubic cells of size h over the mesh box padded by one cell; each triangle is listed in every cell its
  bounding box overlaps (CSR), ``cell_lo`` the first cell (i, j, k) of each triangle's range; ``cell_far`` is the chessboard distance of each cell to the nearest occupied cell.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from .layout import WallInputError

__all__ = ["prepare_mesh", "PreparedMesh"]


class PreparedMesh:
    """Arrays of one prepared mesh (local vertex ids; the compiler offsets them)."""

    def __init__(self, vertices, faces, patch, lo, hi, h, dims, cell_start, cell_items, cell_far, cell_lo):
        self.vertices = vertices
        self.faces = faces
        self.patch = patch
        self.lo = lo
        self.hi = hi
        self.h = h
        self.dims = dims
        self.cell_start = cell_start
        self.cell_items = cell_items
        self.cell_far = cell_far
        self.cell_lo = cell_lo


@njit(cache=True)
def _grid_fill(tri_lo, tri_hi, glo, h, nx, ny, nz):
    ntri = tri_lo.shape[0]
    ncell = nx * ny * nz
    count = np.zeros(ncell + 1, np.int64)
    rng = np.empty((ntri, 6), np.int64)
    for t in range(ntri):
        i0 = min(max(int(math.floor((tri_lo[t, 0] - glo[0]) / h)), 0), nx - 1)
        i1 = min(max(int(math.floor((tri_hi[t, 0] - glo[0]) / h)), 0), nx - 1)
        j0 = min(max(int(math.floor((tri_lo[t, 1] - glo[1]) / h)), 0), ny - 1)
        j1 = min(max(int(math.floor((tri_hi[t, 1] - glo[1]) / h)), 0), ny - 1)
        k0 = min(max(int(math.floor((tri_lo[t, 2] - glo[2]) / h)), 0), nz - 1)
        k1 = min(max(int(math.floor((tri_hi[t, 2] - glo[2]) / h)), 0), nz - 1)
        rng[t, 0], rng[t, 1], rng[t, 2], rng[t, 3], rng[t, 4], rng[t, 5] = i0, i1, j0, j1, k0, k1
        for k in range(k0, k1 + 1):
            for j in range(j0, j1 + 1):
                for i in range(i0, i1 + 1):
                    count[i + nx * (j + ny * k) + 1] += 1
    start = np.cumsum(count)
    fill = start[:-1].copy()
    items = np.empty(start[-1], np.int64)
    for t in range(ntri):
        for k in range(rng[t, 4], rng[t, 5] + 1):
            for j in range(rng[t, 2], rng[t, 3] + 1):
                for i in range(rng[t, 0], rng[t, 1] + 1):
                    c = i + nx * (j + ny * k)
                    items[fill[c]] = t
                    fill[c] += 1
    return start, items, rng[:, 0::2].copy()


def prepare_mesh(vertices, faces, *, cell_size=None, patch_angle_deg=30.0, tol=None, max_cells=4_000_000):
    """Merge, clean and grid a triangle mesh; returns a :class:`PreparedMesh` (SI lengths)."""
    V = np.asarray(vertices, dtype=float)
    F = np.asarray(faces)
    if V.ndim != 2 or V.shape[1] != 3 or V.shape[0] < 3 or not np.all(np.isfinite(V)):
        raise WallInputError(f"mesh vertices: shape {V.shape}, need (n >= 3, 3) finite coordinates in m")
    if F.ndim != 2 or F.shape[1] != 3 or F.shape[0] < 1 or not np.issubdtype(F.dtype, np.integer):
        raise WallInputError(f"mesh faces: shape {F.shape} dtype {F.dtype}, need (n >= 1, 3) integer vertex indices")
    if F.min() < 0 or F.max() >= V.shape[0]:
        raise WallInputError(f"mesh faces: vertex index range [{F.min()}, {F.max()}] outside 0..{V.shape[0] - 1}")
    size = float(np.max(V.max(0) - V.min(0)))
    if not size > 0:
        raise WallInputError("mesh vertices: all vertices coincide")
    tol = 1e-9 * size if tol is None else float(tol)
    key = np.round((V - V.min(0)) / tol).astype(np.int64)
    _, first, inverse = np.unique(key, axis=0, return_index=True, return_inverse=True)
    inverse = inverse.reshape(-1)
    Vm = V[first]
    Fm = inverse[F]
    X = Vm[Fm]
    cr = np.cross(X[:, 1] - X[:, 0], X[:, 2] - X[:, 0])
    area2 = np.linalg.norm(cr, axis=1)
    good = (area2 > tol * tol) & (Fm[:, 0] != Fm[:, 1]) & (Fm[:, 1] != Fm[:, 2]) & (Fm[:, 0] != Fm[:, 2])
    Fm = Fm[good]
    if Fm.shape[0] == 0:
        raise WallInputError("mesh faces: every triangle is degenerate (zero area)")
    X = Vm[Fm]
    nrm = cr[good] / area2[good, None]
    ntri = Fm.shape[0]
    # smooth patches across edges
    e = np.concatenate([Fm[:, [0, 1]], Fm[:, [1, 2]], Fm[:, [2, 0]]])
    e.sort(axis=1)
    owner = np.tile(np.arange(ntri), 3)
    order = np.lexsort((e[:, 1], e[:, 0]))
    es = e[order]
    same = np.all(es[1:] == es[:-1], axis=1)
    a = owner[order][:-1][same]
    b = owner[order][1:][same]
    cosang = np.abs(np.einsum("ij,ij->i", nrm[a], nrm[b]))
    keep = cosang > math.cos(math.radians(patch_angle_deg))
    G = coo_matrix((np.ones(int(keep.sum())), (a[keep], b[keep])), shape=(ntri, ntri))
    _, patch = connected_components(G, directed=False)
    # grid
    lo = X.reshape(-1, 3).min(0)
    hi = X.reshape(-1, 3).max(0)
    if cell_size is None:
        edge = np.linalg.norm(X[:, 1] - X[:, 0], axis=1)
        h = float(np.median(edge))
    else:
        h = float(cell_size)
        if not (h > 0 and math.isfinite(h)):
            raise WallInputError(f"mesh cell_size = {cell_size!r}, must be a positive length in m")
    ext = hi - lo
    while True:
        dims = np.maximum(np.ceil(ext / h).astype(np.int64) + 2, 1)
        if int(np.prod(dims)) <= max_cells:
            break
        h *= 1.25
    glo = lo - h
    start, items, cell_lo = _grid_fill(X.min(1), X.max(1), glo, h, int(dims[0]), int(dims[1]), int(dims[2]))
    occupied = (np.diff(start) > 0).reshape(dims[2], dims[1], dims[0])
    far = ndimage.distance_transform_cdt(~occupied, metric="chessboard").astype(np.int64)
    return PreparedMesh(Vm, Fm.astype(np.int64), patch.astype(np.int64), lo, hi, h, dims, start, items,
                        far.reshape(-1), cell_lo)
