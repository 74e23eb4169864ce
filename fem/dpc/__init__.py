"""Density-dependent Drucker-Prager Cap (DPC) material of the FEM stage (thesis section 3.2.4; SI: Pa, 1/s, rad).

- :mod:`fem.dpc.table` -- the packaged MCC PH-102 tables (fem/data), the one reader: :func:`load_table`.
- :mod:`fem.dpc.parameters` -- the one parameter record: d, beta, R, Pb, Pa, E, nu and the semi-axes at rho.
- :mod:`fem.dpc.surface` -- the yield surface: shear line, cap, transition (eqs. 3.1-3.5).
- :mod:`fem.dpc.flow_stress` -- the stress from the strain rate that the flow solver uses, in UFL and NumPy.
"""

from fem.dpc.flow_stress import (flow_direction, flow_surface_residual, rate_invariants, stress_from_rate,
                                 stress_ufl, surface_point)
from fem.dpc.parameters import DPCParameters, cap_top_pressure, check_relative_density, dpc_parameters, hardening_Pb
from fem.dpc.surface import (CAP, SHEAR, TRANSITION, apex_pressure, cap_surface_Fc, region, shear_surface_Fs,
                             stress_invariants, surface_q, transition_surface_Ft, transition_tangent_point,
                             yield_function)
from fem.dpc.table import ALPHA, RHO0, DPCTable, MaterialInputError, load_table

__all__ = [
    "ALPHA", "CAP", "DPCParameters", "DPCTable", "MaterialInputError", "RHO0", "SHEAR", "TRANSITION",
    "apex_pressure", "cap_surface_Fc", "cap_top_pressure", "check_relative_density", "dpc_parameters",
    "flow_direction", "flow_surface_residual", "hardening_Pb", "load_table", "rate_invariants", "region",
    "shear_surface_Fs", "stress_from_rate", "stress_invariants", "stress_ufl", "surface_point", "surface_q",
    "transition_surface_Ft", "transition_tangent_point", "yield_function",
]
