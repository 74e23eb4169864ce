"""Density-dependent Drucker-Prager Cap material of the FEM stage (pure NumPy, SI units).

- :mod:`fem.material.tables` -- packaged MCC PH-102 tables, d(rho), beta(rho), R(rho), E, nu, Pb(eps_v_pl), Pa.
"""

from fem.material.tables import (RHO0, DPCParameters, DPCTables, MaterialInputError, check_relative_density,
                                 load_tables, plastic_volumetric_strain)

__all__ = ["RHO0", "DPCParameters", "DPCTables", "MaterialInputError", "check_relative_density", "load_tables",
           "plastic_volumetric_strain"]
