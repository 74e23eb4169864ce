"""Density-dependent Drucker-Prager Cap material of the FEM stage (pure NumPy, SI units: Pa, 1/s, rad).

- :mod:`fem.material.tables` -- packaged MCC PH-102 tables: d, beta, R, E, nu (rho), Pb(eps_v_pl), Pa.
- :mod:`fem.material.dpc` -- shear line, cap, transition surfaces (thesis eqs. 3.1-3.5), regions.
- :mod:`fem.material.flow_stress` -- rigid-viscoplastic stress from the strain rate (associated flow).
- :mod:`fem.material.die` -- confined uniaxial (die) compaction reference curve (rigid-plastic).
- :mod:`fem.material.die_elastoplastic` -- Abaqus-style elasto-plastic integration of the same path.
"""

from fem.material.die import DieCurve, compare_die_curve, density_at_axial_stress, die_compaction_curve
from fem.material.die_elastoplastic import DieCurveEP, die_compaction_elastoplastic
from fem.material.dpc import (ALPHA, CAP, SHEAR, TRANSITION, apex_pressure, cap_surface_Fc, cap_top_B, region,
                              shear_surface_Fs, stress_invariants, surface_q, transition_surface_Ft,
                              transition_tangent_point, yield_function)
from fem.material.flow_stress import (flow_direction, flow_surface_axes, flow_surface_residual, rate_invariants,
                                      stress_from_rate, surface_point, yield_stress)
from fem.material.tables import (RHO0, DPCParameters, DPCTables, MaterialInputError, check_relative_density,
                                 dpc_breakpoints, load_tables, plastic_volumetric_strain)

__all__ = [
    "ALPHA", "CAP", "DPCParameters", "DPCTables", "DieCurve", "DieCurveEP", "MaterialInputError", "RHO0", "SHEAR",
    "TRANSITION", "apex_pressure", "cap_surface_Fc", "cap_top_B", "check_relative_density", "compare_die_curve",
    "density_at_axial_stress", "die_compaction_curve", "die_compaction_elastoplastic", "dpc_breakpoints",
    "flow_direction", "flow_surface_axes", "flow_surface_residual", "load_tables", "plastic_volumetric_strain",
    "rate_invariants", "region", "shear_surface_Fs", "stress_from_rate", "stress_invariants", "surface_point",
    "surface_q", "transition_surface_Ft", "transition_tangent_point", "yield_function", "yield_stress",
]
