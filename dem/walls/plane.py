"""Infinite plane wall: the half-space z >= 0 of the wall frame is the particle side.

Signed distance of a centre at local height z (m): d = z (negative once the centre has crossed the plane);
normal n = +a (the plane normal, pointing to the particle side). Overlap δ = r − d when d < r.
"""
from numba import njit

__all__ = ["plane_closest"]


@njit(cache=True, inline="always")
def plane_closest(x, y, z):
    """(d, nx, ny, nz): signed distance and unit normal (local frame) of the point (x, y, z)."""
    return z, 0.0, 0.0, 1.0
