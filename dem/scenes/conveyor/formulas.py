"""Closed forms of thesis 2.2: fill level ε (eq. 2.1), the screw velocities (eq. 2.3), the occupied area S(ε)
and the efficiency (eqs. 2.4-2.5)."""
from __future__ import annotations

import math

import numpy as np

from .settings import ConveyorError

__all__ = ["epsilon_from_fill", "fill_from_epsilon", "occupied_area", "screw_velocities", "efficiency"]


def epsilon_from_fill(fill: float) -> float:
    """ε = 2 f − 1 for the fill fraction f of the casing height (5 % filling is ε = −0.9, thesis fig. 2.7)."""
    f = float(fill)
    if not 0 < f <= 1:
        raise ConveyorError(f"fill = {fill!r}: the fill fraction must be in (0, 1]")
    return 2 * f - 1


def fill_from_epsilon(eps: float) -> float:
    e = float(eps)
    if not -1 < e <= 1:
        raise ConveyorError(f"epsilon = {eps!r}: must be in (-1, 1] (eq. 2.1)")
    return 0.5 * (e + 1)


def _disc_area_below(R, h):
    """Area of the disc of radius R (centre at y = 0) below y = h (m^2)."""
    h = np.clip(h, -R, R)
    return R * R * np.arccos(-h / R) + h * np.sqrt(np.maximum(R * R - h * h, 0.0))


def occupied_area(eps, R_S, R_C):
    """S(ε) of eq. 2.5: area of the annulus R_S < ρ < R_C below y = ε R_C (m^2)."""
    h = np.asarray(eps, float) * R_C
    return _disc_area_below(R_C, h) - _disc_area_below(R_S, h)


def screw_velocities(omega, pitch, R_S, R_C):
    """Eq. 2.3: (v_z^screw, v_r^screw) = (ω l/2π, ω (R_C + R_S)/2) (m/s) for ω in rad/s."""
    return omega * pitch / (2 * math.pi), omega * (R_C + R_S) / 2


def efficiency(throughput, eps, omega, pitch, R_S, R_C, packing_fraction=0.63):
    """Eqs. 2.4-2.5: (η, η/φ) with ⟨V̇^max⟩ = S(ε) v_z^screw (throughput in m^3/s, ω in rad/s)."""
    vz, _ = screw_velocities(omega, pitch, R_S, R_C)
    vmax = occupied_area(eps, R_S, R_C) * vz
    if not vmax > 0:
        raise ConveyorError(f"epsilon = {eps!r}: S(ε) = 0, the efficiency is undefined")
    eta = float(throughput) / float(vmax)
    return eta, eta / packing_fraction
