"""Eulerian rigid-viscoplastic DPC flow of the powder through the fixed nip mesh (docs/fem-flow.md)."""
from .dpc_params import DPCTable, dpc_nodal, table_from_material
from .settings import FlowSettings, FlowSettingsError
from .solver import FlowSolverError, InletOverfeedError, NipFlow
from .stress import stress_numpy, stress_ufl

__all__ = ["DPCTable", "dpc_nodal", "table_from_material", "FlowSettings", "FlowSettingsError", "NipFlow",
           "FlowSolverError", "InletOverfeedError", "stress_ufl", "stress_numpy"]
