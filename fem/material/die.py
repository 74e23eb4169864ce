"""Confined uniaxial (die) compaction of the DPC material: the density-pressure reference curve.

Assumptions (those of the FEM flow formulation): rigid-plastic material (elastic strains neglected), associated flow
on the DPC cap (thesis eq. 3.4), frictionless die wall, lateral strain rate zero. With the axial direction z and
D = diag(0, 0, eps_z), eps_z < 0:

    eps_v = eps_z,   e = eps_z diag(-1/3, -1/3, 2/3),   eps_q = (2/3)|eps_z|,   eps_q / (-eps_v) = 2/3,

so the stress point is the point of the current cap whose normal has (dFc/dq) / (dFc/dp) = 2/3. Mass conservation
gives rho = rho0 exp(-eps_z_total) (logarithmic axial strain), and since all volumetric strain is plastic the cap at
that state is the table's cap at rho (Pb(ln(rho/rho0))): the strain-path integration collapses to a sequence of
states, one per density. This module finds the point by bisection on the cap equation written in the form of
eq. 3.4 (independently of the explicit formula of :mod:`fem.dpc.flow_stress`, which the self-consistency case
compares with it). Stresses returned (compression positive, Pa):

    axial stress  sigma_ax  = p + 2 q / 3,     lateral stress sigma_lat = p - q / 3.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from fem.dpc import DPCTable, MaterialInputError, cap_surface_Fc, check_relative_density, dpc_parameters, load_table

__all__ = ["DieCurve", "die_compaction_curve", "density_at_axial_stress", "compare_die_curve", "CONFINED_RATE_RATIO"]

CONFINED_RATE_RATIO = 2.0 / 3.0
"""eps_q / (-eps_v) for confined uniaxial compression."""


class DieCurve(NamedTuple):
    rho: np.ndarray  # relative density
    axial_strain: np.ndarray  # logarithmic axial strain ln(rho0/rho) (< 0 in compaction), -
    axial_stress: np.ndarray  # compressive axial stress p + 2q/3, Pa
    lateral_stress: np.ndarray  # compressive lateral (die-wall) stress p - q/3, Pa
    p: np.ndarray  # hydrostatic pressure, Pa
    q: np.ndarray  # Mises stress, Pa


def die_compaction_curve(rho_values, table: DPCTable | None = None, rate_ratio: float = CONFINED_RATE_RATIO,
                         axial_rate: float | None = None, eps0: float = 0.0, c_v: float = 0.0) -> DieCurve:
    """Stress state of confined uniaxial compaction at each relative density in ``rho_values`` (see module doc).

    ``table``: default the packaged tables (alpha = 0.01). ``rate_ratio`` = eps_q / (-eps_v) of the path (2/3 for
    the die; 0 gives the hydrostatic path, p = Pb). Regularised model (to compare an FE column that uses eps0 > 0 or
    c_v > 0 of :func:`fem.dpc.flow_stress.stress_from_rate`): give the axial strain rate ``axial_rate`` (< 0, 1/s);
    then N = sqrt(N^2 + (B eps0)^2) in p = Pa - A^2 eps_v / N, q = B^2 eps_q / N, plus c_v B D; die path only."""
    if not (np.isfinite(rate_ratio) and rate_ratio >= 0.0):
        raise MaterialInputError(f"rate_ratio = {rate_ratio!r}: must be finite and >= 0")
    tables = load_table() if table is None else table
    rho = check_relative_density(rho_values, "rho_values")
    par = dpc_parameters(rho, tables)
    c = 1.0 + par.alpha - par.alpha / np.cos(par.beta)
    k = (par.R / c) ** 2  # (R/c)^2 of eq. 3.4

    def q_cap(p):  # upper branch of Fc = 0 (eq. 3.4) for Pa <= p <= Pb
        return np.sqrt(np.maximum((par.R * par.X) ** 2 - (p - par.Pa) ** 2, 0.0) / k)

    # normality to Fc: (dFc/dq)/(dFc/dp) = k q / (p - Pa) = rate_ratio  <=>  g(p) = k q - rate_ratio (p - Pa) = 0,
    # g > 0 at the cap top p = Pa, g < 0 at the cap foot p = Pb; g is decreasing: vectorised bisection.
    lo, hi = np.array(par.Pa, float), np.array(par.Pb, float)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        pos = k * q_cap(mid) - rate_ratio * (mid - par.Pa) > 0.0
        lo, hi = np.where(pos, mid, lo), np.where(pos, hi, mid)
        if np.all(hi - lo <= 4e-16 * np.abs(hi)):
            break
    p = 0.5 * (lo + hi)
    q = q_cap(p)
    resid = cap_surface_Fc(p, q, par) / par.Pb
    if not np.all(np.abs(resid) < 1e-12):
        raise MaterialInputError("die reference: cap point not found to 1e-12 (check the tables)")
    s_ax, s_lat = p + 2.0 * q / 3.0, p - q / 3.0
    if axial_rate is not None:
        rate, eps0, c_v = float(axial_rate), float(eps0), float(c_v)
        if not (np.isfinite(rate) and rate < 0.0) or rate_ratio != CONFINED_RATE_RATIO:
            raise MaterialInputError(f"axial_rate = {axial_rate!r}: must be finite and < 0 (compaction), die path only")
        if not (np.isfinite(eps0) and eps0 >= 0.0 and np.isfinite(c_v) and c_v >= 0.0):
            raise MaterialInputError(f"eps0 = {eps0!r}, c_v = {c_v!r}: both must be finite and >= 0")
        B = par.B
        e_v, e_q = rate, rate_ratio * abs(rate)
        Nr = np.sqrt((par.A * e_v) ** 2 + (B * e_q) ** 2 + (B * eps0) ** 2)
        p_r, q_r = par.Pa - par.A ** 2 * e_v / Nr, B * B * e_q / Nr
        s_ax, s_lat = p_r + 2.0 * q_r / 3.0, p_r - q_r / 3.0
        s_ax = s_ax + c_v * B * abs(rate)
        p, q = (s_ax + 2.0 * s_lat) / 3.0, s_ax - s_lat
    return DieCurve(rho, np.log(tables.rho0 / rho), s_ax, s_lat, p, q)


def density_at_axial_stress(axial_stress, table: DPCTable | None = None,
                            rho_range: tuple[float, float] = (0.30, 0.99)) -> np.ndarray:
    """Inverse of the die curve: relative density reached at compressive axial stress ``axial_stress`` (Pa).

    Bisection in rho over ``rho_range``; raises if the stress lies outside the curve there or the curve is not
    increasing."""
    s = np.asarray(axial_stress, float)
    r0, r1 = float(rho_range[0]), float(rho_range[1])
    grid = np.linspace(r0, r1, 400)
    ends = die_compaction_curve(grid, table).axial_stress
    if not np.all(np.diff(ends) > 0):
        raise MaterialInputError(f"die curve is not increasing in rho over {rho_range}; no unique inverse")
    if np.any(~np.isfinite(s) | (s < ends[0]) | (s > ends[-1])):
        raise MaterialInputError(
            f"axial_stress outside [{ends[0]:.4g}, {ends[-1]:.4g}] Pa, the die curve over rho in {rho_range}")
    lo, hi = np.full(s.shape, r0), np.full(s.shape, r1)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        below = die_compaction_curve(mid, table).axial_stress < s
        lo, hi = np.where(below, mid, lo), np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def compare_die_curve(rho, axial_stress, table: DPCTable | None = None, **regularised) -> dict:
    """Compare a computed (e.g. FE single-column) density-stress curve with the reference.

    rho, axial_stress: matching arrays (compressive axial stress, Pa). ``regularised``: axial_rate, eps0, c_v,
    as in :func:`die_compaction_curve`. Returns the max relative stress error at the given densities
    (``max_rel_stress_error``), the max relative density error at the given stresses on the rate-independent curve
    (``max_rel_density_error``, only for stresses inside the curve over [0.30, 0.99]) and the worst density."""
    rho = check_relative_density(rho)
    s = np.asarray(axial_stress, float)
    if s.shape != rho.shape or not np.all(np.isfinite(s)):
        raise MaterialInputError(f"axial_stress must be finite with the shape of rho {rho.shape}, got {s.shape}")
    ref = die_compaction_curve(rho, table, **regularised).axial_stress
    err_s = np.abs(s / ref - 1.0)
    k = int(np.argmax(err_s))
    out = {"max_rel_stress_error": float(err_s[k]), "worst_rho": float(rho[k]), "n": int(rho.size)}
    lo, hi = die_compaction_curve(np.array([0.30, 0.99]), table).axial_stress
    inside = (s >= lo) & (s <= hi)
    if np.any(inside) and not regularised:
        r_ref = density_at_axial_stress(s[inside], table)
        out["max_rel_density_error"] = float(np.max(np.abs(rho[inside] / r_ref - 1.0)))
    return out
