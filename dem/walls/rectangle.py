"""Finite rectangle (box face, cheek plate, gate): the plate |x| <= hx, |y| <= hy in the plane z = 0 of its frame.

Exact distance (m) to the plate including its edges and corners, two-sided:
    q = (clamp(x, −hx, hx), clamp(y, −hy, hy), 0),  d = |p − q|,  n = (p − q)/d  (n = +a when d = 0).
"""
import math

from numba import njit

__all__ = ["rectangle_closest"]


@njit(cache=True, inline="always")
def rectangle_closest(hx, hy, x, y, z):
    """(d, nx, ny, nz) for the point (x, y, z) in the plate frame."""
    dx = x - min(max(x, -hx), hx)
    dy = y - min(max(y, -hy), hy)
    d = math.sqrt(dx * dx + dy * dy + z * z)
    if d == 0.0:
        return 0.0, 0.0, 0.0, 1.0
    return d, dx / d, dy / d, z / d
