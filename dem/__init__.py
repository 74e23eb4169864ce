"""rollcomp DEM engine: Numba soft-sphere DEM (Hertz-Mindlin as LIGGGHTS 3.8, rolling friction CDT/EPSD2,
walls from dem.walls, insertion/removal, periodic z, time-step guard, checkpoints). Guide: docs/dem-engine.md.
"""
from pipeline.numba_threads import use_safe_threading_layer

use_safe_threading_layer()

from .contact import ContactModel
from .engine import Simulation, SimulationError
from .setup import Callback, DemSetup, Insertion, Particles, Periodic, Removal
from .materials import DemInputError, Material, MaterialTable
from .timestep import TimeStepError, hertz_time, rayleigh_time

__all__ = ["Simulation", "DemSetup", "Particles", "Insertion", "Removal", "Periodic", "Callback", "ContactModel",
           "Material", "MaterialTable", "DemInputError", "SimulationError", "TimeStepError", "rayleigh_time",
           "hertz_time"]
