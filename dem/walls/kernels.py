"""Wall kernels called from the DEM force loop (all ``@njit``, thread-safe, no Python objects).

* ``wall_contacts(W, w, t, px, py, pz, r, out_overlap, out_normal, out_vwall, out_key) -> n``: all contacts of the
  sphere (centre p, radius r, m) with wall w at time t. For contact i < n: overlap δ_i = r − d_i (m, > 0),
  unit normal n_i (world frame) pointing from the wall to the particle centre, wall surface velocity (m/s, world
  frame) at the contact point x_i = p − (r − δ_i) n_i, and an integer feature key for tangential-history bookkeeping
  (0 for a single-contact analytic wall; helicoid: 0 on the +a-facing side, 1 on the −a side; mesh: the smooth-patch
  id, see dem.walls.mesh). The capacity is ``len(out_overlap)``; beyond it the deepest contacts are kept. An inactive
  wall returns 0.
  Rotating/translating walls are evaluated in the body frame, p_b = R(−θ)(p − d(t) − c) + c, and normals rotated
  back by R(θ) (dem.walls.motion).
* ``wall_distance(W, w, t, px, py, pz) -> float``: a lower bound of the centre-to-surface distance (exact for the
  analytic shapes; negative inside a solid or behind a plane), ignoring the on/off state, for candidate lists.
* ``wall_max_surface_speed(W, w, t)``: |v| + |ω(t)| R_spin, the largest speed of any surface point (m/s).
* ``wall_max_approach_speed(W, w, t)``: a bound on |∂d/∂t| at a fixed point, the speed at which the distance field
  changes (0 rotation part for a shape spinning about its own symmetry axis); use for the rebuild criterion.
* ``wall_is_active(W, w, t)``, ``wall_material(W, w)``.
"""
import math

import numpy as np
from numba import njit

from .helicoid import helicoid_contacts, helicoid_distance
from .layout import HELICOID, MESH, PLANE, RECTANGLE, REVOLUTION, SOLID_CYLINDER
from .mesh import mesh_contacts, mesh_distance
from .motion import displacement, rotate, theta_omega
from .plane import plane_closest
from .rectangle import rectangle_closest
from .revolution import revolution_closest
from .solid_cylinder import solid_cylinder_closest

__all__ = ["wall_contacts", "wall_distance", "wall_max_surface_speed", "wall_max_approach_speed",
           "wall_is_active", "wall_material"]


@njit(cache=True, inline="always")
def _body_point(W, w, t, px, py, pz):
    """Body-frame point and (cos θ, sin θ, ω, d) of wall w at time t."""
    dx, dy, dz = displacement(W, w, t)
    th, om = theta_omega(W, w, t)
    cx = W.rot_c[w, 0]
    cy = W.rot_c[w, 1]
    cz = W.rot_c[w, 2]
    x = px - dx - cx
    y = py - dy - cy
    z = pz - dz - cz
    c = 1.0
    s = 0.0
    if th != 0.0:
        c = math.cos(th)
        s = math.sin(th)
        x, y, z = rotate(W.rot_k[w, 0], W.rot_k[w, 1], W.rot_k[w, 2], c, -s, x, y, z)
    return x + cx, y + cy, z + cz, c, s, om, dx, dy, dz


@njit(cache=True, inline="always")
def _to_local(W, w, bx, by, bz):
    x = bx - W.origin[w, 0]
    y = by - W.origin[w, 1]
    z = bz - W.origin[w, 2]
    B = W.basis
    return (B[w, 0, 0] * x + B[w, 0, 1] * y + B[w, 0, 2] * z,
            B[w, 1, 0] * x + B[w, 1, 1] * y + B[w, 1, 2] * z,
            B[w, 2, 0] * x + B[w, 2, 1] * y + B[w, 2, 2] * z)


@njit(cache=True, inline="always")
def _closest_single(W, w, kind, x, y, z):
    P = W.par
    if kind == PLANE:
        return plane_closest(x, y, z)
    elif kind == RECTANGLE:
        return rectangle_closest(P[w, 0], P[w, 1], x, y, z)
    elif kind == REVOLUTION:
        return revolution_closest(P[w, 0], P[w, 1], P[w, 2], P[w, 3], P[w, 4], P[w, 5], P[w, 6], x, y, z)
    else:
        return solid_cylinder_closest(P[w, 0], P[w, 1], x, y, z)


@njit(cache=True, inline="always")
def wall_is_active(W, w, t):
    """True when t_on <= t < t_off for wall w."""
    return W.active[w, 0] <= t < W.active[w, 1]


@njit(cache=True, inline="always")
def wall_material(W, w):
    """Material index of wall w."""
    return W.material[w]


@njit(cache=True, inline="always")
def wall_contacts(W, w, t, px, py, pz, r, out_overlap, out_normal, out_vwall, out_key):
    """Contacts of the sphere (p, r) with wall w at time t; see the module docstring. Returns their number."""
    if not (W.active[w, 0] <= t < W.active[w, 1]):
        return 0
    bx, by, bz, c, s, om, dx, dy, dz = _body_point(W, w, t, px, py, pz)
    kind = W.kind[w]
    if kind == MESH:
        n = mesh_contacts(W, W.mesh_id[w], bx, by, bz, r, out_overlap, out_normal, out_key)
        local = False
    else:
        x, y, z = _to_local(W, w, bx, by, bz)
        local = True
        if kind == HELICOID:
            n = helicoid_contacts(W.par[w], x, y, z, r, out_overlap, out_normal, out_key)
        else:
            d, nx, ny, nz = _closest_single(W, w, kind, x, y, z)
            if not (d < r) or out_overlap.shape[0] == 0:  # also rejects a NaN position: never write NaN
                return 0
            out_overlap[0] = r - d
            out_normal[0, 0] = nx
            out_normal[0, 1] = ny
            out_normal[0, 2] = nz
            out_key[0] = 0
            n = 1
    B = W.basis
    kx = W.rot_k[w, 0]
    ky = W.rot_k[w, 1]
    kz = W.rot_k[w, 2]
    for i in range(n):
        nx = out_normal[i, 0]
        ny = out_normal[i, 1]
        nz = out_normal[i, 2]
        if local:
            nx, ny, nz = (B[w, 0, 0] * nx + B[w, 1, 0] * ny + B[w, 2, 0] * nz,
                          B[w, 0, 1] * nx + B[w, 1, 1] * ny + B[w, 2, 1] * nz,
                          B[w, 0, 2] * nx + B[w, 1, 2] * ny + B[w, 2, 2] * nz)
        if s != 0.0 or c != 1.0:
            nx, ny, nz = rotate(kx, ky, kz, c, s, nx, ny, nz)
        out_normal[i, 0] = nx
        out_normal[i, 1] = ny
        out_normal[i, 2] = nz
        vx = W.vel[w, 0]
        vy = W.vel[w, 1]
        vz = W.vel[w, 2]
        if om != 0.0:
            dist = r - out_overlap[i]
            rx = px - nx * dist - W.rot_c[w, 0] - dx
            ry = py - ny * dist - W.rot_c[w, 1] - dy
            rz = pz - nz * dist - W.rot_c[w, 2] - dz
            vx += om * (ky * rz - kz * ry)
            vy += om * (kz * rx - kx * rz)
            vz += om * (kx * ry - ky * rx)
        out_vwall[i, 0] = vx
        out_vwall[i, 1] = vy
        out_vwall[i, 2] = vz
    return n


@njit(cache=True)
def wall_distance(W, w, t, px, py, pz):
    """Lower bound of the distance (m) from the point p to wall w's surface at time t (on/off state ignored)."""
    bx, by, bz, c, s, om, dx, dy, dz = _body_point(W, w, t, px, py, pz)
    kind = W.kind[w]
    if kind == MESH:
        return mesh_distance(W, W.mesh_id[w], bx, by, bz)
    x, y, z = _to_local(W, w, bx, by, bz)
    if kind == HELICOID:
        return helicoid_distance(W.par[w], x, y, z)
    d, nx, ny, nz = _closest_single(W, w, kind, x, y, z)
    return d


@njit(cache=True)
def wall_max_surface_speed(W, w, t):
    """Largest speed (m/s) of any point of wall w's surface at time t: |v| + |ω(t)| R_spin (inf if unbounded)."""
    v = math.sqrt(W.vel[w, 0] ** 2 + W.vel[w, 1] ** 2 + W.vel[w, 2] ** 2)
    th, om = theta_omega(W, w, t)
    if om != 0.0:
        v += abs(om) * W.spin_radius[w]
    return v


@njit(cache=True)
def wall_max_approach_speed(W, w, t):
    """Bound (m/s) on how fast wall w's distance field changes at a fixed point at time t."""
    v = math.sqrt(W.vel[w, 0] ** 2 + W.vel[w, 1] ** 2 + W.vel[w, 2] ** 2)
    th, om = theta_omega(W, w, t)
    if om != 0.0 and W.spin_sym[w] == 0:
        v += abs(om) * W.spin_radius[w]
    return v
