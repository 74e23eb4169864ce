"""LIGGGHTS reference runs of single-contact cases, compared with theory (SI units).

- Hertz impact (Chung & Ooi 2011, tests 1 and 2), e = 1:
      δmax = (15 m* v² / (16 Y* sqrt(R*)))^(2/5),  Fmax = 4/3 Y* sqrt(R*) δmax^(3/2),
      t_c = 2 I δmax / v with I = ∫0^1 dx / sqrt(1 - x^(5/2)) = 1.47164  (t_c ≈ 2.868 (m*²/(R* Y*² v))^(1/5)),
  v the relative approach speed, Y* = 1/((1-ν1²)/Y1 + (1-ν2²)/Y2), R* = R1R2/(R1+R2), m* likewise; a rigid plane
  has Y2 → ∞ (here 1e20 Pa), R* = R1, m* = m1.
- Normal restitution: e = -v_out/v_in, expected the coefficientRestitution given to LIGGGHTS (no gravity).
- CDT rolling: a sphere rolling without slip on a plane decelerates at a = (5/7) μr g (torque μr kn δn R,
  with kn δn = m g at rest; a = M R / (I + m R²), I = 2/5 m R²).

Each ``*_case`` function writes a deck into ``workdir``, runs it with LIGGGHTS, and returns a dict in the verify
format: name, quantity, unit, expected, measured, rel_error, tolerance, passed, parameters.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from scipy import integrate

from .deck import Deck
from .runner import run_liggghts

__all__ = ["hertz_theory", "hertz_impact_case", "restitution_case", "rolling_cdt_case", "run_reference_cases",
           "CHUNG_OOI", "RESTITUTION_TARGETS"]

RIGID_Y = 1e20  # Pa: "rigid" wall material (hard_particles yes)

# Chung & Ooi (2011) test 1 (sphere-sphere, R = 0.010 m, ±10 m/s) and test 2 (sphere-plane, R = 0.10 m, 0.2 m/s)
CHUNG_OOI = {
    "hertz_normal_sphere_sphere_glass": dict(kind="sphere", radius=0.010, speed=10.0, youngs=4.8e10, poisson=0.20,
                                             density=2800.0),
    "hertz_normal_sphere_sphere_limestone": dict(kind="sphere", radius=0.010, speed=10.0, youngs=2.0e10, poisson=0.25,
                                                 density=2500.0),
    "hertz_normal_sphere_wall_aluminium": dict(kind="wall", radius=0.10, speed=0.2, youngs=7.0e10, poisson=0.30,
                                               density=2699.0),
    "hertz_normal_sphere_wall_magnesium": dict(kind="wall", radius=0.10, speed=0.2, youngs=4.0e10, poisson=0.35,
                                               density=1800.0),
}

_I_HERTZ = integrate.quad(lambda x: 1.0 / math.sqrt(1.0 - x ** 2.5), 0.0, 1.0, limit=200)[0]


def hertz_theory(m_eff, r_eff, y_eff, v_rel):
    """(δmax m, Fmax N, contact time s) of an elastic Hertz impact at relative approach speed v_rel."""
    dmax = (15.0 * m_eff * v_rel ** 2 / (16.0 * y_eff * math.sqrt(r_eff))) ** 0.4
    fmax = 4.0 / 3.0 * y_eff * math.sqrt(r_eff) * dmax ** 1.5
    return dmax, fmax, 2.0 * _I_HERTZ * dmax / v_rel


def _case(name, quantity, unit, expected, measured, tol, params):
    rel = abs(measured - expected) / abs(expected)
    return {"name": name, "quantity": quantity, "unit": unit, "expected": float(expected), "measured": float(measured),
            "rel_error": float(rel), "tolerance": float(tol), "passed": bool(rel <= tol), "parameters": params}


def _read_trace(path):
    data = np.loadtxt(path, comments="#", ndmin=2)
    if data.size == 0 or not np.all(np.isfinite(data)):
        raise RuntimeError(f"LIGGGHTS trace {path} is empty or not finite")
    return data


def _contact_metrics(step, overlap, force, dt):
    """max overlap, max force, and contact time (linear interpolation of the overlap zero crossings)."""
    inside = overlap > 0
    if not inside.any() or inside[-1] or inside[0]:
        raise RuntimeError("trace does not hold one complete contact (starts or ends in contact, or never touches)")
    i0 = int(np.argmax(inside))
    i1 = i0 + int(np.argmax(~inside[i0:]))
    t = step * dt
    ta = t[i0 - 1] + (t[i0] - t[i0 - 1]) * (0 - overlap[i0 - 1]) / (overlap[i0] - overlap[i0 - 1])
    tb = t[i1 - 1] + (t[i1] - t[i1 - 1]) * (0 - overlap[i1 - 1]) / (overlap[i1] - overlap[i1 - 1])
    return float(overlap.max()), float(np.abs(force).max()), float(tb - ta), i1


def hertz_impact_case(name, workdir, *, steps_per_contact=4000, tolerance=0.01, np_=1):
    """Chung & Ooi test 1 (two equal spheres approaching at ±speed) or test 2 (sphere on a rigid plane), e = 1.

    Returns three verify dicts (max_overlap, max_force, contact_time)."""
    p = CHUNG_OOI[name]
    R, v, Y, nu, rho = p["radius"], p["speed"], p["youngs"], p["poisson"], p["density"]
    m = rho * 4.0 / 3.0 * math.pi * R ** 3
    if p["kind"] == "sphere":
        m_eff, r_eff, v_rel = m / 2, R / 2, 2 * v
        y_eff = 1.0 / (2 * (1 - nu ** 2) / Y)
    else:
        m_eff, r_eff, v_rel = m, R, v
        y_eff = 1.0 / ((1 - nu ** 2) / Y + (1 - nu ** 2) / RIGID_Y)
    dmax, fmax, tc = hertz_theory(m_eff, r_eff, y_eff, v_rel)
    dt = tc / steps_per_contact
    gap = 0.02 * dmax  # start just apart
    L = 4 * R
    workdir = Path(workdir)
    if p["kind"] == "sphere":
        deck = Deck(box_lo=(-L, -L, -L), box_hi=(L, L, L), youngs=(Y,), poisson=(nu,), restitution=1.0,
                    friction=0.0, rolling="none", dt=dt, gravity=(0, 0, 0), skin=0.1 * R)
        x = np.array([[-(R + gap / 2), 0, 0], [R + gap / 2, 0, 0]])
        deck.add_particles(x, [R, R], rho, velocities=[[v, 0, 0], [-v, 0, 0]])
        deck.add_raw(f"variable ov equal {2 * R!r}-(x[2]-x[1])")
        deck.add_raw("variable f equal fx[2]")
    else:
        deck = Deck(box_lo=(-L, -L, -L / 4), box_hi=(L, L, L), youngs=(Y, RIGID_Y), poisson=(nu, nu),
                    restitution=1.0, friction=0.0, rolling="none", dt=dt, gravity=(0, 0, 0), skin=0.1 * R)
        deck.add_particles([[0, 0, R + gap]], [R], rho, velocities=[[0, 0, -v]])
        deck.add_plane("z", 0.0, 2)
        deck.add_raw(f"variable ov equal {R!r}-z[1]")
        deck.add_raw("variable f equal fz[1]")
    deck.add_raw("variable s equal step")
    deck.add_raw('fix trace all print 1 "${s} ${ov} ${f}" file trace.txt screen no title "# step overlap force"')
    n_steps = int(1.3 * steps_per_contact + 2 * gap / v_rel / dt) + 10
    deck.run(n_steps)
    deck.write(workdir)
    run_liggghts(workdir, np=np_)
    tr = _read_trace(workdir / "trace.txt")
    d_meas, f_meas, t_meas, _ = _contact_metrics(tr[:, 0], tr[:, 1], tr[:, 2], dt)
    params = {"radius": R, "velocity": v, "relative_velocity": v_rel, "youngs_modulus": Y, "poisson": nu,
              "density": rho, "dt": dt, "wall_youngs_modulus": RIGID_Y if p["kind"] == "wall" else None,
              "engine": "LIGGGHTS 3.8.0"}
    return [
        _case(name, "max_overlap", "m", dmax, d_meas, tolerance, params),
        _case(name, "max_force", "N", fmax, f_meas, tolerance, params),
        _case(name, "contact_time", "s", tc, t_meas, tolerance, params),
    ]


def restitution_case(e, workdir, *, radius=0.9e-3, speed=1.0, youngs=1e7, poisson=0.3, density=1560.0,
                     steps_per_contact=2000, tolerance=0.005):
    """Normal impact on a plane of the same material, no gravity; measured e = -v_out / v_in."""
    m = density * 4.0 / 3.0 * math.pi * radius ** 3
    y_eff = 1.0 / (2 * (1 - poisson ** 2) / youngs)
    _, _, tc = hertz_theory(m, radius, y_eff, speed)
    dt = tc / steps_per_contact
    L = 5 * radius
    deck = Deck(box_lo=(-L, -L, -radius), box_hi=(L, L, L), youngs=(youngs, youngs), poisson=(poisson, poisson),
                restitution=e, friction=0.0, rolling="none", dt=dt, gravity=(0, 0, 0), skin=0.1 * radius)
    gap = 1e-3 * radius
    deck.add_particles([[0, 0, radius + gap]], [radius], density, velocities=[[0, 0, -speed]])
    deck.add_plane("z", 0.0, 2)
    deck.add_raw(f"variable ov equal {radius!r}-z[1]")
    deck.add_raw("variable s equal step")
    deck.add_raw("variable vz equal vz[1]")
    deck.add_raw("variable f equal fz[1]")
    deck.add_raw('fix trace all print 1 "${s} ${ov} ${f} ${vz}" file trace.txt screen no title "# step ov f vz"')
    deck.run(int(1.5 * steps_per_contact + gap / speed / dt) + 10)
    workdir = Path(workdir)
    deck.write(workdir)
    run_liggghts(workdir)
    tr = _read_trace(workdir / "trace.txt")
    _, _, _, i_end = _contact_metrics(tr[:, 0], tr[:, 1], tr[:, 2], dt)
    e_meas = tr[i_end, 3] / speed
    params = {"restitution_input": e, "radius": radius, "velocity": speed, "youngs_modulus": youngs,
              "wall_youngs_modulus": youngs, "poisson": poisson, "density": density, "dt": dt,
              "engine": "LIGGGHTS 3.8.0"}
    return _case(f"restitution_e{round(100 * e):03d}", "restitution", "1", e, e_meas, tolerance, params)


def rolling_cdt_case(workdir, *, radius=0.9e-3, mu_r=0.1, v0=0.05, youngs=1e7, poisson=0.3, density=1560.0,
                     mu=0.5, g=9.81, duration=0.05, tolerance=0.02, model="cdt"):
    """Sphere rolling without slip on a plane; fits dv/dt over the second half of the run.

    model "cdt", or "epsd2" whose rolling spring saturates at the same torque μr |Fn| R while rolling."""
    m = density * 4.0 / 3.0 * math.pi * radius ** 3
    y_eff = 1.0 / (2 * (1 - poisson ** 2) / youngs)
    d_eq = (3 * m * g / (4 * y_eff * math.sqrt(radius))) ** (2.0 / 3.0)  # static Hertz overlap
    _, _, tc = hertz_theory(m, radius, y_eff, 0.01)
    dt = tc / 100
    L = 0.2
    rf = np.array([[mu_r, mu_r], [mu_r, mu_r]])
    deck = Deck(box_lo=(-L, -L, -radius), box_hi=(L, L, 4 * radius), youngs=(youngs, youngs),
                poisson=(poisson, poisson), restitution=0.5, friction=mu, rolling_friction=rf, rolling=model,
                dt=dt, gravity=(0, 0, -g), skin=0.2 * radius)
    r_c = radius - d_eq / 2
    deck.add_particles([[0, 0, radius - d_eq]], [radius], density, velocities=[[v0, 0, 0]],
                       omegas=[[0, v0 / r_c, 0]])
    deck.add_plane("z", 0.0, 2)
    deck.add_raw("variable s equal step")
    deck.add_raw("variable vx equal vx[1]")
    every = max(1, int(round(duration / dt / 500)))
    deck.add_raw(f'fix trace all print {every} "${{s}} ${{vx}}" file trace.txt screen no title "# step vx"')
    n_steps = int(duration / dt)
    deck.run(n_steps)
    workdir = Path(workdir)
    deck.write(workdir)
    run_liggghts(workdir)
    tr = _read_trace(workdir / "trace.txt")
    t, vx = tr[:, 0] * dt, tr[:, 1]
    sel = t > 0.5 * t[-1]
    if vx[sel].min() <= 0:
        raise RuntimeError("the sphere stopped inside the fit window: reduce duration or raise v0")
    slope = np.polyfit(t[sel], vx[sel], 1)[0]
    expected = 5.0 / 7.0 * mu_r * g
    params = {"radius": radius, "rolling_friction": mu_r, "friction": mu, "gravity": g, "v0": v0,
              "youngs_modulus": youngs, "poisson": poisson, "density": density, "dt": dt, "engine": "LIGGGHTS 3.8.0"}
    params["rolling_model"] = model
    return _case(f"rolling_{model}_deceleration", "deceleration", "m/s^2", expected, -slope, tolerance, params)


RESTITUTION_TARGETS = (0.2, 0.5, 0.83, 0.98)


def run_reference_cases(workdir, quick: bool = False) -> list:
    """Every LIGGGHTS reference case (verify-format dicts); quick uses 1000 steps per Hertz contact."""
    workdir = Path(workdir)
    out = []
    for name in sorted(CHUNG_OOI):
        out += hertz_impact_case(name, workdir / name, steps_per_contact=1000 if quick else 4000)
    for e in RESTITUTION_TARGETS:
        out.append(restitution_case(e, workdir / f"restitution_{e}"))
    out.append(rolling_cdt_case(workdir / "rolling_cdt"))
    out.append(rolling_cdt_case(workdir / "rolling_epsd2", model="epsd2"))
    return out
