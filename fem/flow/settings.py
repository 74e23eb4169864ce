"""Parameters of the Eulerian rigid-viscoplastic nip flow (SI units; relative ones are scaled by the process rate).

The process rate scale is ε̇_ref = ω_R R / g (roll surface speed over the minimum gap, 15.7 s⁻¹ for the B050H).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FlowSettings", "FlowSettingsError"]


class FlowSettingsError(ValueError):
    """A flow parameter is outside its allowed range."""


_RANGES = {
    "omega_roll": (1e-3, 100.0, "rad/s, roll angular speed ω_R (> 0; upper roll turns so its surface moves with +z at the gap)"),
    "mu_roll": (0.0, 1.5, "Coulomb friction powder-roll"),
    "mu_seal": (0.0, 1.5, "Coulomb friction powder-cheek plate"),
    "mu_wall": (0.0, 1.5, "Coulomb friction powder-chamber wall"),
    "rho_in": (0.05, 0.95, "inlet relative density"),
    "rho_floor": (1e-3, 0.95, "lower clip of the relative density (well below rho_in)"),
    "rho_ceiling": (0.5, 0.9999, "upper clip of the relative density (< 1)"),
    "rate0_rel": (1e-6, 10.0, "regularisation rate ε̇_0 / ε̇_ref"),
    "rate0_start_rel": (1e-6, 100.0, "first ε̇_0 / ε̇_ref of the continuation"),
    "cv_rel": (0.0, 10.0, "Perzyna coefficient c_v ε̇_ref (σ_v = c_v B D)"),
    "v0_rel": (1e-6, 1.0, "friction smoothing speed v_0 / (ω_R R)"),
    "penalty": (1.0, 1e9, "penalty factor γ of u·n = 0 (κ = γ B / (ε̇_ref h))"),
    "degree_u": (1, 2, "polynomial degree of the velocity"),
    "quad_degree": (0, 8, "quadrature degree of the material terms (0: 4 on hexahedra, 2 on tetrahedra)"),
    "dt": (1e-6, 10.0, "s, time step of the density march"),
    "snes_rtol": (1e-14, 1e-2, "relative Newton tolerance"),
    "snes_max_it": (1, 200, "Newton iterations per solve"),
    "friction_passes": (1, 50, "velocity re-solves per step with the friction pressure updated"),
    "initial_passes": (1, 100, "friction-pressure passes of the first solve"),
    "max_cuts": (0, 20, "step halvings before giving up"),
}


@dataclass(frozen=True)
class FlowSettings:
    omega_roll: float = 0.63
    mu_roll: float = 0.4
    mu_seal: float = 0.4
    mu_wall: float = 0.4
    rho_in: float = 0.30
    rho_floor: float = 0.05
    rho_ceiling: float = 0.999
    rate0_rel: float = 3e-2
    rate0_start_rel: float = 1.0
    cv_rel: float = 1e-2
    v0_rel: float = 0.1
    penalty: float = 1e4
    degree_u: int = 2
    quad_degree: int = 0
    dt: float = 0.05
    snes_rtol: float = 1e-8
    snes_max_it: int = 30
    friction_passes: int = 1
    initial_passes: int = 3
    max_cuts: int = 8
    linear_solver: str = "mumps"
    outlet: str = "ribbon_speed"     # or "traction_free"
    inlet_components: str = "all"    # "axial": only u_z prescribed on the inlet (u_x, u_y free)
    ceiling_mode: str = "conserve"   # the mass above rho_ceiling moves to the neighbours (ceiling.py), or "clip"
    extrapolate_velocity: bool = False   # BDF2: advect ρ with u* = u_n + ω (u_n − u_{n−1}) (stable from T_S/48)
    time_scheme: str = "bdf2"        # density march: variable-step BDF2 (time_scheme.py), or "euler" (backward Euler)

    def __post_init__(self):
        for name, (lo, hi, what) in _RANGES.items():
            v = getattr(self, name)
            if not (isinstance(v, (int, float, np.floating, np.integer)) and np.isfinite(v) and lo <= v <= hi):
                raise FlowSettingsError(f"FlowSettings.{name} = {v!r}: allowed {lo} ... {hi} ({what})")
        if self.rho_floor >= self.rho_in:
            raise FlowSettingsError(f"FlowSettings.rho_floor = {self.rho_floor} must be below rho_in = {self.rho_in}")
        if self.rho_ceiling <= self.rho_in:
            raise FlowSettingsError(f"FlowSettings.rho_ceiling = {self.rho_ceiling} must exceed rho_in = {self.rho_in}")
        if self.rate0_start_rel < self.rate0_rel:
            raise FlowSettingsError(f"FlowSettings.rate0_start_rel = {self.rate0_start_rel} must be >= rate0_rel = "
                                    f"{self.rate0_rel}")
        if self.outlet not in ("ribbon_speed", "traction_free"):
            raise FlowSettingsError(f"FlowSettings.outlet = {self.outlet!r}: allowed 'ribbon_speed' (u_z = ω_R R at "
                                    "the minimum gap), 'traction_free'")
        if self.inlet_components not in ("all", "axial"):
            raise FlowSettingsError(f"FlowSettings.inlet_components = {self.inlet_components!r}: allowed 'all' "
                                    "(u = u_in, the three components), 'axial' (u_z = u_in,z; u_x, u_y free)")
        if self.ceiling_mode not in ("conserve", "clip"):
            raise FlowSettingsError(f"FlowSettings.ceiling_mode = {self.ceiling_mode!r}: allowed 'conserve' (the mass "
                                    "above rho_ceiling moves to the neighbouring nodes), 'clip' (it is removed)")
        if self.time_scheme not in ("bdf2", "euler"):
            raise FlowSettingsError(f"FlowSettings.time_scheme = {self.time_scheme!r}: allowed 'bdf2' (variable-step "
                                    "BDF2 for the density, second order), 'euler' (backward Euler, first order)")
        if self.linear_solver not in ("mumps", "gamg"):
            raise FlowSettingsError(f"FlowSettings.linear_solver = {self.linear_solver!r}: allowed 'mumps', 'gamg'")
