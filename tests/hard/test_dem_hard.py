"""Hard cases of the DEM engine: the thesis' stiffness at the largest dt the guard allows, a screw jammed against a
closed end, a pinch with no clearance, and a dt above the guard. Each asserts a physical bound or a clear error.

Bounds used:

* energy of a dissipative bed: with no energy input (static walls, restitution < 1), E = KE + Σ m g y can only fall
  (E(t) = E0 − dissipated − stored elastic energy ≤ E0); an unstable integrator pumps energy in;
* overlap: a fraction of the smaller radius (0.02 r at the thesis' Y = 1e10 Pa and ≤ 1 m/s impacts, where Hertz
  gives δ/r ≈ 4e-3; 0.15 r for soft particles squeezed by a screw);
* containment: no particle centre leaves the casing (a thin two-sided wall lets a particle pushed past half its
  radius through; the run-time watch must stop the run first);
* speed: particles are driven only by walls moving at ≤ ω R_B; impacts above the guard's v_max = 1 m/s would void
  the Hertz contact time the dt was chosen from.
"""
import math
import re

import numpy as np
import pytest

from dem import (Callback, ContactModel, DemSetup, Material, MaterialTable, Particles, Simulation, SimulationError,
                 TimeStepError)
from dem import walls
from dem.timestep import check_dt, rayleigh_time, time_scales

CONTACT = ContactModel(rolling="cdt")          # the B050H scenes' contact model (one compiled kernel for all cases)


def _table32(youngs=1.0e10):
    """MCC particles and steel walls of Table 3.2 (Y_P may be softened for the screw cases)."""
    mt = MaterialTable()
    mt.add(Material("mcc", youngs, 0.30, 1560.0))
    mt.add(Material("steel", 1.8e11, 0.30, 7800.0))
    mt.set_pair(0, 0, restitution=0.83, mu_slide=0.53, mu_roll=0.25)
    mt.set_pair(0, 1, restitution=0.80, mu_slide=0.20, mu_roll=0.10)
    return mt


def _largest_dt(mt, radius, v_max=1.0):
    """The largest dt the guard accepts for these particles against steel walls (s)."""
    t_r, t_h = time_scales(radius, np.zeros(len(radius), int), mt.compile(), [1], v_max=v_max)
    return check_dt(1e-30, t_r, t_h), t_r, t_h


def _boxed_bed(dt_factor=1.0):
    """64 Table 3.2 particles (r = 0.9 mm ± 10 %) in a closed steel box, random velocities of 0.5 m/s."""
    r0, n_side = 0.9e-3, 4
    spacing = 2.3 * r0
    rng = np.random.default_rng(5)
    g = (np.arange(n_side) + 0.5) * spacing
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3)
    r = r0 * rng.uniform(0.9, 1.1, len(x))
    v = rng.normal(0.0, 0.5, x.shape)
    side = n_side * spacing
    ws = walls.WallSet()
    ws.add_box_faces((0, 0, 0), (side, side, side), material=1)
    mt = _table32()
    dt, t_r, t_h = _largest_dt(mt, r)
    sim = Simulation(DemSetup(materials=mt, dt=dt * dt_factor, particles=Particles(x, r, 0, v), walls=ws,
                              contact=CONTACT, v_max=1.0, max_overlap=0.02, dt_override=dt_factor > 1,
                              progress=False))
    return sim, side, dt, t_r


def _energy(sim):
    """KE (translation + rotation) + potential energy in g = (0, −9.81, 0) m/s² (J)."""
    return sim.kinetic_energy() + float(np.sum(sim.mass * 9.81 * sim.position[:, 1]))


def _max_pair_overlap(sim):
    d = np.linalg.norm(sim.position[:, None] - sim.position[None], axis=-1) + np.eye(sim.n)
    rmin = np.minimum(sim.radius[:, None], sim.radius[None])
    return float(np.max((sim.radius[:, None] + sim.radius[None] - d) / rmin))


def test_thesis_stiffness_at_the_largest_allowed_dt_stays_bounded():
    sim, side, dt, t_r = _boxed_bed()
    assert dt == pytest.approx(0.6 * t_r)               # Rayleigh-limited at Y = 1e10 Pa: 0.6 t_R ≈ 1.05 µs
    e0 = _energy(sim)
    energies = []
    sim.run(5000 * dt, callbacks=[Callback(25, lambda s: energies.append(_energy(s)))])   # watch: 0.02 r
    e = np.array(energies)
    assert np.all(np.isfinite(e)) and np.all(np.isfinite(sim.position))
    assert e.max() <= e0 * (1 + 1e-6), "energy grew in a bed with no energy input"
    assert e[-1] < 0.5 * e0                             # and the collisions did dissipate (many contacts happened)
    assert _max_pair_overlap(sim) < 0.02
    tol = 0.02 * sim.radius.max()
    assert np.all(sim.position - sim.radius[:, None] > -tol) and np.all(sim.position + sim.radius[:, None] < side + tol)


def test_four_times_the_guard_dt_is_not_bounded():
    """The same bed at 4x the guard's dt (about the thesis' 5 µs, forced with dt_override): the watch stops the
    run, which shows the bound above is a property of the dt, not of the bed."""
    sim, _, dt, t_r = _boxed_bed(dt_factor=4.0)
    with pytest.raises(SimulationError, match=r"overlap .* exceeds max_overlap = 0.02 .*particle id \d+.*dt ="):
        sim.run(5000 * dt)
    assert sim.step < 5000


def test_dt_above_the_guard_is_refused_before_any_step_and_the_suggested_dt_runs():
    """Table 3.2's own δt = 5e-6 s for its particles (Y = 1e10 Pa, r = 0.9 mm ± 10 %): refused when the
    simulation is built (no step taken); the message names t_R, t_H and a dt that works, and that dt runs bounded."""
    sim0, side, dt_ok, t_r = _boxed_bed()
    p = Particles(sim0.position.copy(), sim0.radius.copy(), 0, sim0.velocity.copy())
    ws = walls.WallSet()
    ws.add_box_faces((0, 0, 0), (side, side, side), material=1)
    with pytest.raises(TimeStepError) as err:     # raised by the constructor: no Simulation exists to step
        Simulation(DemSetup(materials=_table32(), dt=5.0e-6, particles=p, walls=ws, contact=CONTACT, v_max=1.0,
                            progress=False))
    msg = str(err.value)
    assert f"t_R = {t_r:.3g} s" in msg and "t_H = " in msg and "dt = 5e-06 s" in msg
    assert abs(t_r - rayleigh_time(0.81e-3, 1560.0, 1e10, 0.3)) < 1e-3 * t_r   # the smallest particle's t_R
    suggested = float(re.search(r"use dt <= ([0-9.eE+-]+) s", msg).group(1))
    assert 0.5 * dt_ok < suggested <= dt_ok
    sim = Simulation(DemSetup(materials=_table32(), dt=suggested, particles=p, walls=ws, contact=CONTACT, v_max=1.0,
                              max_overlap=0.02, progress=False))
    e0 = _energy(sim)
    sim.run(1000 * suggested)
    assert _energy(sim) <= e0 * (1 + 1e-6) and np.all(np.isfinite(sim.velocity))


# ------------------------------------------------------------------------------------------ screw against a closed end
R_S, R_B, R_C, PITCH, FLIGHT, LENGTH = 0.005, 0.012, 0.016, 0.015, 0.003, 0.030   # m; clearance R_C − R_B = 4 mm
RPM = 240.0


def _closed_screw(flight_clearance, max_overlap):
    """A 2-turn screw (shaft, flight) in a casing closed by discs at z = 0 and z = L (the closed gap), turning
    so that it conveys towards +z; the flight ends ``flight_clearance`` (m) from the discs (0: flush).

    Particles r = 1.5 mm ± 10 % (the quick scene's), Y = 1e7 Pa, at the largest dt the guard allows."""
    omega = RPM * 2 * math.pi / 60
    rot = ((0, 0, 0), (0, 0, 1), -omega)               # with a right-handed flight: conveys along +z
    ws = walls.WallSet()
    ws.add_cylinder((0, 0, 0), (0, 0, 1), R_C, 0.0, LENGTH, inner=True, material=1, name="casing")
    ws.add_cylinder((0, 0, 0), (0, 0, 1), R_S, 0.0, LENGTH, inner=False, material=1, rotation=rot, name="shaft")
    zc = flight_clearance + 0.5 * FLIGHT if flight_clearance > 0 else 0.0
    ws.add_helicoid((0, 0, 0), (0, 0, 1), PITCH, R_S, R_B, FLIGHT, zc, LENGTH - zc, handedness=1, material=1,
                    rotation=rot, name="flight")
    ws.add_disc((0, 0, 0), (0, 0, 1), R_C, material=1, name="back")
    ws.add_disc((0, 0, LENGTH), (0, 0, -1), R_C, material=1, name="closed_gap")
    wa = ws.compile()
    r0 = 1.5e-3
    rng = np.random.default_rng(7)
    spacing = 2.05 * r0 * 1.1
    g = np.arange(-R_C, R_C, spacing)
    x = np.stack(np.meshgrid(g, g, np.arange(0.0, LENGTH, spacing), indexing="ij"), -1).reshape(-1, 3)
    r = r0 * rng.uniform(0.9, 1.1, len(x))
    rho = np.hypot(x[:, 0], x[:, 1])
    keep = (rho < R_C - 1.1 * r) & (x[:, 2] > 1.1 * r) & (x[:, 2] < LENGTH - 1.1 * r)
    for i in np.flatnonzero(keep):
        keep[i] = all(walls.wall_distance(wa, w, 0.0, *x[i]) > 1.1 * r[i] for w in range(len(ws)))
    x, r = x[keep].copy(), r[keep]
    mt = _table32(1.0e7)
    dt, _, _ = _largest_dt(mt, r)
    sim = Simulation(DemSetup(materials=mt, dt=dt, particles=Particles(x, r, 0), walls=ws, contact=CONTACT,
                              v_max=1.0, max_overlap=max_overlap, progress=False))
    return sim, omega


def _contained(sim, tol):
    rho = np.hypot(sim.position[:, 0], sim.position[:, 1])
    z = sim.position[:, 2]
    return bool(np.all(rho < R_C + tol) and np.all(z > -tol) and np.all(z < LENGTH + tol))


def test_screw_jammed_against_a_closed_gap_keeps_overlaps_and_speeds_bounded():
    """1.2 turns at 240 rpm against the closed end with a 2 r clearance at the flight ends: the bed is pushed to
    the closed end, the overlaps stay below 0.15 r (the watch would stop the run otherwise), every particle stays
    inside and no particle is faster than the guard's v_max = 1 m/s."""
    sim, omega = _closed_screw(flight_clearance=0.003, max_overlap=0.15)
    z0 = float(np.mean(sim.position[:, 2]))
    vmax = []
    sim.run(0.3, callbacks=[Callback(50, lambda s: vmax.append(float(np.abs(s.velocity).max())))])
    assert np.all(np.isfinite(sim.position)) and np.all(np.isfinite(sim.velocity)) and np.all(np.isfinite(sim.force))
    assert float(np.mean(sim.position[:, 2])) > z0 + 0.1 * PITCH          # the screw did push the bed to the end
    assert float(np.max(sim.position[:, 2] + sim.radius)) > LENGTH          # ... and against the closed gap
    assert _max_pair_overlap(sim) < 0.15
    assert _contained(sim, tol=0.0)
    assert max(vmax) < 1.0                                                  # tip speed ω R_B = 0.30 m/s
    assert omega * R_B < max(vmax)                                          # the flight did hit particles


def test_screw_pinch_without_clearance_is_stopped_by_the_watch_before_any_particle_escapes():
    """The same screw with its flight flush with the closed end: the flight end face squeezes particles against
    the disc with no room to escape (a kinematic wall has no force limit), so the overlap grows past 0.15 r. The
    watch must stop the run with a clear error while every particle is still inside and every value finite."""
    sim, _ = _closed_screw(flight_clearance=0.0, max_overlap=0.15)
    with pytest.raises(SimulationError, match=r"overlap [0-9.]+ of the radius exceeds max_overlap = 0.15 for "
                                              r"particle id \d+ at position .*t_R = .*t_H = "):
        sim.run(0.3)
    assert np.all(np.isfinite(sim.position)) and np.all(np.isfinite(sim.velocity))
    assert _contained(sim, tol=0.0)            # centres on the inner side of every wall
