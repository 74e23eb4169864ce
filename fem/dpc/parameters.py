"""DPC parameters at a relative density rho: the one parameter record of the material (thesis eqs. 3.1, 3.4).

Interpolation in the tables of :mod:`fem.dpc.table`: d, beta, R, E, nu piecewise linear in rho; Pb piecewise linear
in eps_v_pl = ln(rho / rho0) (all volumetric strain is plastic in the rigid-plastic flow model). Outside the tables the
end rows hold (``numpy.interp``), except below the first hardening row, where Pb softens (:func:`hardening_Pb`).
The cap of eq. 3.4 meets the p axis at Pb, which fixes the cap top:

    Pa = (Pb - R d) / (1 + R tan beta)  (floored at 0),      X = d + Pa tan beta.

Semi-axes of the ellipses centred at (Pa, 0) that the flow stress uses: A = R X (cap, p), B = (1 + alpha -
alpha / cos beta) X (q, the cap top's height) and A_t = Pa + d / tan beta (dilatant side, p, to the apex).
Units: Pa (d, Pb, Pa, E, X, A, B, A_t), rad (beta); rho, R, nu, alpha dimensionless.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from fem.dpc.table import DPCTable, MaterialInputError, load_table

__all__ = ["DPCParameters", "dpc_parameters", "check_relative_density", "hardening_Pb", "cap_top_pressure"]


class DPCParameters(NamedTuple):
    """DPC parameters at the relative densities ``rho`` (arrays shaped like ``rho``; alpha a float). SI units."""

    rho: np.ndarray  # relative density
    d: np.ndarray  # cohesion, Pa
    beta: np.ndarray  # friction angle, rad
    R: np.ndarray  # cap eccentricity
    Pb: np.ndarray  # hydrostatic yield stress, Pa
    Pa: np.ndarray  # cap evolution parameter (p at the cap top), Pa
    E: np.ndarray  # Young's modulus, Pa
    nu: np.ndarray  # Poisson ratio
    alpha: float  # transition parameter (eqs. 3.4, 3.5)

    @property
    def X(self) -> np.ndarray:
        """Shear-line height at the cap top, X = d + Pa tan(beta), Pa."""
        return self.d + self.Pa * np.tan(self.beta)

    @property
    def A(self) -> np.ndarray:
        """Cap semi-axis along p, A = R X, Pa (eq. 3.4)."""
        return self.R * self.X

    @property
    def B(self) -> np.ndarray:
        """Cap semi-axis along q (height of the cap top), B = (1 + alpha - alpha / cos beta) X, Pa (eq. 3.4)."""
        return (1.0 + self.alpha - self.alpha / np.cos(self.beta)) * self.X

    @property
    def A_t(self) -> np.ndarray:
        """Dilatant semi-axis along p, A_t = Pa + d / tan(beta): from the cap top to the shear line's apex, Pa."""
        return self.Pa + self.d / np.tan(self.beta)


def check_relative_density(rho, name: str = "rho") -> np.ndarray:
    """``rho`` as a float array; raises :class:`MaterialInputError` unless every value is finite and in (0, 1]."""
    r = np.asarray(rho, dtype=float)
    bad = ~np.isfinite(r) | (r <= 0.0) | (r > 1.0)
    if np.any(bad):
        first = r[bad].ravel()[0] if r.ndim else float(r)
        raise MaterialInputError(
            f"{name} = {first!r} ({int(np.count_nonzero(bad))} bad value(s)): a relative density must be finite "
            f"and in (0, 1]")
    return r


def hardening_Pb(eps_v, eps_tab, Pb_tab) -> np.ndarray:
    """Cap hardening Pb(eps_v), Pa: linear between the rows, constant above the last, and below the first row
    log-linear with the first segment's slope, Pb = Pb_0 exp(k (eps_v - eps_0)), k = ln(Pb_1/Pb_0) / (eps_1 - eps_0).

    The softening lets the cap of a powder dilated below rho0 move down, so it cannot dilate without limit at the
    strength of rho0. Continuous at eps_0 and monotone."""
    e = np.asarray(eps_v, dtype=float)
    eps_tab, Pb_tab = np.asarray(eps_tab, float), np.asarray(Pb_tab, float)
    k = np.log(Pb_tab[1] / Pb_tab[0]) / (eps_tab[1] - eps_tab[0])
    soft = Pb_tab[0] * np.exp(k * np.minimum(e - eps_tab[0], 0.0))
    return np.where(e < eps_tab[0], soft, np.interp(e, eps_tab, Pb_tab))


def cap_top_pressure(Pb, d, beta, R) -> np.ndarray:
    """Pa = (Pb - R d) / (1 + R tan beta), Pa, floored at 0 (acts where Pb < R d: its cap top then sits at p = 0)."""
    return np.maximum((np.asarray(Pb, float) - R * d) / (1.0 + R * np.tan(beta)), 0.0)


def dpc_parameters(rho, table: DPCTable | None = None) -> DPCParameters:
    """All DPC parameters at relative density ``rho`` (scalar or array, in (0, 1]); ``table``: default the packaged
    MCC PH-102 tables with alpha = 0.01."""
    T = load_table() if table is None else table
    if not isinstance(T, DPCTable):
        raise MaterialInputError(f"table = {type(table).__name__}: expected a DPCTable (fem.dpc.load_table) or None")
    r = check_relative_density(rho)
    d = np.interp(r, T.rho_dpc, T.d)
    beta = np.interp(r, T.rho_dpc, T.beta)
    R = np.interp(r, T.rho_dpc, T.R)
    Pb = hardening_Pb(np.log(r / T.rho0), T.eps_pl, T.Pb)
    return DPCParameters(r, d, beta, R, Pb, cap_top_pressure(Pb, d, beta, R), np.interp(r, T.rho_el, T.E),
                         np.interp(r, T.rho_el, T.nu), float(T.alpha))
