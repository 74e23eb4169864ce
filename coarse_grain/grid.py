"""Where the fields are evaluated: a regular planar grid of nodes (thesis 3.3.1, eq. 3.10).

A plane through ``origin`` (m) spanned by the orthonormal in-plane axes ``e1`` (→ index x) and ``e2``
(→ index y), normal n = e1 × e2. Nodes sit strictly inside a rectangle of side lengths (l_x, l_y)
centred on the origin, with spacing dx = l_x/(N_X + 1), dy = l_y/(N_Y + 1) (the thesis' rule, so no
node lies on the rectangle edge):

    u_i = −l_x/2 + (i + 1) dx,  i = 0 … N_X − 1;     v_k = −l_y/2 + (k + 1) dy,  k = 0 … N_Y − 1.

Node world position: origin + u_i e1 + v_k e2. Arrays over nodes are indexed [y, x] (contract order).
The default is the thesis grid: 39 × 25 nodes on a 5 cm square at z1 = 0.15 m, normal +z
(dx = 1.25 mm, dy ≈ 1.92 mm).

Eq. 3.10 (resolution and wall clearance): max(dx, dy) < Δ < w/2 − l/2 − max(r_j), checked by
``check_width``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["PlaneGrid", "GridError", "check_width", "thesis_grid"]


class GridError(ValueError):
    """Bad grid parameters or a violated eq. 3.10."""


def _unit(v, name):
    a = np.asarray(v, dtype=float).reshape(3)
    n = float(np.linalg.norm(a))
    if not (n > 0.0 and math.isfinite(n)):
        raise GridError(f"{name}={list(a)} must be a finite non-zero 3-vector")
    return a / n


@dataclass(frozen=True)
class PlaneGrid:
    """Regular planar grid (see module docstring). Lengths in m."""

    length_x: float = 0.05
    length_y: float = 0.05
    n_x: int = 39
    n_y: int = 25
    origin: tuple = (0.0, 0.0, 0.15)
    e1: tuple = (1.0, 0.0, 0.0)
    e2: tuple = (0.0, 1.0, 0.0)
    _axes: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        for name in ("length_x", "length_y"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise GridError(f"{name}={v!r} must be a finite positive length in m")
        for name in ("n_x", "n_y"):
            v = getattr(self, name)
            if not (isinstance(v, (int, np.integer)) and v >= 1):
                raise GridError(f"{name}={v!r} must be an integer ≥ 1 (number of nodes)")
        o = np.asarray(self.origin, dtype=float)
        if o.shape != (3,) or not np.all(np.isfinite(o)):
            raise GridError(f"origin={self.origin!r} must be a finite 3-vector in m")
        a = _unit(self.e1, "e1")
        b = _unit(self.e2, "e2")
        if abs(float(a @ b)) > 1e-9:
            raise GridError(f"e1={self.e1!r} and e2={self.e2!r} must be orthogonal (e1·e2 = {a @ b:.3g})")
        object.__setattr__(self, "_axes", np.stack([a, b, np.cross(a, b)]))

    # -- geometry -------------------------------------------------------------------------------
    @property
    def dx(self) -> float:
        return self.length_x / (self.n_x + 1)

    @property
    def dy(self) -> float:
        return self.length_y / (self.n_y + 1)

    @property
    def u(self) -> np.ndarray:
        """In-plane node coordinates along e1 (m), shape (n_x,)."""
        return -0.5 * self.length_x + self.dx * np.arange(1, self.n_x + 1)

    @property
    def v(self) -> np.ndarray:
        """In-plane node coordinates along e2 (m), shape (n_y,)."""
        return -0.5 * self.length_y + self.dy * np.arange(1, self.n_y + 1)

    @property
    def normal(self) -> np.ndarray:
        return self._axes[2].copy()

    @property
    def axes(self) -> np.ndarray:
        """Rows e1, e2, n."""
        return self._axes.copy()

    @property
    def is_z_plane(self) -> bool:
        """True when e1 = x̂, e2 = ŷ (the contract's x, y, z_plane description applies)."""
        return bool(np.allclose(self._axes, np.eye(3)))

    @property
    def x(self) -> np.ndarray:
        """World x of the nodes for a z-normal grid (contract axis x)."""
        return self.origin[0] + self.u

    @property
    def y(self) -> np.ndarray:
        return self.origin[1] + self.v

    @property
    def z_plane(self) -> float:
        return float(self.origin[2])

    def node_positions(self) -> np.ndarray:
        """World positions of all nodes, shape (n_y, n_x, 3)."""
        uu, vv = np.meshgrid(self.u, self.v)
        return (np.asarray(self.origin, float) + uu[..., None] * self._axes[0] + vv[..., None] * self._axes[1])

    def to_plane(self, position: np.ndarray) -> np.ndarray:
        """World positions (n, 3) → plane coordinates (u, v, w), w = signed distance along the normal."""
        return (np.asarray(position, float) - np.asarray(self.origin, float)) @ self._axes.T

    def vectors_to_world(self, vec_plane: np.ndarray) -> np.ndarray:
        return np.asarray(vec_plane) @ self._axes


def thesis_grid(z_plane: float = 0.15) -> PlaneGrid:
    """39 × 25 nodes on a 5 cm square centred on the axis at ``z_plane`` (thesis 3.3.1)."""
    return PlaneGrid(origin=(0.0, 0.0, float(z_plane)))


def check_width(grid: PlaneGrid, width: float, chamber_width: float | None = None,
                max_radius: float = 0.0) -> None:
    """Eq. 3.10: max(dx, dy) < Δ < w/2 − l/2 − max(r_j); raises GridError naming both sides.

    ``chamber_width`` w (m) of the square section the grid sits in; ``None`` skips the right-hand side
    (a plane with no side walls). l is the larger grid side.
    """
    if not (isinstance(width, (int, float)) and math.isfinite(width) and width > 0):
        raise GridError(f"width Δ={width!r} must be a finite positive length in m")
    h = max(grid.dx, grid.dy)
    if not h < width:
        raise GridError(
            f"eq. 3.10 violated: max(dx, dy) = {h:.6g} m must be < Δ = {width:.6g} m "
            f"(refine the grid: more nodes, or a wider kernel)")
    if chamber_width is not None:
        l = max(grid.length_x, grid.length_y)
        rhs = 0.5 * chamber_width - 0.5 * l - max_radius
        if not width < rhs:
            raise GridError(
                f"eq. 3.10 violated: Δ = {width:.6g} m must be < w/2 − l/2 − max(r_j) = "
                f"{chamber_width:.6g}/2 − {l:.6g}/2 − {max_radius:.6g} = {rhs:.6g} m "
                f"(a smaller grid side l or a smaller Δ)")
