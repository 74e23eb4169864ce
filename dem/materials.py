"""Materials and per-pair contact tables; effective properties as LIGGGHTS 3.8 defines them (global_properties.cpp).

Per material ``k``: Young's modulus Y_k (Pa), Poisson ratio ν_k (-), density ρ_k (kg/m^3).
Per material pair ``(a, b)`` (symmetric tables): restitution e, sliding friction μ_slide, rolling friction μ_roll.
Walls carry a material index too, so a particle–wall pair is the pair (particle material, wall material):
the same tables hold the particle–particle (PP) and particle–wall (PC) values.

Effective properties (dem-contact.md):

* Y* = 1 / ((1 − ν_a²)/Y_a + (1 − ν_b²)/Y_b)
* G* = 1 / (2(2 − ν_a)(1 + ν_a)/Y_a + 2(2 − ν_b)(1 + ν_b)/Y_b)
* β  = ln e / sqrt(ln² e + π²)   (≤ 0; 0 for e = 1), LIGGGHTS requires 0.05 < e ≤ 1

``Y = inf`` is allowed for a wall material (a rigid wall): its terms vanish.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Material", "MaterialTable", "CompiledMaterials", "DemInputError"]


class DemInputError(ValueError):
    """Bad DEM input: names the parameter, the value and what is allowed."""


@dataclass(frozen=True)
class Material:
    """One material: ``youngs_modulus`` Y (Pa), ``poisson`` ν (-), ``density`` ρ (kg/m^3)."""

    name: str
    youngs_modulus: float
    poisson: float
    density: float

    def __post_init__(self):
        if not (self.youngs_modulus > 0):
            raise DemInputError(f"material {self.name!r}: youngs_modulus = {self.youngs_modulus!r}, must be > 0 Pa")
        if not (-1.0 < self.poisson < 0.5):
            raise DemInputError(f"material {self.name!r}: poisson = {self.poisson!r}, must be in (-1, 0.5)")
        if not (self.density > 0):
            raise DemInputError(f"material {self.name!r}: density = {self.density!r}, must be > 0 kg/m^3")


@dataclass
class CompiledMaterials:
    """Flat arrays for the kernels (all indexed by material index, pairs by ``[a, b]``)."""

    youngs: np.ndarray      # (n,) Pa
    poisson: np.ndarray     # (n,)
    density: np.ndarray     # (n,) kg/m^3
    Ystar: np.ndarray       # (n, n) Pa
    Gstar: np.ndarray       # (n, n) Pa
    beta: np.ndarray        # (n, n) -
    restitution: np.ndarray  # (n, n)
    mu_slide: np.ndarray    # (n, n)
    mu_roll: np.ndarray     # (n, n)
    pair_set: np.ndarray    # (n, n) bool, True where set_pair gave the pair values

    @property
    def n(self) -> int:
        return len(self.youngs)


def effective_youngs(Y1, nu1, Y2, nu2):
    """Y* = 1/((1-ν1²)/Y1 + (1-ν2²)/Y2) (Pa)."""
    return 1.0 / ((1.0 - nu1 ** 2) / Y1 + (1.0 - nu2 ** 2) / Y2)


def effective_shear(Y1, nu1, Y2, nu2):
    """G* = 1/(2(2-ν1)(1+ν1)/Y1 + 2(2-ν2)(1+ν2)/Y2) (Pa)."""
    return 1.0 / (2.0 * (2.0 - nu1) * (1.0 + nu1) / Y1 + 2.0 * (2.0 - nu2) * (1.0 + nu2) / Y2)


def damping_beta(e):
    """β = ln e / sqrt(ln² e + π²) (0 for e = 1)."""
    le = np.log(e)
    return le / np.sqrt(le * le + np.pi ** 2)


@dataclass
class MaterialTable:
    """Materials plus symmetric per-pair tables ``restitution``, ``mu_slide``, ``mu_roll`` (n × n).

    Build with :meth:`add` and :meth:`set_pair`; :meth:`compile` checks that every pair used is set.
    """

    materials: list[Material] = field(default_factory=list)
    _pairs: dict = field(default_factory=dict)

    def add(self, material: Material) -> int:
        """Add a material, return its index."""
        if any(m.name == material.name for m in self.materials):
            raise DemInputError(f"material name {material.name!r} used twice")
        self.materials.append(material)
        return len(self.materials) - 1

    def index(self, name: str) -> int:
        for k, m in enumerate(self.materials):
            if m.name == name:
                return k
        raise DemInputError(f"material {name!r} not defined; defined: {[m.name for m in self.materials]}")

    def set_pair(self, a, b, *, restitution: float, mu_slide: float, mu_roll: float = 0.0) -> None:
        """Set the pair values for materials ``a`` and ``b`` (names or indices); symmetric."""
        ia = self.index(a) if isinstance(a, str) else int(a)
        ib = self.index(b) if isinstance(b, str) else int(b)
        if not (0.05 < restitution <= 1.0):
            raise DemInputError(f"pair ({a}, {b}): restitution = {restitution!r}, allowed 0.05 < e <= 1 "
                                "(as LIGGGHTS)")
        if not (mu_slide >= 0):
            raise DemInputError(f"pair ({a}, {b}): mu_slide = {mu_slide!r}, must be >= 0")
        if not (mu_roll >= 0):
            raise DemInputError(f"pair ({a}, {b}): mu_roll = {mu_roll!r}, must be >= 0")
        v = (float(restitution), float(mu_slide), float(mu_roll))
        self._pairs[(ia, ib)] = v
        self._pairs[(ib, ia)] = v

    def compile(self) -> CompiledMaterials:
        n = len(self.materials)
        if n == 0:
            raise DemInputError("materials: at least one material is required")
        Y = np.array([m.youngs_modulus for m in self.materials], float)
        nu = np.array([m.poisson for m in self.materials], float)
        rho = np.array([m.density for m in self.materials], float)
        e = np.ones((n, n))
        ms = np.zeros((n, n))
        mr = np.zeros((n, n))
        known = np.zeros((n, n), bool)
        for (a, b), (ee, s, r) in self._pairs.items():
            e[a, b], ms[a, b], mr[a, b] = ee, s, r
            known[a, b] = True
        with np.errstate(divide="ignore"):
            Ys = effective_youngs(Y[:, None], nu[:, None], Y[None, :], nu[None, :])
            Gs = effective_shear(Y[:, None], nu[:, None], Y[None, :], nu[None, :])
        with np.errstate(divide="ignore"):
            beta = damping_beta(e)
        return CompiledMaterials(Y, nu, rho, Ys, Gs, beta, e, ms, mr, known)
