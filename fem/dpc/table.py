"""The packaged DPC tables of MCC Avicel PH-102 (``fem/data``), read once and converted to SI units.

Three CSV files, read with ``importlib.resources`` (each names its source in its header):

- ``mcc_ph102_dpc.csv``: cohesion d (MPa), friction angle beta (deg), cap eccentricity R against relative density;
- ``mcc_ph102_cap_hardening.csv``: hydrostatic yield stress Pb (MPa) against eps_v_pl = ln(rho / rho0), rho0 = 0.30;
- ``mcc_ph102_elastic.csv``: Young's modulus E (MPa), Poisson ratio nu against relative density.

Abaqus cap convention (flow-stress ratio K = 1, so t = q). Rows above RD = 0.99 are an artificial stiffening of the
source near full density, not measurements. The transition parameter alpha of thesis eqs. 3.4 and 3.5 travels with
the table. Units of :class:`DPCTable`: Pa (d, Pb, E), rad (beta); rho, R, nu, eps_pl, alpha dimensionless.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources

import numpy as np

__all__ = ["ALPHA", "RHO0", "MaterialInputError", "DPCTable", "load_table"]

ALPHA = 0.01
"""Transition parameter alpha of the thesis (eqs. 3.4, 3.5)."""

RHO0 = 0.30
"""Relative density of the hardening table's zero strain (the tapped inlet density): eps_v_pl = ln(rho / RHO0)."""

_MPA = 1.0e6


class MaterialInputError(ValueError):
    """Bad input to the DPC material (names the parameter, the value and what is allowed)."""


@dataclass(frozen=True)
class DPCTable:
    """Breakpoints of the DPC tables in SI (read-only arrays) and the transition parameter alpha.

    ``rho_dpc, d, beta, R``: DPC rows; ``eps_pl, Pb``: hardening rows; ``rho_el, E, nu``: elastic rows."""

    rho_dpc: np.ndarray
    d: np.ndarray
    beta: np.ndarray
    R: np.ndarray
    eps_pl: np.ndarray
    Pb: np.ndarray
    rho_el: np.ndarray
    E: np.ndarray
    nu: np.ndarray
    rho0: float = RHO0
    alpha: float = ALPHA


def _read_csv(name: str, columns: tuple[str, ...]) -> np.ndarray:
    text = resources.files("fem.data").joinpath(name).read_text(encoding="utf-8")
    header = [ln for ln in text.splitlines() if ln.startswith("# columns:")]
    if not header:
        raise MaterialInputError(f"packaged table {name} has no '# columns:' line")
    got = tuple(c.strip().split()[0] for c in header[0][len("# columns:"):].split(","))
    if got[: len(columns)] != columns:
        raise MaterialInputError(f"packaged table {name}: columns {got} != expected {columns}")
    rows = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    data = np.array([[float(v) for v in ln.split(",")] for ln in rows], dtype=float)
    if data.ndim != 2 or data.shape[1] != len(columns) or not np.all(np.isfinite(data)):
        raise MaterialInputError(f"packaged table {name}: expected {len(columns)} finite columns")
    return data


@lru_cache(maxsize=8)
def load_table(alpha: float = ALPHA) -> DPCTable:
    """The packaged MCC Avicel PH-102 tables in SI (MPa -> Pa, degrees -> rad) with transition parameter ``alpha``
    (0 <= alpha <= 0.2, the scene schema's range). Cached."""
    a = float(alpha)
    if not (np.isfinite(a) and 0.0 <= a <= 0.2):
        raise MaterialInputError(f"alpha = {alpha!r}: the DPC transition parameter must be in [0, 0.2]")
    dpc = _read_csv("mcc_ph102_dpc.csv",
                    ("relative_density", "cohesion_d_MPa", "friction_angle_beta_deg", "cap_eccentricity_R"))
    cap = _read_csv("mcc_ph102_cap_hardening.csv", ("Pb_MPa", "plastic_volumetric_strain"))
    el = _read_csv("mcc_ph102_elastic.csv", ("youngs_modulus_MPa", "poisson_ratio", "relative_density"))
    for name, x in (("relative_density (dpc)", dpc[:, 0]), ("plastic_volumetric_strain", cap[:, 1]),
                    ("relative_density (elastic)", el[:, 2])):
        if not np.all(np.diff(x) > 0):
            raise MaterialInputError(f"packaged table column {name} must be strictly increasing")
    arrays = dict(rho_dpc=dpc[:, 0], d=dpc[:, 1] * _MPA, beta=np.deg2rad(dpc[:, 2]), R=dpc[:, 3],
                  eps_pl=cap[:, 1], Pb=cap[:, 0] * _MPA, rho_el=el[:, 2], E=el[:, 0] * _MPA, nu=el[:, 1])
    for v in arrays.values():
        v.setflags(write=False)
    return DPCTable(**arrays, alpha=a)
