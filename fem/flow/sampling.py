"""Point evaluation of dolfinx functions that gives the same numbers on any number of MPI ranks.

Each rank evaluates the points that fall in its owned cells; values are summed over ranks and divided by the number
of ranks that found each point (a point on a partition face is found twice; the field is continuous there).
"""
from __future__ import annotations

import numpy as np

__all__ = ["PointSampler", "SamplingError"]


class SamplingError(ValueError):
    """A sample point lies outside the mesh."""


class PointSampler:
    def __init__(self, mesh, points: np.ndarray, what: str = "points"):
        import dolfinx.geometry as dg

        self.mesh = mesh
        self.points = np.ascontiguousarray(np.asarray(points, float).reshape(-1, 3))
        self.comm = mesh.comm
        tdim = mesh.topology.dim
        n_owned = mesh.topology.index_map(tdim).size_local
        tree = dg.bb_tree(mesh, tdim, entities=np.arange(n_owned, dtype=np.int32), padding=1e-12)
        cand = dg.compute_collisions_points(tree, self.points)
        coll = dg.compute_colliding_cells(mesh, cand, self.points)
        idx, cells = [], []
        for i in range(len(self.points)):
            c = coll.links(i)
            if len(c):
                idx.append(i)
                cells.append(c[0])
        self.idx = np.asarray(idx, dtype=np.int64)
        self.cells = np.asarray(cells, dtype=np.int32)
        found = np.zeros(len(self.points))
        found[self.idx] = 1.0
        self.count = self.comm.allreduce(found)
        if np.any(self.count == 0):
            bad = self.points[self.count == 0][:3]
            raise SamplingError(f"{what}: {int(np.sum(self.count == 0))} sample point(s) outside the mesh, e.g. {bad}")

    def __call__(self, f) -> np.ndarray:
        """Values of the Function ``f`` at the points, shape (n,) or (n, value_size), identical on all ranks."""
        vs = int(np.prod(f.function_space.value_shape)) if f.function_space.value_shape else 1
        out = np.zeros((len(self.points), vs))
        if len(self.idx):
            out[self.idx] = f.eval(self.points[self.idx], self.cells).reshape(len(self.idx), vs)
        out = self.comm.allreduce(out) / self.count[:, None]
        return out[:, 0] if vs == 1 else out
