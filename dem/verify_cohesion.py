"""Verification of the elasto-plastic adhesive contact (effect ``cohesion: elastoplastic``, thesis ch. 4–5).

``run_cases(quick)`` returns verify dicts ``{name, quantity, unit, expected, measured, rel_error, tolerance, passed,
parameters}`` (the lead wires them into ``rollcomp verify dem``; tests/dem_cohesion runs the same functions).
Expected values come from the thesis' equations, written out here independently of the kernel:

* ``cohesion_path_<regime>``: the composed pair kernel (normal elastoplastic + tangential history + rolling CDT,
  exactly what the engine runs) driven through load, unload, reload and pull-off; the largest deviation from
  eq. 4.1 (branch by branch, δ_max tracked here, k_e of eq. 4.3, δ*_max of eq. 4.2), relative to k_p δ_max.
* ``cohesion_delta0_<regime>``: zero crossing of the kernel's unloading force against δ_0 = (1 − k_p/k_e) δ_max
  (eq. 5.2).
* ``cohesion_max_attraction_<regime>``: the kink of the pull-off curve (intersection of the k_e and k_c branches
  found from the kernel's samples) against δ_min = (k_e − k_p) δ_max / (k_e + k_c) and the force −k_c δ_min.
* ``cohesion_damping``: F_n(δ, v_n) − F_n(δ, 0) against −γ v_n with γ = −2 β sqrt(m* k_p).
* ``cohesion_restitution_linear``: engine run, two spheres, k_e^max = k_p, k_c = 0 (a linear spring-dashpot):
  restitution against the input e.
* ``cohesion_equilibrium_<regime>``: engine run, two spheres pressed to δ_max (placed at that overlap at rest),
  released without gravity and carried along at a common speed (so the neighbour list is rebuilt many times and
  the history δ_max must survive the transfer); the final overlap against eq. 5.6, within 1 %.
* ``cohesion_uniaxial_*`` (reported): the FT4-like confined compression (dem.scenes.uniaxial): plastic set
  Δ̂_0 > 0, and the unloading/loading behaviour against eq. 4.11–4.12 (sanity bound only).
"""
from __future__ import annotations

import math

import numpy as np

from pipeline.verification import Case, Catalogue

from .contact import ContactModel, make_pair_kernel
from .contact import normal_elastoplastic as ep
from .engine import Simulation
from .setup import DemSetup, Particles
from .materials import Material
from .scenes.uniaxial import UniaxialSpec, run_uniaxial

__all__ = ["run_cases", "CATALOGUE",
           "path_cases", "damping_case", "restitution_case", "equilibrium_case", "uniaxial_cases",
           "eq41", "eq56", "PATH_PARAMS", "EQUILIBRIUM_REGIMES"]

# pair parameters of the path cases: MCC-like ratios of thesis Table 4.5 (k̂_p = 0.0492, φ = 0.137) with
# k_e^max = 5e3 N/m (Table 4.1) and a larger k̂_c = 0.1 so that the cohesive branch is well resolved
PATH_PARAMS = dict(k_p=246.0, k_e_max=5.0e3, k_c=500.0, phi=0.137, radius=3.125e-4, restitution=0.5,
                   density=1500.0)
# the pressed-and-released pair (r = 0.5 mm, ρ = 1500 kg/m^3 and k_e^max = 1000 N/m as thesis Table 5.1)
EQUILIBRIUM_REGIMES = {
    "plastic": dict(kp_hat=0.1, kc_hat=0.5, phi=0.2, dmax_hat=0.15),      # δ̂_max < φ/(1 − k̂_p) = 0.222
    "hard_core": dict(kp_hat=0.1, kc_hat=0.5, phi=0.2, dmax_hat=0.25),    # δ̂_max ≥ φ/(1 − k̂_p)
}


def _catalogue():
    out = []
    for regime in ("plastic", "hard_core"):
        out += [Case(f"cohesion_path_{regime}", "max_force_deviation", 1e-12, "eq. 4.1 branch by branch (k_e eq. 4.3, "
                     "delta*_max eq. 4.2), absolute, relative to k_p delta_max"),
                Case(f"cohesion_path_{regime}", "branch_point_force_deviation", 1e-12, "eq. 4.1 at the branch points "
                     "(absolute, relative to k_p delta_max)"),
                Case(f"cohesion_delta0_{regime}", "delta0", 1e-9, "delta_0 = (1 - k_p/k_e) delta_max (eq. 5.2)"),
                Case(f"cohesion_max_attraction_{regime}", "delta_min", 1e-9, "delta_min = (k_e - k_p) delta_max / "
                     "(k_e + k_c)"),
                Case(f"cohesion_max_attraction_{regime}", "max_attraction", 1e-9, "-k_c delta_min")]
    out += [Case("cohesion_damping", "damping_force", 1e-12, "-gamma v_n, gamma = -2 beta sqrt(m* k_p)"),
            Case("cohesion_restitution_linear", "restitution", 0.005, "the input restitution (linear spring-dashpot: "
                 "k_e^max = k_p, k_c = 0)")]
    out += [Case(f"cohesion_equilibrium_{regime}", "equilibrium_overlap", 0.01, "eq. 5.6 (pressed pair released, "
                 "carried across neighbour-list rebuilds)") for regime in EQUILIBRIUM_REGIMES]
    out += [Case("cohesion_uniaxial_plastic_set", "plastic_set", 1.0, "eq. 4.11 estimate (reported; passes on the "
                 "sanity bound 0 < plastic set < delta_max)"),
            Case("cohesion_uniaxial_unloading_slope", "slope_ratio_unloading_loading", 1.0, "eq. 4.12 estimate "
                 "(reported; passes on the sanity bound: unloading steeper than loading)")]
    return Catalogue(__name__, out)


CATALOGUE = _catalogue()


_case = CATALOGUE.record   # one verification case (pipeline.verification.Catalogue.record)


# ------------------------------------------------------------------------------------------- theory
def _ke(dmax, kp, kem, phi, r_pair):
    """k_e(δ_max) of eq. 4.3 with δ*_max of eq. 4.2 (r_pair = 2 r_i r_j/(r_i + r_j))."""
    dstar = kem / (kem - kp) * phi * r_pair
    return (kp + (kem - kp) * dmax / dstar) if dmax < dstar else kem, dstar


def eq41(delta, dmax, kp, kem, kc, phi, r_pair):
    """Normal spring force of eq. 4.1 for overlap δ and history δ_max (≥ δ, ≤ δ*_max), branch by branch."""
    ke, _ = _ke(dmax, kp, kem, phi, r_pair)
    d0 = (1.0 - kp / ke) * dmax                                   # eq. 5.2
    if ke * (delta - d0) >= kp * delta:
        return kp * delta
    if -kc * delta >= ke * (delta - d0):
        return -kc * delta
    return ke * (delta - d0)


def eq56(dmax_hat, kp_hat, phi):
    """Dimensionless equilibrium overlap δ̂_0 of eq. 5.6 (lengths / r, stiffnesses / k_e^max)."""
    if dmax_hat < phi / (1.0 - kp_hat):
        return (1.0 - kp_hat) ** 2 * dmax_hat ** 2 / (kp_hat * phi + (1.0 - kp_hat) ** 2 * dmax_hat)
    return phi


# ------------------------------------------------------------------------------------------- kernel-level cases
def _materials(p, wall=False):
    mt = ep.CohesiveMaterialTable()
    mt.add(Material("powder", p.get("youngs", 1.0e7), 0.3, p["density"]))
    mt.set_pair(0, 0, restitution=p["restitution"], mu_slide=p.get("mu", 0.5), mu_roll=p.get("mu_roll", 0.1))
    mt.set_cohesion(0, 0, k_p=p["k_p"], k_e_max=p["k_e_max"], k_c=p["k_c"], phi=p["phi"])
    return mt


class _PairDriver:
    """Calls the engine's composed pair kernel for one contact along n = x with prescribed overlap δ."""

    def __init__(self, p, rolling="cdt"):
        self.model = ContactModel(normal="elastoplastic", tangential="history", rolling=rolling)
        self.pair = make_pair_kernel(self.model)
        self.P = self.model.params(_materials(p).compile())
        self.H = max(1, self.model.history_layout()[3])
        self.hist = np.zeros((1, self.H))
        r = p["radius"]
        m = p["density"] * 4.0 / 3.0 * math.pi * r ** 3
        self.r, self.Rs, self.ms = r, r / 2.0, m / 2.0

    def __call__(self, delta, vn=0.0, dt=1e-7):
        Pn, Pt, Pr = self.P
        c = self.r - 0.5 * delta
        res = self.pair(Pn, Pt, Pr, 0, 0, delta, self.Rs, self.ms, c, c, 1.0, 0.0, 0.0, vn, 0.0, 0.0,
                        0.0, 0.0, 0.0, 0.0, 0.0, 0.0, self.hist, 0, dt)
        return res[0]

    @property
    def delta_max(self):
        return self.hist[0, self.model.history_layout()[0]]


def _segment(a, b, n):
    return np.linspace(a, b, n + 1)[1:]


def path_cases(regime="plastic", n=200):
    """Load → partial unload → reload past δ_max → pull-off to δ = 0, through the composed kernel."""
    p = dict(PATH_PARAMS)
    kp, kem, kc, phi = p["k_p"], p["k_e_max"], p["k_c"], p["phi"]
    r_pair = p["radius"]                                  # 2 r r / (r + r) = r
    drv = _PairDriver(p)
    dstar = kem / (kem - kp) * phi * r_pair
    d1, d2 = (0.4 * dstar, 0.7 * dstar) if regime == "plastic" else (0.8 * dstar, 1.3 * dstar)
    ke1, _ = _ke(min(d1, dstar), kp, kem, phi, r_pair)
    d01 = (1 - kp / ke1) * min(d1, dstar)
    path = np.concatenate([_segment(0.0, d1, n), _segment(d1, 0.5 * (d01 + d1), n // 2),
                           _segment(0.5 * (d01 + d1), d2, n), _segment(d2, 0.0, 4 * n)])
    # branch points of the final unloading inserted exactly
    dm2 = min(d2, dstar)
    ke2, _ = _ke(dm2, kp, kem, phi, r_pair)
    d02 = (1 - kp / ke2) * dm2
    dmin2 = (ke2 - kp) * dm2 / (ke2 + kc)
    dmax_t = 0.0
    F = np.empty(len(path))
    Fref = np.empty(len(path))
    for i, d in enumerate(path):
        F[i] = drv(d)
        dmax_t = max(dmax_t, d)
        dm = min(dmax_t, dstar)
        # above δ*_max: the hard core k_e^max (δ − δ0*) (eq. 4.1's k_e branch with the capped history)
        Fref[i] = (kem * (d - (1 - kp / kem) * dstar)) if d > dstar else eq41(d, dm, kp, kem, kc, phi, r_pair)
    scale = kp * dm2
    dev = float(np.max(np.abs(F - Fref))) / scale
    # at the branch points exactly: δ_max (loading end), δ_0, δ_min on a fresh contact with the same history
    drv.hist[:] = 0.0
    f_dmax = drv(d2)
    f_d0 = drv(d02)
    f_dmin = drv(dmin2)
    bp_dev = max(abs(f_dmax - (kp * d2 if d2 <= dstar else kem * (d2 - d02))), abs(f_d0),
                 abs(f_dmin + kc * dmin2)) / scale
    # δ0 as the zero crossing of the sampled final unloading, δ_min from the kink of the samples
    last = slice(len(path) - 4 * n, len(path))
    dd, ff = path[last], F[last]
    j = int(np.argmax(ff < 0.0))
    x0 = dd[j - 1] + (dd[j] - dd[j - 1]) * ff[j - 1] / (ff[j - 1] - ff[j])
    jm = int(np.argmin(ff))
    # lines through the two samples on each side of the kink (k_e branch: larger δ; k_c branch: smaller δ)
    s_e = (ff[jm - 2] - ff[jm - 1]) / (dd[jm - 2] - dd[jm - 1])
    s_c = (ff[jm + 1] - ff[jm + 2]) / (dd[jm + 1] - dd[jm + 2])
    xk = (ff[jm + 1] - ff[jm - 1] + s_e * dd[jm - 1] - s_c * dd[jm + 1]) / (s_e - s_c)
    fk = ff[jm - 1] + s_e * (xk - dd[jm - 1])
    params = {"k_p": kp, "k_e_max": kem, "k_c": kc, "phi": phi, "r_i": p["radius"], "r_j": p["radius"],
              "delta_max": d2, "delta_star": dstar, "k_e": ke2, "path_delta": "load 0->%.4g, unload, reload "
              "->%.4g, unload ->0 (%d samples)" % (d1, d2, len(path)), "n_samples": int(len(path))}
    name = f"cohesion_path_{regime}"
    return [_case(name, "max_force_deviation", "-", 0.0, dev, 1e-12, params),
            _case(name, "branch_point_force_deviation", "-", 0.0, bp_dev, 1e-12, params),
            _case(f"cohesion_delta0_{regime}", "delta0", "m", d02, x0, 1e-9, params),
            _case(f"cohesion_max_attraction_{regime}", "delta_min", "m", dmin2, xk, 1e-9, params),
            _case(f"cohesion_max_attraction_{regime}", "max_attraction", "N", kc * dmin2, -fk, 1e-9, params)]


def damping_case():
    """F_n(δ, v_n) − F_n(δ, 0) = −γ v_n, γ = −2 β sqrt(m* k_p), β = ln e / sqrt(ln² e + π²)."""
    p = dict(PATH_PARAMS)
    drv = _PairDriver(p, rolling="none")
    d = 0.3 * p["phi"] * p["radius"]
    drv(d)
    vn = -0.05
    diff = drv(d, vn) - drv(d, 0.0)
    le = math.log(p["restitution"])
    gamma = -2.0 * le / math.sqrt(le * le + math.pi ** 2) * math.sqrt(drv.ms * p["k_p"])
    params = {"restitution": p["restitution"], "k_p": p["k_p"], "m_eff": drv.ms, "v_n": vn, "delta": d}
    return [_case("cohesion_damping", "damping_force", "N", -gamma * vn, diff, 1e-12, params)]


# ------------------------------------------------------------------------------------------- engine cases
def _pair_sim(p, x_gap, v_rel, v_common=0.0, dt=None, max_overlap=0.5):
    r = p["radius"]
    mt = _materials(p)
    m = p["density"] * 4.0 / 3.0 * math.pi * r ** 3
    tc = ep.contact_time(p["k_e_max"], m / 2.0)
    dt = dt if dt is not None else ep.critical_dt(p["k_e_max"], m / 2.0)
    half = r - 0.5 * x_gap
    parts = Particles([[-half, 0, 0], [half, 0, 0]], [r, r], 0,
                      [[0.5 * v_rel, v_common, 0], [-0.5 * v_rel, v_common, 0]])
    sim = Simulation(DemSetup(materials=mt, dt=dt, particles=parts, gravity=(0, 0, 0),
                              contact=ContactModel(normal="elastoplastic", rolling="cdt"),
                              v_max=max(abs(v_rel), 1e-3), max_overlap=max_overlap, progress=False))
    return sim, tc, dt


def restitution_case(e=0.5, steps_per_contact=400):
    """Linear spring-dashpot limit (k_e^max = k_p, k_c = 0): restitution of a head-on impact = input e."""
    p = dict(PATH_PARAMS, k_e_max=PATH_PARAMS["k_p"], k_c=0.0, restitution=e)
    r = p["radius"]
    m = p["density"] * 4.0 / 3.0 * math.pi * r ** 3
    v = 0.05
    tc = ep.contact_time(p["k_p"], m / 2.0)
    sim, _, dt = _pair_sim(p, -0.01 * r, v, dt=tc / steps_per_contact)
    sim.run(3.0 * tc)
    v_out = sim.velocity[1, 0] - sim.velocity[0, 0]
    params = {"restitution": e, "k_p": p["k_p"], "k_e_max": p["k_e_max"], "k_c": 0.0, "radius": r,
              "density": p["density"], "v_in": v, "dt": dt}
    return [_case("cohesion_restitution_linear", "restitution", "-", e, v_out / v, 0.005, params)]


def equilibrium_case(regime="plastic", v_common=0.5, n_tau=14.0):
    """Pair pressed to δ_max, released (no gravity): final overlap against eq. 5.6 (1 %)."""
    g = EQUILIBRIUM_REGIMES[regime]
    r, rho, kem = 5.0e-4, 1500.0, 1000.0
    p = dict(radius=r, density=rho, k_e_max=kem, k_p=g["kp_hat"] * kem, k_c=g["kc_hat"] * kem, phi=g["phi"],
             restitution=0.5)
    dmax = g["dmax_hat"] * r
    sim, tc, dt = _pair_sim(p, dmax, 0.0, v_common=v_common)
    m = rho * 4.0 / 3.0 * math.pi * r ** 3
    gamma = ep.damping_coefficient(p["restitution"], m / 2.0, p["k_p"])
    t_end = n_tau * 2.0 * (m / 2.0) / gamma              # n_tau decay times of the oscillation amplitude
    sim.run(t_end)
    d = 2 * r - float(np.linalg.norm(sim.position[1] - sim.position[0]))
    expected = eq56(g["dmax_hat"], g["kp_hat"], g["phi"]) * r
    params = {"k_p": p["k_p"], "k_e_max": kem, "k_c": p["k_c"], "phi": g["phi"], "radius": r, "density": rho,
              "delta_max": dmax, "restitution": 0.5, "dt": dt, "t_end": t_end, "common_speed": v_common,
              "n_rebuilds": int(sim.n_rebuilds)}
    return [_case(f"cohesion_equilibrium_{regime}", "equilibrium_overlap", "m", expected, d, 0.01, params)]


def uniaxial_cases(quick=True, spec=None):
    """FT4-like confined compression (reported): plastic set and unloading slope against eq. 4.11–4.12.

    Sanity bounds only (``passed``): 0 < Δ̂_0 < Δ̂_max and an unloading slope steeper than the loading slope. The
    ``expected`` values are the eq. 4.11/4.12 estimates for a homogeneous bed (⟨δ̂⟩ ≈ Δ̂, eq. 4.7):
    Δ̂_0 = Δ̂_max (1 − k̂_p/k̂_e) and slope_unloading / slope_loading = k̂_e / k̂_p,
    k̂_e = k̂_p + (1 − k̂_p)² Δ̂_max / φ (≤ 1).
    """
    spec = spec or (UniaxialSpec.ci() if quick else UniaxialSpec())
    res = run_uniaxial(spec)
    a = res.analysis()
    params = dict(spec.as_dict(), **{k: a[k] for k in ("delta_max_hat", "delta0_hat", "k_e_hat_eq412",
                                                       "slope_loading", "slope_unloading", "p_peak",
                                                       "n_particles")})
    params["wall_time_s"] = res.wall_time
    dmax, d0, ke = a["delta_max_hat"], a["delta0_hat"], a["k_e_hat_eq412"]
    c1 = _case("cohesion_uniaxial_plastic_set", "plastic_set", "-", dmax * (1 - spec.kp_hat / ke), d0, 1.0, params)
    c1["passed"] = bool(0.0 < d0 < dmax)
    ratio = a["slope_unloading"] / a["slope_loading"]
    c2 = _case("cohesion_uniaxial_unloading_slope", "slope_ratio_unloading_loading", "-", ke / spec.kp_hat, ratio,
               1.0, params)
    c2["passed"] = bool(math.isfinite(ratio) and ratio > 1.0)
    return [c1, c2]


def run_cases(quick: bool = False) -> list[dict]:
    """All cohesion cases; ``quick`` runs the uniaxial bed at its small CI size."""
    out = []
    for regime in ("plastic", "hard_core"):
        out += path_cases(regime)
    out += damping_case()
    out += restitution_case()
    for regime in EQUILIBRIUM_REGIMES:
        out += equilibrium_case(regime)
    out += uniaxial_cases(quick=quick)
    return out
