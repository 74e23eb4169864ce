"""Parameters of the Eulerian rigid-viscoplastic nip flow (SI units; relative ones are scaled by the process rate).

The process rate scale is ε̇_ref = ω_R R / δ_min (roll surface speed over the minimum gap).  A field named like a
key of the scene's ``fem`` section is that key, with its default from the scene schema (pipeline/scene/stages.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.scene import B050HDevice, FemSettings

__all__ = ["FlowSettings", "FlowSettingsError", "RANGES", "SCENE_FEM", "SCENE_DEVICE"]

#: the scene schema's defaults, the one source of every default below
SCENE_FEM = FemSettings()
SCENE_DEVICE = B050HDevice()


class FlowSettingsError(ValueError):
    """A flow parameter is outside its allowed range."""


#: name -> (lowest, highest, what) of each numeric field
RANGES = {
    "omega_roll": (1e-3, 100.0, "rad/s, roll angular speed ω_R (> 0; upper roll turns so its surface moves with +z at the gap)"),
    "roll_friction": (0.0, 1.5, "Coulomb friction powder-roll"),
    "seal_friction": (0.0, 1.5, "Coulomb friction powder-cheek plate"),
    "chamber_friction": (0.0, 1.5, "Coulomb friction powder-chamber wall"),
    "inlet_density": (0.05, 0.95, "inlet relative density"),
    "density_floor": (1e-3, 0.95, "lower clip of the relative density (well below inlet_density)"),
    "density_ceiling": (0.5, 0.9999, "upper clip of the relative density (< 1)"),
    "strain_rate_reg": (1e-9, 100.0, "1/s, regularising strain rate ε̇_0"),
    "rate0_start_rel": (1e-6, 100.0, "first ε̇_0 / ε̇_ref of the continuation"),
    "viscosity_rel": (0.0, 10.0, "Perzyna coefficient c_v ε̇_ref (σ_v = c_v B D)"),
    "friction_smoothing_rel": (1e-6, 1.0, "friction smoothing speed v_0 / (ω_R R)"),
    "penalty": (1.0, 1e9, "penalty factor γ of u·n = 0 (κ = γ B / (ε̇_ref h))"),
    "velocity_degree": (1, 2, "polynomial degree of the velocity"),
    "quad_degree": (0, 8, "quadrature degree of the material terms (0: 4 on hexahedra, 2 on tetrahedra)"),
    "dt": (1e-6, 10.0, "s, time step of the density march"),
    "snes_rtol": (1e-14, 1e-2, "relative Newton tolerance"),
    "snes_max_it": (1, 200, "Newton iterations per solve"),
    "friction_passes": (1, 50, "velocity re-solves per step with the friction pressure updated"),
    "initial_passes": (1, 100, "friction-pressure passes of the first solve"),
    "max_cuts": (0, 20, "step halvings before giving up"),
}

_CHOICES = {
    "outlet": ("ribbon_speed", "traction_free", "u_z = ω_R R at the minimum gap, or traction free"),
    "inlet_components": ("axial", "all", "u_z = u_in,z with u_x, u_y free, or u = u_in"),
    "ceiling_mode": ("conserve", "clip", "the mass above density_ceiling moves to the neighbouring nodes, or is "
                     "removed"),
    "time_scheme": ("bdf2", "euler", "variable-step BDF2 for the density, or backward Euler"),
    "linear_solver": ("mumps", "gamg", "direct LU, or algebraic multigrid"),
}


@dataclass(frozen=True)
class FlowSettings:
    """The flow's parameters; each numeric one within :data:`RANGES`, each choice one of ``_CHOICES``."""
    omega_roll: float = SCENE_DEVICE.rolls.omega
    roll_friction: float = SCENE_FEM.roll_friction
    seal_friction: float = SCENE_FEM.seal_friction
    chamber_friction: float = SCENE_FEM.seal_friction     # no scene key: the seals' default
    inlet_density: float = SCENE_FEM.inlet_density
    density_floor: float = 0.05
    density_ceiling: float = SCENE_FEM.density_ceiling
    strain_rate_reg: float = SCENE_FEM.strain_rate_reg
    rate0_start_rel: float = 1.0
    viscosity_rel: float = SCENE_FEM.viscosity_rel
    friction_smoothing_rel: float = SCENE_FEM.friction_smoothing_rel
    penalty: float = 1e4
    velocity_degree: int = SCENE_FEM.velocity_degree
    quad_degree: int = 0
    dt: float = SCENE_DEVICE.screw.period / SCENE_FEM.steps_per_period
    snes_rtol: float = 1e-8
    snes_max_it: int = 30
    friction_passes: int = 1
    initial_passes: int = 3
    max_cuts: int = 8
    linear_solver: str = "mumps"
    outlet: str = SCENE_FEM.outlet
    inlet_components: str = SCENE_FEM.inlet_components
    ceiling_mode: str = SCENE_FEM.ceiling_mode
    velocity_extrapolation: bool = SCENE_FEM.velocity_extrapolation
    time_scheme: str = SCENE_FEM.time_scheme

    def __post_init__(self):
        for name, (lo, hi, what) in RANGES.items():
            v = getattr(self, name)
            if not (isinstance(v, (int, float, np.floating, np.integer)) and np.isfinite(v) and lo <= v <= hi):
                raise FlowSettingsError(f"FlowSettings.{name} = {v!r}: allowed {lo} ... {hi} ({what})")
        if self.density_floor >= self.inlet_density:
            raise FlowSettingsError(f"FlowSettings.density_floor = {self.density_floor} must be below inlet_density = "
                                    f"{self.inlet_density}")
        if self.density_ceiling <= self.inlet_density:
            raise FlowSettingsError(f"FlowSettings.density_ceiling = {self.density_ceiling} must exceed "
                                    f"inlet_density = {self.inlet_density}")
        for name, (*allowed, what) in _CHOICES.items():
            if getattr(self, name) not in allowed:
                raise FlowSettingsError(f"FlowSettings.{name} = {getattr(self, name)!r}: allowed "
                                        f"{' or '.join(map(repr, allowed))} ({what})")
