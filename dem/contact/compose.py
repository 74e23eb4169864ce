"""Kernel factory: composes the contact pieces of a :class:`ContactModel` into one @njit pair kernel.

The composed kernel, for a contact with unit normal n (from j to i; from the wall to the particle), overlap δ > 0,
effective radius R* and mass m*, contact levers c_i = R_i − δ/2, c_j (0 for a wall), centre velocity difference
Δv = v_i − v_j (v_j = wall surface velocity at the contact) and spins ω_i, ω_j:

* relative contact velocity v_c = Δv + n × (c_i ω_i + c_j ω_j); v_n = v_c·n, v_t = v_c − v_n n
* F_n (normal piece), F_t (tangential piece), M (rolling piece on ω_rel = ω_i − ω_j)
* force on i: F_n n + F_t (on j the opposite); torque on i: −c_i n × F_t + M; on j: −c_j n × F_t − M

Which pieces are composed is fixed when the kernel is built, so a disabled effect (e.g. rolling ``none``) has no
branch in the contact loop: the no-op kernel is inlined away by LLVM.
"""
from __future__ import annotations

from pathlib import Path

from ..codegen import load_variant
from .registry import ContactModel

__all__ = ["make_pair_kernel", "pair_header", "pair_body"]

_PAIR_BODY = '''
@njit(cache=True, inline="always")
def pair(Pn, Pt, Pr, a, b, delta, Rs, ms, ci, cj, nx, ny, nz, dvx, dvy, dvz,
         wix, wiy, wiz, wjx, wjy, wjz, hist, k, dt):
    # spin contribution at the contact point
    sx = ci * wix + cj * wjx
    sy = ci * wiy + cj * wjy
    sz = ci * wiz + cj * wjz
    vx = dvx + (ny * sz - nz * sy)
    vy = dvy + (nz * sx - nx * sz)
    vz = dvz + (nx * sy - ny * sx)
    vn = vx * nx + vy * ny + vz * nz
    vtx = vx - vn * nx
    vty = vy - vn * ny
    vtz = vz - vn * nz
    Fn, Fel = normal(Pn, a, b, delta, vn, Rs, ms, hist, k, ON)
    Ftx, Fty, Ftz = tangential(Pt, a, b, delta, Rs, ms, Fn, nx, ny, nz, vtx, vty, vtz, hist, k, OT, dt)
    Mx, My, Mz = rolling(Pr, a, b, delta, Rs, Fn, Fel, nx, ny, nz,
                         wix - wjx, wiy - wjy, wiz - wjz, hist, k, OR, dt)
    Fx = Fn * nx + Ftx
    Fy = Fn * ny + Fty
    Fz = Fn * nz + Ftz
    # n x F_t
    qx = ny * Ftz - nz * Fty
    qy = nz * Ftx - nx * Ftz
    qz = nx * Fty - ny * Ftx
    return (Fx, Fy, Fz, -ci * qx + Mx, -ci * qy + My, -ci * qz + Mz,
            -cj * qx - Mx, -cj * qy - My, -cj * qz - Mz)
'''


def _import_line(fn, alias):
    py = getattr(fn, "py_func", fn)
    return f"from {py.__module__} import {py.__name__} as {alias}\n"


def pair_header(model: ContactModel) -> str:
    """Header lines binding the pieces of ``model`` (used by the step-kernel generator too)."""
    pn, pt, pr = model.pieces()
    on, ot, orr, _ = model.history_layout()
    return ("from numba import njit\n" + _import_line(pn.kernel, "normal") + _import_line(pt.kernel, "tangential")
            + _import_line(pr.kernel, "rolling") + f"ON = {on}\nOT = {ot}\nOR = {orr}\n")


def pair_body() -> str:
    return _PAIR_BODY


def make_pair_kernel(model: ContactModel):
    """Return the @njit pair kernel for ``model`` (generated module, cached on disk by Numba)."""
    deps = sorted(Path(__file__).parent.glob("*.py"))
    return load_variant("pair", pair_header(model), _PAIR_BODY, deps).pair
