"""Elasto-plastic adhesive normal force (Luding's linearised hysteretic law), thesis eqs. 4.1–4.3 = 5.1–5.4.

Effect ``cohesion: elastoplastic``; normal slot of :mod:`dem.contact.registry` (registered here as
``"elastoplastic"`` at import time). Units: stiffnesses N/m, overlaps m, forces N.

Per contact, with overlap δ > 0 and the history δ_max (largest overlap so far, one double in ``hist``):

* δ*_max = k_e^max / (k_e^max − k_p) · φ · 2 r_i r_j / (r_i + r_j)              (eq. 4.2; = ... φ 2R*, so a
  flat wall, r_j → ∞, gives 2 r_i, as MercuryDPM's "effective diameter" 2R*)
* δ_max ← min(max(δ_max, δ), δ*_max)                                          (history, capped at δ*_max)
* k_e(δ_max) = k_p + (k_e^max − k_p) δ_max / δ*_max                           (eq. 4.3; = k_e^max at the cap)
* δ_0 = (1 − k_p / k_e) δ_max                                                 (eq. 5.2)
* F_spring = max(k_e (δ − δ_0), −k_c δ)                                       (eq. 4.1)

  For δ ≤ δ*_max this is eq. 4.1 exactly: on loading (δ ≥ δ_max, history updated) k_e (δ − δ_0) = k_p δ; on
  unloading/reloading (δ_min < δ < δ_max) k_e (δ − δ_0); on the cohesive branch (δ ≤ δ_min) −k_c δ, with
  δ_min = (k_e − k_p) δ_max / (k_e + k_c) and the largest attraction k_c δ_min there. Above δ*_max the contact is
  the elastic "hard core" k_e^max (δ − δ_0*) with δ_0* = φ 2R* (loading and unloading alike), which is what makes
  eq. 5.6 hold (δ̂_0 = φ for δ̂_max ≥ φ/(1 − k̂_p)) and what the thesis' MercuryDPM code does.
  The cohesive branch is followed reversibly at fixed δ_max (eq. 4.1 as written); Luding's and MercuryDPM's reset
  of δ_max on that branch (reloading from it along a new k_e line) is not implemented (docs/cohesion.md).
  The contact ends at δ = 0, where −k_c δ reaches zero force; the engine computes every pair with δ > 0 whatever
  the sign of F_n and clears the history when δ ≤ 0.
* F_n = F_spring − γ v_n, γ = −2 β sqrt(m* k_p), β = ln e / sqrt(ln² e + π²)    (linear dashpot, kg/s)

  v_n = (v_i − v_j)·n (negative when approaching). γ makes a collision on the linear spring k_p (k_e^max = k_p,
  k_c = 0) end with restitution e exactly: e = exp(−π ζ / sqrt(1 − ζ²)), ζ = γ / (2 sqrt(m* k_p)); this is the
  thesis' choice (Table 5.1: e = 0.5, k_p = 500 N/m, m* = m/2 of r = 0.5 mm, ρ = 1500 → γ = 6.0e-3 N s/m). With
  plasticity and adhesion the effective restitution of an impact is lower (≈ e sqrt(k_p/k_e) before adhesion).

Returned: (F_n, |F_spring|). The tangential piece limits |F_t| ≤ μ |F_n| (total normal force, damping included,
as for Hertz); CDT rolling uses |F_spring| (a positive magnitude, so an adhesive contact still resists rolling
instead of driving it).

Params record per material pair (columns): 0 k_p, 1 k_e^max, 2 k_c (N/m), 3 C = (k_e^max − k_p)² / (k_e^max φ)
(N/m; k_e = min(k_p + C δ_max / (2R*), k_e^max)), 4 β (-), 5 φ (-). History: δ_max (1 value, m).

Materials: :class:`CohesiveMaterialTable` (a :class:`dem.materials.MaterialTable` with ``set_cohesion``) carries the
per-pair k_p, k_e^max, k_c, φ. Time step: the stiffest branch k_e^max sets the contact time
(:func:`contact_time`, :func:`time_scale`, :func:`critical_dt`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from ..materials import CompiledMaterials, DemInputError, MaterialTable
from .registry import Piece, register

__all__ = ["HISTORY", "NAMES", "force", "params", "CohesiveMaterialTable", "ElastoplasticPairs", "contact_time",
           "time_scale", "critical_dt", "THESIS_DT_FRACTION", "spring_force", "delta_star", "k_unload",
           "equilibrium_overlap", "delta_min", "damping_coefficient"]

HISTORY = 1
NAMES = ("k_p", "k_e_max", "k_c", "C", "beta", "phi")
THESIS_DT_FRACTION = 1.0 / 50.0     # thesis 4.4: dt <= t_c / 50 with t_c of the k_e^max oscillator


# ------------------------------------------------------------------------------------------- kernel
@njit(cache=True, fastmath=False)
def force(P, a, b, delta, vn, Rs, ms, hist, k, off):
    """Return (F_n total, |F_spring|) in N and update δ_max in ``hist[k, off]`` (see the module docstring)."""
    kp = P[a, b, 0]
    kem = P[a, b, 1]
    kc = P[a, b, 2]
    d2 = 2.0 * Rs
    dmax = hist[k, off]
    if delta > dmax:
        dmax = delta
    # cap at δ*_max, written as the cap of k_e (no division by k_e^max − k_p, so k_p = k_e^max is allowed)
    ke = kp + P[a, b, 3] * dmax / d2
    if ke >= kem:
        ke = kem
        dstar = kem * P[a, b, 5] * d2 / (kem - kp) if kem > kp else dmax
        if dmax > dstar:
            dmax = dstar
    hist[k, off] = dmax
    fs = ke * delta - (ke - kp) * dmax          # = k_e (δ − δ_0), δ_0 = (1 − k_p/k_e) δ_max
    fc = -kc * delta
    if fs < fc:
        fs = fc
    gamma = -2.0 * P[a, b, 4] * np.sqrt(ms * kp)
    return fs - gamma * vn, abs(fs)


def params(mat: CompiledMaterials) -> np.ndarray:
    """(n, n, 6) table [k_p, k_e^max, k_c, C, β, φ] from materials built by :class:`CohesiveMaterialTable`."""
    ep = getattr(mat, "elastoplastic", None)
    if ep is None:
        raise DemInputError("contact normal = 'elastoplastic' needs the cohesion parameters: build the materials "
                            "with dem.contact.normal_elastoplastic.CohesiveMaterialTable and call set_cohesion "
                            "for every pair")
    missing = np.argwhere(mat.pair_set & ~ep.known)
    if len(missing):
        a, b = (int(x) for x in missing[0])
        raise DemInputError(f"cohesion: pair ({a}, {b}) has set_pair values but no set_cohesion values "
                            "(k_p, k_e_max, k_c, phi); every pair needs both with cohesion: elastoplastic")
    with np.errstate(divide="ignore", invalid="ignore"):
        C = np.where(ep.known, (ep.k_e_max - ep.k_p) ** 2 / (ep.k_e_max * ep.phi), 0.0)
    return np.ascontiguousarray(np.stack([ep.k_p, ep.k_e_max, ep.k_c, C, mat.beta, ep.phi], axis=-1))


register("normal", "elastoplastic", Piece(force, HISTORY, params))


# ------------------------------------------------------------------------------------------- materials
@dataclass
class ElastoplasticPairs:
    """Per-pair tables (n × n): k_p, k_e_max, k_c (N/m), φ (-); ``known`` where set_cohesion gave them."""

    k_p: np.ndarray
    k_e_max: np.ndarray
    k_c: np.ndarray
    phi: np.ndarray
    known: np.ndarray

    def time_scale(self, radius, material, mats, wall_materials=()) -> float:
        """:func:`time_scale` for these tables (lets dem.timestep use it without importing this module)."""
        return time_scale(radius, material, mats, wall_materials)


def _check_cohesion(where, k_p, k_e_max, k_c, phi):
    vals = dict(k_p=k_p, k_e_max=k_e_max, k_c=k_c, phi=phi)
    for name, v in vals.items():
        try:
            ok = math.isfinite(float(v))
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise DemInputError(f"{where}: {name} = {v!r}, must be a finite number")
    k_p, k_e_max, k_c, phi = (float(vals[n]) for n in ("k_p", "k_e_max", "k_c", "phi"))
    if not k_p > 0:
        raise DemInputError(f"{where}: k_p = {k_p!r}, must be > 0 N/m")
    if not k_e_max >= k_p:
        raise DemInputError(f"{where}: k_e_max = {k_e_max!r}, must be >= k_p = {k_p!r} N/m (eq. 4.3)")
    if not k_c >= 0:
        raise DemInputError(f"{where}: k_c = {k_c!r}, must be >= 0 N/m")
    if not 0 < phi <= 1:
        raise DemInputError(f"{where}: phi = {phi!r}, must be in (0, 1] (plasticity depth, eq. 4.2)")
    return k_p, k_e_max, k_c, phi


@dataclass
class CohesiveMaterialTable(MaterialTable):
    """:class:`dem.materials.MaterialTable` plus per-pair cohesion parameters (``set_cohesion``).

    ``compile()`` attaches :class:`ElastoplasticPairs` as ``compiled.elastoplastic`` for :func:`params`.
    A non-adhesive, purely elastic pair (e.g. particle–wall, as the thesis' ch. 5 walls) is
    ``k_e_max = k_p, k_c = 0``.
    """

    _cohesion: dict = field(default_factory=dict)

    def set_cohesion(self, a, b, *, k_p: float, k_e_max: float, k_c: float, phi: float) -> None:
        """Set k_p, k_e^max, k_c (N/m) and the plasticity depth φ (-) for the pair (a, b) (names or indices)."""
        ia = self.index(a) if isinstance(a, str) else int(a)
        ib = self.index(b) if isinstance(b, str) else int(b)
        v = _check_cohesion(f"cohesion pair ({a}, {b})", k_p, k_e_max, k_c, phi)
        self._cohesion[(ia, ib)] = v
        self._cohesion[(ib, ia)] = v

    def compile(self) -> CompiledMaterials:
        cm = super().compile()
        n = cm.n
        tabs = np.zeros((4, n, n))
        tabs[3] = 1.0
        known = np.zeros((n, n), bool)
        for (a, b), v in self._cohesion.items():
            if a >= n or b >= n:
                raise DemInputError(f"cohesion pair ({a}, {b}): material index out of range 0..{n - 1}")
            tabs[:, a, b] = v
            known[a, b] = True
        cm.elastoplastic = ElastoplasticPairs(tabs[0], tabs[1], tabs[2], tabs[3], known)
        return cm


# ------------------------------------------------------------------------------------------- analytic helpers
def delta_star(k_p, k_e_max, phi, r_eff):
    """δ*_max = k_e^max/(k_e^max − k_p) φ 2R* (m), eq. 4.2 (2R* = 2 r_i r_j/(r_i + r_j)); inf if k_e^max = k_p."""
    return math.inf if k_e_max == k_p else k_e_max / (k_e_max - k_p) * phi * 2.0 * r_eff


def k_unload(delta_max, k_p, k_e_max, phi, r_eff):
    """k_e(δ_max), eq. 4.3 (N/m)."""
    ds = delta_star(k_p, k_e_max, phi, r_eff)
    return k_e_max if delta_max >= ds else k_p + (k_e_max - k_p) * delta_max / ds


def equilibrium_overlap(delta_max, k_p, k_e_max, phi, r_eff):
    """δ_0 (m): eq. 5.2 with k_e of eq. 4.3 and δ_max capped at δ*_max (dimensionless form: eq. 5.6)."""
    dm = min(delta_max, delta_star(k_p, k_e_max, phi, r_eff))
    return (1.0 - k_p / k_unload(dm, k_p, k_e_max, phi, r_eff)) * dm


def delta_min(delta_max, k_p, k_e_max, k_c, phi, r_eff):
    """δ_min = (k_e − k_p) δ_max / (k_e + k_c) (m), where the attraction k_c δ_min is largest."""
    dm = min(delta_max, delta_star(k_p, k_e_max, phi, r_eff))
    ke = k_unload(dm, k_p, k_e_max, phi, r_eff)
    return (ke - k_p) * dm / (ke + k_c)


def spring_force(delta, delta_max, k_p, k_e_max, k_c, phi, r_eff):
    """Eq. 4.1 written branch by branch (Python reference, N) for a given history δ_max ≥ δ (or loading)."""
    ds = delta_star(k_p, k_e_max, phi, r_eff)
    dm = min(max(delta_max, delta), ds)
    ke = k_unload(dm, k_p, k_e_max, phi, r_eff)
    d0 = (1.0 - k_p / ke) * dm
    if delta > ds:
        return k_e_max * (delta - d0)            # hard core above δ*_max
    if ke * (delta - d0) >= k_p * delta:
        return k_p * delta
    if -k_c * delta >= ke * (delta - d0):
        return -k_c * delta
    return ke * (delta - d0)


def damping_coefficient(restitution, m_eff, k_p):
    """γ = −2 β sqrt(m* k_p) (kg/s), β = ln e / sqrt(ln² e + π²)."""
    le = math.log(restitution)
    return -2.0 * le / math.sqrt(le * le + math.pi ** 2) * math.sqrt(m_eff * k_p)


def contact_time(k_e_max, m_eff, gamma=0.0):
    """Half period of the damped oscillator of the stiffest branch (s): π / sqrt(k/m* − (γ/2m*)²).

    ``gamma = 0`` (default) gives the undamped π sqrt(m*/k), a lower bound of the damped time (the safe choice).
    """
    if not (k_e_max > 0 and m_eff > 0):
        raise DemInputError(f"contact_time: k_e_max = {k_e_max!r} N/m and m_eff = {m_eff!r} kg must be > 0")
    w2 = k_e_max / m_eff - (gamma / (2.0 * m_eff)) ** 2
    if not w2 > 0:
        raise DemInputError(f"contact_time: damping gamma = {gamma!r} kg/s is overcritical for k = {k_e_max!r} N/m, "
                            f"m* = {m_eff!r} kg")
    return math.pi / math.sqrt(w2)


def time_scale(radius, material, mats, wall_materials=()) -> float:
    """Smallest contact time π sqrt(m*/k_e^max) (s) over the particle–particle (m* = m/2 of the smallest particle
    of each material) and particle–wall (m* = m) pairs; same arguments as :func:`dem.timestep.time_scales`."""
    ep = getattr(mats, "elastoplastic", None)
    if ep is None:
        raise DemInputError("time_scale: materials have no cohesion tables (use CohesiveMaterialTable)")
    radius = np.asarray(radius, float)
    material = np.asarray(material, int)
    t = math.inf
    for a in np.unique(material):
        ra = float(radius[material == a].min())
        m = float(mats.density[a]) * 4.0 / 3.0 * math.pi * ra ** 3
        for b in np.unique(material):
            if ep.known[a, b]:
                t = min(t, contact_time(float(ep.k_e_max[a, b]), m / 2.0))
        for b in wall_materials:
            if ep.known[a, b]:
                t = min(t, contact_time(float(ep.k_e_max[a, b]), m))
    return t


def critical_dt(k_e_max, m_eff, fraction=THESIS_DT_FRACTION):
    """Largest time step (s) for the stiffest branch: ``fraction`` × π sqrt(m*/k_e^max) (thesis: t_c/50)."""
    if not 0 < fraction <= 1:
        raise DemInputError(f"critical_dt: fraction = {fraction!r}, must be in (0, 1]")
    return fraction * contact_time(k_e_max, m_eff)
