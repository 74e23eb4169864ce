"""DEM verification cases (``rollcomp verify dem``): contact theory, restitution, oblique impact, rolling, periodicity.

Each case function returns verify dicts ``{name, quantity, unit, expected, measured, rel_error, tolerance, passed,
parameters}`` with ``expected`` from theory:

* Hertz (Chung & Ooi 2011 tests 1, 2), e = 1: δmax = (15 m* v² / (16 Y* sqrt(R*)))^(2/5),
  Fmax = (4/3) Y* sqrt(R*) δmax^(3/2), t_c = 2 I δmax / v with I = ∫0^1 dx / sqrt(1 − x^(5/2)) = 1.4716
  (v the relative approach speed; rigid wall: Y_wall = ∞, R* = R, m* = m).
* Restitution: e_measured = −v_out / v_in against the input e (normal impact on a plane, no gravity).
* Oblique impact in gross sliding (rigid-body impulse theory, sphere on a plane, incidence θ from the normal):
  tangential restitution v_t'/v_t = 1 − μ (1 + e) / tan θ, rebound spin ω' = (5/2) μ (1 + e) v cos θ / R;
  valid while tan θ > (7/2) μ (1 + e).
* Oblique impact in the sticking regime (tan θ ≤ (7/2) μ (1 + e)): the rebound depends on the tangential spring,
  so ``expected`` is the same Hertz–Mindlin model integrated independently (dem/oblique_reference.py, RK4 at
  20 000 steps per contact); Chung & Ooi's normalised angles Ψ1, Ψ2 are in ``parameters`` (docs/dem-engine.md).
* CDT rolling: a sphere rolling without slip decelerates at (5/7) μ_r g.
* Periodic box (z periodic, no walls, no gravity): |ΔP| / Σ m|v| ≈ round-off, no particle lost.
"""
from __future__ import annotations

import math
import shutil
import tempfile

import numpy as np
from scipy import integrate

from dem.walls import WallSet
from pipeline.verification import Case, Catalogue

from .contact import ContactModel
from .engine import Simulation
from .setup import Callback, DemSetup, Particles, Periodic
from .materials import Material, MaterialTable
from .oblique_reference import oblique_reference, psi

__all__ = ["run_cases", "CATALOGUE", "hertz_theory", "hertz_case", "restitution_case", "oblique_case",
           "rolling_cdt_case",
           "periodic_momentum_case", "oblique_sticking_case", "CHUNG_OOI", "OBLIQUE_ANGLES", "STICKING_ANGLES",
           "RESTITUTIONS"]

I_HERTZ = integrate.quad(lambda x: 1.0 / math.sqrt(1.0 - x ** 2.5), 0.0, 1.0, limit=200)[0]

CHUNG_OOI = {
    "hertz_normal_sphere_sphere_glass": dict(kind="sphere", radius=0.010, speed=10.0, youngs=4.8e10, poisson=0.20,
                                             density=2800.0),
    "hertz_normal_sphere_sphere_limestone": dict(kind="sphere", radius=0.010, speed=10.0, youngs=2.0e10,
                                                 poisson=0.25, density=2500.0),
    "hertz_normal_sphere_wall_aluminium": dict(kind="wall", radius=0.10, speed=0.2, youngs=7.0e10, poisson=0.30,
                                               density=2699.0),
    "hertz_normal_sphere_wall_magnesium": dict(kind="wall", radius=0.10, speed=0.2, youngs=4.0e10, poisson=0.35,
                                               density=1800.0),
}
RESTITUTIONS = (0.20, 0.50, 0.83, 0.98)
OBLIQUE_ANGLES = (45.0, 60.0, 75.0)   # degrees from the normal, all in gross sliding for μ = 0.092, e = 0.98
STICKING_ANGLES = (5.0, 10.0, 20.0, 30.0)   # tan θ < 3.5 μ (1 + e), i.e. θ < 32.5° for alumina
ALUMINA = dict(youngs=3.8e11, poisson=0.23, density=4000.0, radius=2.5e-3, speed=3.9, mu=0.092, e=0.98)


def _catalogue():
    hz = [Case(n, q, 0.01, f"Hertz impact, closed form (Chung & Ooi 2011, test {1 if p['kind'] == 'sphere' else 2})")
          for n, p in CHUNG_OOI.items() for q in ("max_overlap", "max_force", "contact_time")]
    rs = [Case(f"restitution_e{round(100 * e):03d}", "restitution", 0.005, "the input restitution coefficient e "
               "(normal impact on a plane)") for e in RESTITUTIONS]
    ob = [Case(f"oblique_alumina_{round(a):d}", q, 0.02, "rigid-body impulse theory, gross sliding (Chung & Ooi "
               "2011, test 4)") for a in OBLIQUE_ANGLES for q in ("tangential_restitution", "rebound_spin")]
    st = [Case(f"oblique_alumina_{round(a):d}", q, 0.01, "Hertz-Mindlin integrated independently (RK4, "
               "dem/oblique_reference.py), sticking regime (Chung & Ooi 2011, test 4)")
          for a in STICKING_ANGLES for q in ("tangential_restitution", "rebound_spin")]
    return Catalogue(__name__, hz + rs + ob + st + [
        Case("rolling_cdt_deceleration", "deceleration", 0.02, "rolling sphere with CDT rolling friction: "
             "deceleration (5/7) mu_r g"),
        Case("periodic_momentum", "momentum_drift", 1e-12, "momentum conservation across the periodic boundary "
             "(absolute, relative to sum m|v|)"),
        Case("periodic_momentum", "particles_lost", 0.0, "no particle lost across the periodic boundary (absolute)"),
    ])


CATALOGUE = _catalogue()


_case = CATALOGUE.record   # one verification case (pipeline.verification.Catalogue.record)


def hertz_theory(m_eff, r_eff, y_eff, v_rel):
    """(δmax m, Fmax N, contact time s) of an elastic Hertz impact at relative speed v_rel."""
    dmax = (15.0 * m_eff * v_rel ** 2 / (16.0 * y_eff * math.sqrt(r_eff))) ** 0.4
    fmax = 4.0 / 3.0 * y_eff * math.sqrt(r_eff) * dmax ** 1.5
    return dmax, fmax, 2.0 * I_HERTZ * dmax / v_rel


def _plane_walls(material, normal=(0.0, 1.0, 0.0)):
    """The plane y = 0 from dem.walls (its shapes have their own verification cases)."""
    ws = WallSet()
    ws.add_plane((0.0, 0.0, 0.0), normal, material=material)
    return ws


def _crossings(t, d):
    """Contact start/end times by linear interpolation of the zero crossings of the overlap d(t)."""
    inside = d > 0
    i0 = int(np.argmax(inside))
    i1 = i0 + int(np.argmax(~inside[i0:]))
    if not inside.any() or i0 == 0 or i1 == i0 or inside[-1]:
        raise RuntimeError("trace does not hold one complete contact")
    ta = t[i0 - 1] + (t[i0] - t[i0 - 1]) * (-d[i0 - 1]) / (d[i0] - d[i0 - 1])
    tb = t[i1 - 1] + (t[i1] - t[i1 - 1]) * (-d[i1 - 1]) / (d[i1] - d[i1 - 1])
    return ta, tb, i1


def hertz_case(name, steps_per_contact=2000, tolerance=0.01, threads=1):
    """Chung & Ooi test 1 (sphere–sphere) or 2 (sphere–rigid wall), e = 1: three dicts."""
    p = CHUNG_OOI[name]
    R, v, Y, nu, rho = p["radius"], p["speed"], p["youngs"], p["poisson"], p["density"]
    m = rho * 4.0 / 3.0 * math.pi * R ** 3
    mt = MaterialTable()
    mt.add(Material("ball", Y, nu, rho))
    mt.set_pair(0, 0, restitution=1.0, mu_slide=0.0)
    if p["kind"] == "sphere":
        m_eff, r_eff, v_rel, y_eff = m / 2, R / 2, 2 * v, 1.0 / (2 * (1 - nu ** 2) / Y)
    else:
        mt.add(Material("rigid", math.inf, nu, rho))
        mt.set_pair(0, 1, restitution=1.0, mu_slide=0.0)
        m_eff, r_eff, v_rel, y_eff = m, R, v, Y / (1 - nu ** 2)
    dmax, fmax, tc = hertz_theory(m_eff, r_eff, y_eff, v_rel)
    dt = tc / steps_per_contact
    gap = 0.02 * dmax
    if p["kind"] == "sphere":
        parts = Particles([[-(R + gap / 2), 0, 0], [R + gap / 2, 0, 0]], [R, R], 0, [[v, 0, 0], [-v, 0, 0]])
        walls = None
    else:
        parts = Particles([[0, R + gap, 0]], [R], 0, [[0, -v, 0]])
        walls = _plane_walls(1)
    # sphere–wall: rolling "cdt" with μ_r = 0 (zero torque) shares the compiled variant of the other wall cases
    model = ContactModel(rolling="none" if walls is None else "cdt")
    sim = Simulation(DemSetup(materials=mt, dt=dt, particles=parts, gravity=(0, 0, 0), walls=walls,
                              contact=model, v_max=v_rel, threads=threads, progress=False))
    rec = []
    if p["kind"] == "sphere":
        def probe(s):
            rec.append((s.t, 2 * R - (s.position[1, 0] - s.position[0, 0]), abs(s.force[1, 0])))
    else:
        def probe(s):
            rec.append((s.t, R - s.position[0, 1], abs(s.force[0, 1])))
    probe(sim)
    sim.run(tc * 1.3 + 2 * gap / v_rel, callbacks=[Callback(1, probe)])
    a = np.array(rec)
    ta, tb, _ = _crossings(a[:, 0], a[:, 1])
    params = {"radius": R, "velocity": v, "relative_velocity": v_rel, "youngs_modulus": Y, "poisson": nu,
              "density": rho, "dt": dt, "wall_youngs_modulus": math.inf if p["kind"] == "wall" else None}
    return [_case(name, "max_overlap", "m", dmax, a[:, 1].max(), tolerance, params),
            _case(name, "max_force", "N", fmax, a[:, 2].max(), tolerance, params),
            _case(name, "contact_time", "s", tc, tb - ta, tolerance, params)]


def _impact(e, mu, angle_deg, R, v, Y, nu, rho, steps_per_contact, threads=1, rolling="cdt"):
    """Sphere hitting a plane (same material) at ``angle_deg`` from the normal; returns (v_out, ω_out, dt).

    μ_r = 0, so the CDT torque is identically zero; ``rolling="cdt"`` only shares the compiled kernel variant with
    the rolling case (fewer compilations in CI)."""
    mt = MaterialTable()
    mt.add(Material("ball", Y, nu, rho))
    mt.set_pair(0, 0, restitution=e, mu_slide=mu)
    m = rho * 4.0 / 3.0 * math.pi * R ** 3
    y_eff = 1.0 / (2 * (1 - nu ** 2) / Y)
    th = math.radians(angle_deg)
    vn = v * math.cos(th)
    _, _, tc = hertz_theory(m, R, y_eff, vn)
    dt = tc / steps_per_contact
    gap = 1e-3 * R
    parts = Particles([[0, R + gap, 0]], [R], 0, [[v * math.sin(th), -vn, 0]])
    sim = Simulation(DemSetup(materials=mt, dt=dt, particles=parts, gravity=(0, 0, 0), walls=_plane_walls(0),
                              contact=ContactModel(rolling=rolling), v_max=v, threads=threads, progress=False))
    sim.run(gap / vn + 1.5 * tc)
    if sim.position[0, 1] <= R:
        raise RuntimeError("sphere still in contact at the end of the impact run")
    return sim.velocity[0].copy(), sim.omega[0].copy(), dt


def restitution_case(e, radius=0.9e-3, speed=1.0, youngs=1e7, poisson=0.3, density=1560.0, steps_per_contact=1000,
                     tolerance=0.005):
    """Normal impact on a plane of the same material, no gravity: e = −v_out/v_in against the input e."""
    vout, _, dt = _impact(e, 0.0, 0.0, radius, speed, youngs, poisson, density, steps_per_contact)
    params = {"restitution_input": e, "radius": radius, "velocity": speed, "youngs_modulus": youngs,
              "wall_youngs_modulus": youngs, "poisson": poisson, "density": density, "dt": dt,
              "liggghts_3.8_measured": {0.2: 0.1999, 0.5: 0.49997, 0.83: 0.8300, 0.98: 0.9800}.get(e)}
    return [_case(f"restitution_e{round(100 * e):03d}", "restitution", "1", e, vout[1] / speed, tolerance, params)]


def oblique_case(angle_deg, steps_per_contact=1000, tolerance=0.02):
    """Chung & Ooi test 4 (alumina on alumina, μ = 0.092, e = 0.98) in gross sliding: two dicts."""
    a = ALUMINA
    R, v, mu, e = a["radius"], a["speed"], a["mu"], a["e"]
    th = math.radians(angle_deg)
    if not math.tan(th) > 3.5 * mu * (1 + e):
        raise ValueError(f"angle_deg = {angle_deg}: not in gross sliding (needs tan θ > 3.5 μ (1+e))")
    vout, wout, dt = _impact(e, mu, angle_deg, R, v, a["youngs"], a["poisson"], a["density"], steps_per_contact)
    vt, vn = v * math.sin(th), v * math.cos(th)
    et_exp = 1.0 - mu * (1 + e) / math.tan(th)
    w_exp = 2.5 * mu * (1 + e) * vn / R
    params = dict(a, angle_deg=angle_deg, dt=dt, theory="rigid-body impulse, gross sliding")
    name = f"oblique_alumina_{round(angle_deg):d}"
    return [_case(name, "tangential_restitution", "1", et_exp, vout[0] / vt, tolerance, params),
            _case(name, "rebound_spin", "rad/s", w_exp, abs(wout[2]), tolerance, params)]


def oblique_sticking_case(angle_deg, steps_per_contact=1000, tolerance=0.01, reference_steps=20_000):
    """Chung & Ooi test 4 in the sticking regime: engine against the independently integrated model (two dicts)."""
    a = ALUMINA
    R, v, mu, e = a["radius"], a["speed"], a["mu"], a["e"]
    th = math.radians(angle_deg)
    if math.tan(th) > 3.5 * mu * (1 + e):
        raise ValueError(f"angle_deg = {angle_deg}: in gross sliding (tan θ > 3.5 μ (1+e)); use oblique_case")
    vout, wout, dt = _impact(e, mu, angle_deg, R, v, a["youngs"], a["poisson"], a["density"], steps_per_contact)
    ref = oblique_reference(angle_deg, radius=R, speed=v, youngs=a["youngs"], poisson=a["poisson"],
                            density=a["density"], mu=mu, e=e, steps_per_contact=reference_steps)
    vt, vn = v * math.sin(th), v * math.cos(th)
    psi1 = psi(vt, vn, mu, e)
    params = dict(a, angle_deg=angle_deg, dt=dt, theory="Hertz-Mindlin integrated independently (RK4)",
                  reference_dt=ref["dt"], psi1=psi1, psi2_reference=psi(ref["v_contact"], vn, mu, e),
                  psi2_measured=psi(vout[0] + wout[2] * R, vn, mu, e), psi2_sliding_theory=psi1 - 7.0)
    name = f"oblique_alumina_{round(angle_deg):d}"
    return [_case(name, "tangential_restitution", "1", ref["v_x"] / vt, vout[0] / vt, tolerance, params),
            _case(name, "rebound_spin", "rad/s", abs(ref["omega"]), abs(wout[2]), tolerance, params)]


def rolling_cdt_case(radius=0.9e-3, mu_r=0.1, v0=0.05, youngs=1e7, poisson=0.3, density=1560.0, mu=0.5, g=9.81,
                     duration=0.05, tolerance=0.02, threads=1):
    """Sphere rolling without slip on a plane with CDT rolling friction: fitted deceleration vs (5/7) μ_r g."""
    mt = MaterialTable()
    mt.add(Material("ball", youngs, poisson, density))
    mt.set_pair(0, 0, restitution=0.5, mu_slide=mu, mu_roll=mu_r)
    m = density * 4.0 / 3.0 * math.pi * radius ** 3
    y_eff = 1.0 / (2 * (1 - poisson ** 2) / youngs)
    d_eq = (3 * m * g / (4 * y_eff * math.sqrt(radius))) ** (2.0 / 3.0)
    _, _, tc = hertz_theory(m, radius, y_eff, 0.01)
    dt = tc / 100
    r_c = radius - d_eq / 2
    parts = Particles([[0, radius - d_eq, 0]], [radius], 0, [[v0, 0, 0]], [[0, 0, -v0 / r_c]])
    sim = Simulation(DemSetup(materials=mt, dt=dt, particles=parts, gravity=(0, -g, 0), walls=_plane_walls(0),
                              contact=ContactModel(rolling="cdt"), v_max=1.0, threads=threads, progress=False))
    rec = []
    every = max(1, int(round(duration / dt / 500)))
    sim.run(duration, callbacks=[Callback(every, lambda s: rec.append((s.t, s.velocity[0, 0])))])
    a = np.array(rec)
    sel = a[:, 0] > 0.5 * a[-1, 0]
    if a[sel, 1].min() <= 0:
        raise RuntimeError("the sphere stopped inside the fit window")
    slope = np.polyfit(a[sel, 0], a[sel, 1], 1)[0]
    params = {"radius": radius, "rolling_friction": mu_r, "friction": mu, "gravity": g, "v0": v0,
              "youngs_modulus": youngs, "poisson": poisson, "density": density, "dt": dt, "rolling_model": "cdt"}
    return [_case("rolling_cdt_deceleration", "deceleration", "m/s^2", 5.0 / 7.0 * mu_r * g, -slope, tolerance,
                  params)]


def periodic_momentum_case(n_side=6, steps=2000, threads=1, tolerance=1e-12):
    """Periodic column along z (no walls, no gravity) of colliding frictional spheres drifting along z:
    momentum drift |ΔP| / Σ m|v| and particles lost across the boundary (two dicts)."""
    rng = np.random.default_rng(7)
    r0 = 1e-3
    mt = MaterialTable()
    mt.add(Material("p", 1e7, 0.3, 1500.0))
    mt.set_pair(0, 0, restitution=0.7, mu_slide=0.5, mu_roll=0.1)
    h = 2.05 * r0
    g = np.arange(n_side) * h
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    x += rng.uniform(-0.02, 0.02, x.shape) * r0
    L = n_side * h
    r = r0 * rng.uniform(0.9, 1.0, len(x))
    v = rng.normal(0.0, 0.3, x.shape)
    v[:, 2] += 1.0
    dt = 2e-6
    sim = Simulation(DemSetup(materials=mt, dt=dt, particles=Particles(x, r, 0, v), gravity=(0, 0, 0),
                              periodic=Periodic(-0.5 * h, L), contact=ContactModel(rolling="epsd2"), v_max=3.0,
                              threads=threads, progress=False))
    p0 = sim.momentum()
    scale = float(np.sum(sim.mass * np.linalg.norm(sim.velocity, axis=1)))
    n0 = sim.n
    z_start = sim.position[:, 2].copy()
    sim.run(steps * dt)
    drift = float(np.linalg.norm(sim.momentum() - p0) / scale)
    crossed = int(np.sum(np.abs(sim.position[:, 2] - z_start) > 0.5 * L))
    params = {"n_particles": n0, "steps": steps, "dt": dt, "length": L, "restitution": 0.7, "mu_slide": 0.5,
              "rolling": "epsd2", "mu_roll": 0.1, "rebuilds": sim.n_rebuilds, "wrapped_particles": crossed}
    return [_case("periodic_momentum", "momentum_drift", "1", 0.0, drift, tolerance, params),
            _case("periodic_momentum", "particles_lost", "1", 0.0, float(n0 - sim.n), 0.0, params)]


def _beside_liggghts(case, e):
    """Where ``liggghts`` is on PATH, run the same restitution case in LIGGGHTS and record its result beside ours."""
    if not shutil.which("liggghts"):
        return
    try:
        from dem.liggghts.cases import restitution_case as lig_case  # LIGGGHTS: only where it is on PATH
        with tempfile.TemporaryDirectory(prefix="rollcomp_lig_e_") as d:
            ref = lig_case(e, d)
        case["parameters"]["liggghts_measured_now"] = ref["measured"]
    except Exception as exc:  # noqa: BLE001  (the reference run is informative only)
        case["parameters"]["liggghts_measured_now"] = f"not run: {exc}"


def run_cases(quick: bool = False) -> list[dict]:
    """All DEM cases; ``quick`` uses coarser time steps (same tolerances)."""
    spc = 1000 if quick else 4000
    out = []
    for name in CHUNG_OOI:
        out += hertz_case(name, steps_per_contact=spc)
    for e in RESTITUTIONS:
        out += restitution_case(e, steps_per_contact=spc // 2)
        if not quick:
            _beside_liggghts(out[-1], e)
    for ang in OBLIQUE_ANGLES:
        out += oblique_case(ang, steps_per_contact=spc // 2)
    for ang in STICKING_ANGLES:
        out += oblique_sticking_case(ang, steps_per_contact=spc // 2)
    out += rolling_cdt_case()
    out += periodic_momentum_case(steps=500 if quick else 2000)
    return out
