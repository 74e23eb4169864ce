"""Coarse graining of DEM particle data onto planes (thesis 3.2.5, 3.3, 3.4).

Three independent choices, MercuryDPM style: *where* (``grid``: a planar node grid), *how* (``kernels``:
Lucy, Gaussian, Heaviside; plane or slab mode) and *what* (``fields``: mass and momentum density,
velocity, volume fraction, count). Then ``phase`` (averaging over screw periods, eq. 3.11),
``diagnostics`` (throughput deviation, cylindrical profiles, plane time series) and ``keys`` (Keys
bicubic transfer to FEM inlet nodes, eq. 3.14). ``stage.run`` is the pipeline entry, with ``settings`` (the
CG settings and the scene schema), ``sources`` (particles.h5 or LIGGGHTS frames), ``inlet`` (the phase-averaged
inlet fields) and ``signal_metrics`` (the screw signal in the metrics).
"""
from pipeline.numba_threads import use_safe_threading_layer

use_safe_threading_layer()

from .fields import SnapshotFields, coarse_grain, coarse_grain_arrays, velocity_from_densities
from .grid import PlaneGrid, check_width, thesis_grid
from .keys import InletInterpolator, interp1d, interp2d, keys_kernel
from .kernels import KERNELS, normalisation, weight
from .phase import PhaseAveraged, phase_average
from .settings import CGSettings, settings_from_scene
from .stage import run

__all__ = [
    "PlaneGrid", "thesis_grid", "check_width",
    "KERNELS", "normalisation", "weight",
    "SnapshotFields", "coarse_grain", "coarse_grain_arrays", "velocity_from_densities",
    "PhaseAveraged", "phase_average",
    "InletInterpolator", "interp1d", "interp2d", "keys_kernel",
    "CGSettings", "settings_from_scene", "run",
]
