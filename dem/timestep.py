"""Time-step guard: Rayleigh time, Hertz contact time, the documented limits, and the check that refuses a bad dt.

* Rayleigh time of the smallest particle:  t_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766),  G = Y / (2(1 + ν))   (s)
* Hertz contact time of the stiffest pair at the expected largest impact speed v_max:
  t_H = 2.87 (m*² / (R* Y*² v_max))^(1/5)  (s), over particle–particle (R* = R/2, m* = m/2 for the smallest
  particle) and particle–wall (R* = R, m* = m) pairs.

Limits (defaults of :class:`dem.setup.DemSetup`, documented in docs/dem-engine.md):
dt ≤ ``RAYLEIGH_FRACTION`` · t_R (0.6) and dt ≤ ``HERTZ_FRACTION`` · t_H (0.15, i.e. ≥ ~7 steps per contact at
v_max). Why 0.6: a LIGGGHTS bed of the Table 3.2 particles (t_R = 1.75e-6 s) was stable at dt = 1e-6 s (0.57 t_R)
and lost most particles at 5e-6 s (2.9 t_R) (the B050H bed on LIGGGHTS; docs/dem-engine.md, time-step guard); smaller fractions buy accuracy, which is a
trade-off to measure, not a stability requirement. A larger dt is refused with
:class:`TimeStepError` (both times and a dt that works in the message) unless the scene overrides it explicitly.
"""
from __future__ import annotations

import math

import numpy as np

from .materials import DemInputError

__all__ = ["RAYLEIGH_FRACTION", "HERTZ_FRACTION", "TimeStepError", "rayleigh_time", "hertz_time",
           "time_scales", "check_dt"]

RAYLEIGH_FRACTION = 0.6
HERTZ_FRACTION = 0.15


class TimeStepError(DemInputError):
    """dt too large for the contact stiffness."""


def rayleigh_time(radius, density, youngs, poisson):
    """t_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766), G = Y/(2(1+ν)) (s)."""
    G = youngs / (2.0 * (1.0 + poisson))
    return math.pi * radius * math.sqrt(density / G) / (0.1631 * poisson + 0.8766)


def hertz_time(m_eff, r_eff, y_eff, v):
    """t_H = 2.87 (m*²/(R* Y*² v))^(1/5) (s)."""
    return 2.87 * (m_eff ** 2 / (r_eff * y_eff ** 2 * v)) ** 0.2


def time_scales(radius, material, mats, wall_materials=(), v_max=1.0):
    """(t_R, t_H) for particles with radii ``radius`` and material indices ``material``.

    ``mats``: CompiledMaterials; ``wall_materials``: material indices of the walls (particle–wall pairs).
    """
    radius = np.asarray(radius, float)
    material = np.asarray(material, int)
    if radius.size == 0:
        return math.inf, math.inf
    tR = math.inf
    tH = math.inf
    for a in np.unique(material):
        ra = float(radius[material == a].min())
        rho, Y, nu = float(mats.density[a]), float(mats.youngs[a]), float(mats.poisson[a])
        tR = min(tR, rayleigh_time(ra, rho, Y, nu))
        m = rho * 4.0 / 3.0 * math.pi * ra ** 3
        for b in np.unique(material):
            tH = min(tH, hertz_time(m / 2.0, ra / 2.0, float(mats.Ystar[a, b]), v_max))
        for b in wall_materials:
            tH = min(tH, hertz_time(m, ra, float(mats.Ystar[a, b]), v_max))
    # cohesion (elastoplastic normal law, docs/cohesion.md): its contact time t_c = π sqrt(m*/k_e_max) replaces t_H
    ep = getattr(mats, "elastoplastic", None)
    if ep is not None:
        return tR, ep.time_scale(radius, material, mats, list(wall_materials))
    return tR, tH


def check_dt(dt, t_rayleigh, t_hertz, rayleigh_fraction=RAYLEIGH_FRACTION, hertz_fraction=HERTZ_FRACTION,
             override=False):
    """Raise :class:`TimeStepError` if dt exceeds a fraction of t_R or t_H (unless ``override``)."""
    if not (dt > 0 and math.isfinite(dt)):
        raise DemInputError(f"dt = {dt!r}: must be a finite time step > 0 s")
    limit = min(rayleigh_fraction * t_rayleigh, hertz_fraction * t_hertz)
    if dt > limit and not override:
        ok = float(f"{limit:.2g}")
        if ok > limit:
            ok = float(f"{limit * 0.9:.2g}")
        raise TimeStepError(
            f"dt = {dt:.3g} s is too large: Rayleigh time t_R = {t_rayleigh:.3g} s (limit {rayleigh_fraction:g} t_R), "
            f"Hertz contact time t_H = {t_hertz:.3g} s (limit {hertz_fraction:g} t_H); use dt <= {ok:.2g} s, "
            "a softer Young's modulus, or set dt_override=True to run anyway")
    return limit
