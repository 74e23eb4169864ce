"""Coarse-graining kernels φ(r, Δ) (thesis eq. 3.7 and the usual alternatives).

Every kernel is radial, has compact support of radius Δ (the CG width, metres) and integrates to one
over R^d, d = 1, 2, 3:

    φ_d(r, Δ) = C_d / Δ^d · f(|r| / Δ)              units 1/m^d

with the shape f(q) (f = 0 for q > 1):

- ``lucy`` (default, eq. 3.7):   f(q) = (1 + 3q)(1 − q)^3,
  C_1 = 5/4, C_2 = 5/π, C_3 = 105/(16π).
- ``gauss``: a Gaussian of standard deviation σ = Δ/3 cut at 3σ = Δ and renormalised,
  f(q) = exp(−(3q)²/2), C_d = 1 / ∫_{|x|<1} f d^d x with the closed forms
  ∫ = √(2π)/3 erf(3/√2) (d = 1), 2π/9 (1 − e^{−9/2}) (d = 2),
  (2π)^{3/2}/27 [erf(3/√2) − 3√(2/π) e^{−9/2}] (d = 3).
- ``heaviside``: f(q) = 1 for q ≤ 1 (uniform ball), C_1 = 1/2, C_2 = 1/π, C_3 = 3/(4π).

The shapes are Numba functions (used inside the binning loops of ``coarse_grain.fields``);
``weight`` is the NumPy reference used by the checks. Width convention: Δ is the support radius
for every kernel, so fields of different kernels are compared at equal support, not equal variance.

Closed forms used by the checks (Lucy): peak φ_3(0) = 105/(16πΔ³); second moment
∫ |r|² φ_3 d³r = Δ²/4 (from ∫_0^1 q^n f(q) dq = B(n+1, 4) + 3 B(n+2, 4)).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

__all__ = ["KERNELS", "KernelError", "normalisation", "weight", "shape_function", "lucy_moment"]

KERNELS = ("lucy", "gauss", "heaviside")


class KernelError(ValueError):
    """Unknown kernel name, bad width or dimension."""


@njit(cache=True, inline="always")
def lucy_shape(q):
    """Lucy shape (1 + 3q)(1 − q)^3 on q ∈ [0, 1], zero outside (eq. 3.7 without its prefactor)."""
    if q >= 1.0:
        return 0.0
    u = 1.0 - q
    return (1.0 + 3.0 * q) * u * u * u


@njit(cache=True, inline="always")
def gauss_shape(q):
    """Gaussian shape exp(−(3q)²/2) (σ = Δ/3) cut at q = 1 (3σ)."""
    if q >= 1.0:
        return 0.0
    return math.exp(-4.5 * q * q)


@njit(cache=True, inline="always")
def heaviside_shape(q):
    """Top-hat shape: 1 for q ≤ 1, 0 outside."""
    if q > 1.0:
        return 0.0
    return 1.0


_SHAPES = {"lucy": lucy_shape, "gauss": gauss_shape, "heaviside": heaviside_shape}


def _check(kernel: str, dim: int) -> None:
    if kernel not in KERNELS:
        raise KernelError(f"kernel={kernel!r} is unknown; allowed: {', '.join(KERNELS)}")
    if dim not in (1, 2, 3):
        raise KernelError(f"dim={dim!r} is not allowed; allowed: 1, 2, 3")


def shape_function(kernel: str):
    """The Numba shape function f(q) of ``kernel`` (compile-time constant for the binning loops)."""
    _check(kernel, 1)
    return _SHAPES[kernel]


def normalisation(kernel: str, dim: int) -> float:
    """Dimensionless C_d such that φ_d(r, Δ) = C_d/Δ^d f(|r|/Δ) integrates to one over R^d."""
    _check(kernel, dim)
    if kernel == "lucy":
        return {1: 5.0 / 4.0, 2: 5.0 / math.pi, 3: 105.0 / (16.0 * math.pi)}[dim]
    if kernel == "heaviside":
        return {1: 0.5, 2: 1.0 / math.pi, 3: 3.0 / (4.0 * math.pi)}[dim]
    e = math.erf(3.0 / math.sqrt(2.0))
    g = math.exp(-4.5)
    integral = {
        1: math.sqrt(2.0 * math.pi) / 3.0 * e,
        2: 2.0 * math.pi / 9.0 * (1.0 - g),
        3: (2.0 * math.pi) ** 1.5 / 27.0 * (e - 3.0 * math.sqrt(2.0 / math.pi) * g),
    }[dim]
    return 1.0 / integral


def weight(kernel: str, r, width: float, dim: int = 3) -> np.ndarray:
    """φ_d(r, Δ) in 1/m^d for distances ``r`` (m, array-like, ≥ 0) — NumPy reference evaluation."""
    _check(kernel, dim)
    if not (width > 0.0 and math.isfinite(width)):
        raise KernelError(f"width={width!r} must be a finite positive length in m")
    q = np.abs(np.asarray(r, dtype=float)) / width
    inside = q < 1.0 if kernel != "heaviside" else q <= 1.0
    if kernel == "lucy":
        f = (1.0 + 3.0 * q) * (1.0 - q) ** 3
    elif kernel == "gauss":
        f = np.exp(-4.5 * q * q)
    else:
        f = np.ones_like(q)
    return np.where(inside, f, 0.0) * normalisation(kernel, dim) / width**dim


def lucy_moment(n: int, dim: int) -> float:
    """Closed form of ∫_{R^d} |r|^n φ_d(r, Δ=1) d^d r for the Lucy kernel (Beta functions).

    ∫_0^1 q^m (1+3q)(1−q)^3 dq = B(m+1, 4) + 3 B(m+2, 4); the angular factor is 2, 2π, 4π for d = 1, 2, 3.
    Multiply by Δ^n for another width.
    """
    _check("lucy", dim)

    def beta(a, b):
        return math.gamma(a) * math.gamma(b) / math.gamma(a + b)

    m = n + dim - 1
    radial = beta(m + 1, 4) + 3.0 * beta(m + 2, 4)
    angular = {1: 2.0, 2: 2.0 * math.pi, 3: 4.0 * math.pi}[dim]
    return angular * normalisation("lucy", dim) * radial
