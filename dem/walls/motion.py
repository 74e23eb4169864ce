"""Rigid wall motion: rotation about an axis with a piecewise-constant ω schedule, constant-velocity translation,
and an on/off window.

Rotation angle (rad) for the segments (t_i, ω_i), i = 0..n-1, t_0 < t_1 < ...:
    θ(t) = θ_i + ω_i (t − t_i)  for t_i <= t < t_{i+1},   θ_0 = 0,  θ_{i+1} = θ_i + ω_i (t_{i+1} − t_i);
θ = ω = 0 before t_0. Translation d(t) = d_0 + v (t − t_v). A world point p maps to the body frame as
    p_b = R(−θ) (p − d(t) − c) + c      (c: a point on the axis, body frame; R(θ): Rodrigues rotation about k),
and the surface velocity at a world contact point x is  v_wall = v + ω k × (x − c − d(t))  (m/s).

``set_omega``, ``set_velocity``, ``set_active`` edit the compiled arrays in place (Python side, from a scene's
phase callback); ``set_omega`` keeps θ(t) continuous.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .layout import MAXSEG, WallInputError

__all__ = ["theta_omega", "displacement", "set_omega", "set_velocity", "set_active", "rotate", "last_alignment"]


@njit(cache=True, inline="always")
def theta_omega(W, w, t):
    """(θ(t), ω(t)) of wall w from its schedule; (0, 0) for a wall that does not rotate or before the first start."""
    n = W.sched_n[w]
    if n == 0 or t < W.sched_t[w, 0]:
        return 0.0, 0.0
    i = n - 1
    while i > 0 and W.sched_t[w, i] > t:
        i -= 1
    om = W.sched_w[w, i]
    return W.sched_th[w, i] + om * (t - W.sched_t[w, i]), om


@njit(cache=True, inline="always")
def displacement(W, w, t):
    """Translation d(t) of wall w (m)."""
    dt = t - W.trans_t0[w]
    return (W.trans_off[w, 0] + W.vel[w, 0] * dt, W.trans_off[w, 1] + W.vel[w, 1] * dt,
            W.trans_off[w, 2] + W.vel[w, 2] * dt)


@njit(cache=True, inline="always")
def rotate(kx, ky, kz, c, s, x, y, z):
    """Rodrigues rotation of (x, y, z) about the unit axis k by the angle with cos c, sin s."""
    kd = kx * x + ky * y + kz * z
    cx = ky * z - kz * y
    cy = kz * x - kx * z
    cz = kx * y - ky * x
    oc = (1.0 - c) * kd
    return x * c + cx * s + kx * oc, y * c + cy * s + ky * oc, z * c + cz * s + kz * oc


def last_alignment(t: float, theta: float, omega: float) -> float:
    """Last time <= t (s) when a wall turning at the constant ``omega`` (rad/s) had an angle that is a multiple of
    2π, given its angle ``theta`` (rad) at t; t itself when omega = 0."""
    if omega == 0:
        return t
    return t - ((theta if omega > 0 else -theta) % (2 * math.pi)) / abs(omega)


def _check_wall(walls, w):
    nw = walls.kind.shape[0]
    if not (0 <= int(w) < nw):
        raise WallInputError(f"wall index w = {w!r} out of range: allowed 0..{nw - 1}")
    return int(w)


def set_omega(walls, w, omega, t_from):
    """From time ``t_from`` on, wall ``w`` turns at ``omega`` (rad/s) about its rotation axis; θ stays continuous.

    Schedule segments starting at or after ``t_from`` are replaced. The wall must have been given a rotation axis
    (``rotation=...`` in ``WallSet.add_*``; ω may be 0 there). Edits ``walls`` in place.
    """
    w = _check_wall(walls, w)
    omega = float(omega)
    t_from = float(t_from)
    if not (math.isfinite(omega) and math.isfinite(t_from)):
        raise WallInputError(f"set_omega: omega = {omega!r}, t_from = {t_from!r}; both must be finite")
    if not np.any(walls.rot_k[w] != 0.0):
        raise WallInputError(f"set_omega: wall {w} has no rotation axis; give rotation=(axis_point, axis_dir, 0.0) "
                             "when adding it")
    n = int(walls.sched_n[w])
    keep = 0
    while keep < n and walls.sched_t[w, keep] < t_from:
        keep += 1
    if keep >= MAXSEG:
        raise WallInputError(f"set_omega: wall {w} schedule full ({MAXSEG} segments allowed)")
    th, _ = theta_omega(walls, w, t_from)
    walls.sched_t[w, keep] = t_from
    walls.sched_w[w, keep] = omega
    walls.sched_th[w, keep] = th
    walls.sched_n[w] = keep + 1


def set_velocity(walls, w, velocity, t_from):
    """From ``t_from`` on, wall ``w`` translates at ``velocity`` (m/s, 3 components); d(t) stays continuous."""
    w = _check_wall(walls, w)
    v = np.asarray(velocity, dtype=float).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise WallInputError(f"set_velocity: velocity = {velocity!r}, must be 3 finite numbers (m/s)")
    d = displacement(walls, w, float(t_from))
    walls.trans_off[w, :] = d
    walls.trans_t0[w] = float(t_from)
    walls.vel[w, :] = v


def set_active(walls, w, t_on, t_off=math.inf):
    """Wall ``w`` acts for ``t_on <= t < t_off`` (s); e.g. ``set_active(walls, w, 0, t_end_loading)``."""
    w = _check_wall(walls, w)
    t_on, t_off = float(t_on), float(t_off)
    if math.isnan(t_on) or math.isnan(t_off) or t_off < t_on:
        raise WallInputError(f"set_active: (t_on, t_off) = ({t_on!r}, {t_off!r}); need t_on <= t_off")
    walls.active[w, 0] = t_on
    walls.active[w, 1] = t_off
