"""The materials of a scene: the particles and the walls (Table 3.2; SI: kg/m³, m, Pa), their pair laws and the
cohesion of the elastoplastic adhesive contact."""
from __future__ import annotations

from pydantic import Field, model_validator

from .base import F, Model

__all__ = ["ParticleMaterial", "WallMaterial", "PairLaw", "Cohesion", "Contacts"]


class ParticleMaterial(Model):
    density: float = F(1560.0, unit="kg/m^3", doc="Particle (true) density ρ_P (Table 3.2, MCC).", gt=0, le=30000)
    radius: float = F(0.0009, unit="m", doc="Mean particle radius r_P (Table 3.2).", gt=0, le=0.05)
    polydispersity: float = F(0.10, unit="-", doc="Radii uniform in r_P (1 ± polydispersity) (3.2.3).",
                              ge=0, lt=1)
    youngs_modulus: float = F(1.0e10, unit="Pa", doc="Young's modulus Y_P (Table 3.2).", ge=1e4, le=1e12)
    poisson: float = F(0.30, unit="-", doc="Poisson ratio ν_P (Table 3.2).", ge=0, lt=0.5)

    @property
    def r_min(self) -> float:
        return self.radius * (1 - self.polydispersity)

    @property
    def r_max(self) -> float:
        return self.radius * (1 + self.polydispersity)


class WallMaterial(Model):
    youngs_modulus: float = F(1.8e11, unit="Pa", doc="Young's modulus Y_C of the conveyor parts (steel).",
                              ge=1e4, le=1e13)
    poisson: float = F(0.30, unit="-", doc="Poisson ratio ν_C.", ge=0, lt=0.5)


class PairLaw(Model):
    restitution: float = F(unit="-", doc="Normal coefficient of restitution e (LIGGGHTS requires 0.05 < e ≤ 1).",
                           gt=0.05, le=1)
    friction: float = F(unit="-", doc="Coulomb sliding friction coefficient μ.", ge=0, le=10)
    rolling_friction: float = F(unit="-", doc="Rolling friction coefficient μ_r.", ge=0, le=10)


class Cohesion(Model):
    """Parameters of the elasto-plastic adhesive law (effect ``cohesion: elastoplastic``), thesis eqs. 4.1–4.3."""
    k_p: float = F(1.0e3, unit="N/m", doc="Plastic (loading) stiffness k_p (eq. 4.1).", gt=0)
    k_e_max: float = F(5.0e3, unit="N/m", doc="Maximum elastic (unloading) stiffness k_e^max (eq. 4.3).", gt=0)
    k_c: float = F(5.0e2, unit="N/m", doc="Cohesive (adhesion) stiffness k_c (eq. 4.1).", ge=0)
    phi: float = F(0.05, unit="-", doc="Plasticity depth φ (eq. 4.2): δ*_max = k_e^max/(k_e^max − k_p) · φ · "
                                       "2 r_i r_j/(r_i + r_j).", gt=0, le=5)

    @model_validator(mode="after")
    def _stiff(self):
        if self.k_e_max < self.k_p:
            raise ValueError(f"k_e_max ({self.k_e_max}) must be >= k_p ({self.k_p})")
        return self


class Contacts(Model):
    """Pair laws; the two Coulomb/restitution laws have no defaults (every scene states its powder)."""
    particle_particle: PairLaw
    particle_wall: PairLaw
    cohesion: Cohesion = Field(default_factory=Cohesion)
    cohesion_wall: Cohesion | None = Field(None, description="Elasto-plastic law of particle–wall contacts; "
                                                             "default the particle values with k_c = 0 (walls "
                                                             "not adhesive, as in the thesis' chapter 5).")
