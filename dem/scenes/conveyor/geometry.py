"""Derived dimensions of the periodic conveyor (thesis 2.2, fig. 2.1), its walls and its materials."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from dem.materials import Material, MaterialTable

from .settings import ConveyorError

__all__ = ["ConveyorGeometry", "conveyor_geometry", "build_walls", "build_materials"]


@dataclass
class ConveyorGeometry:
    """Derived dimensions (m, rad/s) of the periodic conveyor."""

    R_S: float
    R_B: float
    R_C: float
    pitch: float
    thickness: float
    n_pitches: int
    omega: float              # |ω| (rad/s)
    omega_z: float            # signed ω about +z (rad/s): −ω for clockwise seen from +z
    z0: float = 0.0

    @property
    def L(self) -> float:
        return self.n_pitches * self.pitch

    @property
    def lam(self) -> float:
        """Lead per radian λ (m/rad) of the flight, signed so that λ ω_z < 0 (flanks move along +z)."""
        return -math.copysign(self.pitch / (2 * math.pi), self.omega_z) if self.omega_z else self.pitch / (2 * math.pi)

    @property
    def rho_S(self) -> float:
        """Shaft ratio ρ_S = R_S/R_C (thesis 2.3.1)."""
        return self.R_S / self.R_C

    @property
    def lift_side(self) -> float:
        """Sign of x on the side where the screw surfaces move up (v_y = ω_z x > 0): the thesis' left side."""
        return 1.0 if self.omega_z > 0 else -1.0


def conveyor_geometry(scene, n_pitches: int | None = None, *, shaft_radius: float | None = None,
                      omega_rpm: float | None = None) -> ConveyorGeometry:
    """Geometry of the ``scene``'s conveyor device (``device.kind: conveyor``); optional overrides of the shaft
    radius (m), the screw speed (rpm) and the number of pitches."""
    dev = scene.device
    if getattr(dev, "kind", None) != "conveyor":
        raise ConveyorError(f"device.kind = {getattr(dev, 'kind', None)!r}: the conveyor builder needs 'conveyor'")
    s = dev.screw
    R_S = s.shaft_radius if shaft_radius is None else float(shaft_radius)
    rpm = s.omega_rpm if omega_rpm is None else float(omega_rpm)
    n = int(round(s.length / s.pitch)) if n_pitches is None else int(n_pitches)
    if n_pitches is None and abs(n * s.pitch - s.length) > 1e-9 * s.length:
        raise ConveyorError(f"device.screw.length = {s.length!r}: must be a whole number of pitches "
                            f"(pitch = {s.pitch!r}) for the periodic conveyor")
    if n < 1:
        raise ConveyorError(f"n_pitches = {n!r}: must be >= 1")
    if not 0 < R_S < s.blade_radius < s.casing_radius:
        raise ConveyorError(f"shaft_radius = {R_S!r}: need 0 < R_S < R_B = {s.blade_radius} < R_C = "
                            f"{s.casing_radius} (m)")
    if not (math.isfinite(rpm) and rpm > 0):
        raise ConveyorError(f"omega_rpm = {rpm!r}: must be > 0 rpm")
    omega = rpm * 2 * math.pi / 60
    sense = -1.0 if s.rotation == "clockwise" else 1.0
    return ConveyorGeometry(R_S=R_S, R_B=s.blade_radius, R_C=s.casing_radius, pitch=s.pitch,
                            thickness=s.flight_thickness, n_pitches=n, omega=omega, omega_z=sense * omega)


def build_walls(g: ConveyorGeometry, material: int = 1):
    """``dem.walls.WallSet`` of casing (static), shaft and flight (turning about +z; ω set to 0 here, the run sets
    it with ``set_omega``). Walls extend one pitch past both ends of the periodic box. Returns (wallset, screw wall
    indices)."""
    import dem.walls as W  # numba wall kernels: not loaded by the sweep definitions (Snakefile) or the preflight

    o = np.zeros(3)
    Z = np.array([0.0, 0.0, 1.0])
    a, b = g.z0 - g.pitch, g.z0 + g.L + g.pitch
    rot = (o, Z, 0.0)
    ws = W.WallSet()
    ws.add_cylinder(o, Z, g.R_C, a, b, inner=True, material=material, name="casing")
    w_shaft = ws.add_cylinder(o, Z, g.R_S, a, b, inner=False, material=material, rotation=rot, name="shaft")
    w_flight = ws.add_helicoid(o, Z, g.pitch, g.R_S, g.R_B, g.thickness, a, b, handedness=1 if g.lam > 0 else -1,
                               phase=0.0, u_dir=(1.0, 0.0, 0.0), material=material, rotation=rot, name="flight")
    return ws, [w_shaft, w_flight]


def build_materials(scene, mu_pc: float | None = None):
    """MaterialTable: particles (0) and conveyor walls (1) from ``scene.particles`` / ``scene.walls``; pair values
    from ``scene.contacts`` (restitution, sliding μ_PP, μ_PC (or ``mu_pc``), rolling μ_r when the scene's
    rolling-friction effect is on)."""
    p, w, c = scene.particles, scene.walls, scene.contacts
    mt = MaterialTable()
    mt.add(Material("particle", p.youngs_modulus, p.poisson, p.density))
    mt.add(Material("conveyor", w.youngs_modulus, w.poisson, 7800.0))
    rolling = scene.effects.dem.rolling_friction != "none"
    mt.set_pair(0, 0, restitution=c.particle_particle.restitution, mu_slide=c.particle_particle.friction,
                mu_roll=c.particle_particle.rolling_friction if rolling else 0.0)
    mt.set_pair(0, 1, restitution=c.particle_wall.restitution,
                mu_slide=c.particle_wall.friction if mu_pc is None else float(mu_pc),
                mu_roll=c.particle_wall.rolling_friction if rolling else 0.0)
    return mt
