"""Eulerian rigid-viscoplastic DPC flow of the powder through the fixed nip mesh (docs/fem-flow.md)."""
from .inlet import InletOverfeedError
from .settings import FlowSettings, FlowSettingsError
from .solver import FlowSolverError, NipFlow

__all__ = ["FlowSettings", "FlowSettingsError", "NipFlow", "FlowSolverError", "InletOverfeedError"]
