"""The runs: fill and settle with the screw at rest, tile a settled bed along the axis, and one sweep point (cut at
y = ε R_C, the screw at ω, the measurements over the gathering time)."""
from __future__ import annotations

import math
import time
from dataclasses import asdict

import numpy as np

from dem.contact import ContactModel
from dem.engine import Simulation
from dem.setup import Callback, DemSetup, Particles, Periodic

from .filling import _periodic_clear, lattice_fill
from .formulas import efficiency, fill_from_epsilon, occupied_area, screw_velocities
from .geometry import build_materials, build_walls, conveyor_geometry
from .measurements import LevelMeter, ThroughputMeter, WindowMean, velocity_means
from .settings import ConveyorError, ConveyorSettings

__all__ = ["settle", "tile_bed", "run_point"]


def _dt_for(scene, settings):
    """Time step (s): ``settings.dt`` if given, else the scene's ``dem.dt`` (the engine's guard checks it)."""
    return float(settings.dt if settings.dt is not None else scene.dem.dt)


def _setup(scene, settings, g, walls_arrays, x, r, v=None, mu_pc=None, dt=None):
    rolling = scene.effects.dem.rolling_friction
    return DemSetup(materials=build_materials(scene, mu_pc), dt=dt or _dt_for(scene, settings),
                    dt_override=scene.dem.dt_override,
                    particles=Particles(np.ascontiguousarray(x), np.ascontiguousarray(r), 0, velocity=v),
                    contact=ContactModel(rolling=rolling), gravity=(0.0, -scene.gravity, 0.0), walls=walls_arrays,
                    periodic=Periodic(g.z0, g.L), threads=settings.threads, seed=scene.seed,
                    skin=scene.dem.skin * scene.particles.radius, max_overlap=scene.dem.max_overlap,
                    progress=False)


def settle(scene, settings: ConveyorSettings, *, shaft_radius=None, log=None):
    """Fill the conveyor and settle it under gravity with the screw at rest (``settle_rounds`` rounds of
    lattice top-up + ``settle_time``). Returns dict(position, velocity, radius, n, top_y, kinetic_energy, dt,
    wall_s)."""
    settings.validate()
    g = conveyor_geometry(scene, settings.n_pitches, shaft_radius=shaft_radius)
    rng = np.random.default_rng(scene.seed)
    pm = scene.particles
    ws, _ = build_walls(g)
    arr = ws.compile()
    x = np.zeros((0, 3))
    r = np.zeros(0)
    v = np.zeros((0, 3))
    w0 = time.perf_counter()
    dt = _dt_for(scene, settings)
    ke = math.nan
    full_y = g.R_C - 3 * pm.r_max          # stop topping up once the settled top reaches this height
    for k in range(settings.settle_rounds):
        y_min = None if len(x) == 0 else float(np.percentile(x[:, 1], 99)) - 2 * pm.r_max
        P, rr = lattice_fill(g, pm.radius, pm.polydispersity, rng, y_min=y_min, gap=settings.lattice_gap)
        ok = _periodic_clear(P, rr, x, pm.r_max, g.L)
        x = np.vstack([x, P[ok]])
        r = np.concatenate([r, rr[ok]])
        v = np.vstack([v, np.zeros((int(ok.sum()), 3))])
        sim = Simulation(_setup(scene, settings, g, arr, x, r, v, dt=dt))
        sim.run(settings.settle_time)
        order = np.argsort(sim.ids)
        x, r, v = sim.position[order].copy(), sim.radius[order].copy(), sim.velocity[order].copy()
        ke = sim.kinetic_energy()
        if log:
            log(f"settle round {k + 1}/{settings.settle_rounds}: +{int(ok.sum())} particles, n = {len(x)}, "
                f"top y = {x[:, 1].max():.4g} m, E_kin = {ke:.3g} J, wall {time.perf_counter() - w0:.0f} s")
        if float(np.percentile(x[:, 1], 99.5)) >= full_y:
            break
    return dict(position=x, velocity=v, radius=r, n=len(x), top_y=float(x[:, 1].max()), kinetic_energy=ke, dt=dt,
                wall_s=time.perf_counter() - w0, R_S=g.R_S, n_pitches=g.n_pitches, L=g.L, seed=scene.seed)


def tile_bed(settled: dict, n: int, *, seed: int = 0, v_jitter: float = 1e-6) -> dict:
    """A settled bed of ``n`` pitches made of ``n`` axial copies of a settled bed of one period L (the flight is
    periodic with the pitch and L a multiple of it, so the copies meet exactly as in the longer box: same contacts,
    no new overlap). A random velocity jitter of ``v_jitter`` (m/s, far below the settled noise) breaks the exact
    periodicity so that longer-wave structures can develop once the screw turns."""
    n = int(n)
    if n < 1:
        raise ConveyorError(f"tile = {n!r}: must be an integer >= 1")
    L1 = float(settled["L"]) if "L" in settled else None
    if L1 is None:
        raise ConveyorError("tile_bed: the settled bed carries no period L (made by an older version)")
    x = np.asarray(settled["position"], float).copy()
    x[:, 2] = np.mod(x[:, 2], L1)
    m = len(x)
    X = np.vstack([x + [0.0, 0.0, k * L1] for k in range(n)])
    V = np.tile(np.asarray(settled["velocity"], float), (n, 1))
    V += np.random.default_rng(seed).normal(0.0, v_jitter, V.shape)
    out = dict(settled)
    out.update(position=X, velocity=V, radius=np.tile(np.asarray(settled["radius"], float), n), n=n * m,
               n_pitches=int(settled["n_pitches"]) * n, L=n * L1, tiled_from=int(settled["n_pitches"]))
    return out


def run_point(scene, settings: ConveyorSettings, settled: dict, *, epsilon: float, omega_rpm: float | None = None,
              mu_pc: float | None = None, log=None, final: dict | None = None) -> dict:
    """One sweep point: cut the settled bed at y = ε R_C, run the screw at ω, measure (see the package docstring).
    ``final``: if a dict is given, it receives the final ids, position, velocity and radius arrays."""
    import dem.walls as W  # numba wall kernels: not loaded by the sweep definitions (Snakefile) or the preflight
    settings.validate()
    fill_from_epsilon(epsilon)
    g = conveyor_geometry(scene, int(settled["n_pitches"]), shaft_radius=float(settled["R_S"]),
                          omega_rpm=omega_rpm)
    x, r, v = (np.asarray(settled[k], float) for k in ("position", "radius", "velocity"))
    keep = x[:, 1] <= epsilon * g.R_C
    if keep.sum() == 0:
        raise ConveyorError(f"epsilon = {epsilon!r}: no particle below y = ε R_C = {epsilon * g.R_C:.4g} m")
    x, r, v = x[keep], r[keep], v[keep]
    V_P = float(np.sum(4.0 / 3.0 * math.pi * r ** 3))
    ws, screw = build_walls(g)
    arr = ws.compile()
    dt = float(settled.get("dt") or _dt_for(scene, settings))
    sim = Simulation(_setup(scene, settings, g, arr, x, r, v, mu_pc=mu_pc, dt=dt))
    for w in screw:
        W.set_omega(arr, w, g.omega_z, 0.0)
    w0 = time.perf_counter()
    sim.run(settings.transient_time)
    t_g = sim.t
    if log:
        log(f"transient done: t = {t_g:.3g} s, n = {sim.n}, v_z mean = {sim.velocity[:, 2].mean():.3g} m/s, "
            f"wall {time.perf_counter() - w0:.0f} s")
    L = g.L
    planes = g.z0 + (np.arange(scene.device.n_sections) + 0.5) * (L / scene.device.n_sections)
    tm = ThroughputMeter(planes, L)
    n_slices = max(1, int(round(L / (settings.slice_length or 2 * scene.particles.radius))))
    lm = LevelMeter(g, n_slices, settings.level_window, t_g)
    vz_m = WindowMean(settings.level_window, t_g)
    vr_m = WindowMean(settings.level_window, t_g)
    ke_series = []

    def sample(s):
        tm.sample(s.t, s.ids, s.position[:, 2], s.radius)
        lm.sample(s.t, s.position)
        vz, vr = velocity_means(s.velocity)
        # the first sample opens the gathering; velocity windows take the samples after it
        if s.t > t_g + 0.5 * dt:
            vz_m.add(s.t, vz)
            vr_m.add(s.t, vr)
        ke_series.append(s.kinetic_energy())
        if not np.all(np.isfinite(s.position)):
            raise ConveyorError(f"non-finite particle position at t = {s.t} s")

    every = max(1, int(round(settings.snapshot_interval / dt)))
    sample(sim)
    sim.run(t_g + settings.gather_time, callbacks=[Callback(every, sample)])
    wall = time.perf_counter() - w0
    if final is not None:
        final.update(ids=sim.ids.copy(), position=sim.position.copy(), velocity=sim.velocity.copy(),
                     radius=sim.radius.copy(), t=sim.t)
    Vdot = tm.mean()
    vzs, vrs = screw_velocities(g.omega, g.pitch, g.R_S, g.R_C)
    eta, eta_phi = efficiency(Vdot, epsilon, g.omega, g.pitch, g.R_S, g.R_C, settings.packing_fraction)
    vz, vz_sd = vz_m.result()
    vr, vr_sd = vr_m.result()
    lv = lm.result()
    res = dict(epsilon=float(epsilon), fill=fill_from_epsilon(epsilon), omega_rpm=g.omega * 60 / (2 * math.pi),
               omega=g.omega, R_S=g.R_S, R_C=g.R_C, R_B=g.R_B, rho_S=g.rho_S, pitch=g.pitch, L=L,
               mu_pc=float(mu_pc if mu_pc is not None else scene.contacts.particle_wall.friction),
               mu_pp=float(scene.contacts.particle_particle.friction), n_particles=int(len(x)), particle_volume=V_P,
               throughput=Vdot, throughput_per_omega=Vdot / g.omega, throughput_planes=tm.per_plane().tolist(),
               throughput_flux=float(np.dot(tm.flux, tm.dts) / np.sum(tm.dts)), plane_z=planes.tolist(),
               throughput_std=float(np.std(np.asarray(tm.rates).mean(1))), S=float(occupied_area(epsilon, g.R_S,
                                                                                                  g.R_C)),
               v_z_screw=vzs, v_r_screw=vrs, v_z=vz, v_r=vr, v_z_std=vz_sd, v_r_std=vr_sd,
               v_z_norm=vz / vzs, v_r_norm=vr / vrs, eta=eta, eta_packing=eta_phi,
               eta_fill=Vdot / (V_P / L * vzs), packing_fraction=settings.packing_fraction, n_slices=n_slices,
               **lv, h_ratio=lv["h_R"] / lv["h_L"] if lv["h_L"] else math.nan,
               kinetic_energy_mean=float(np.mean(ke_series)), dt=dt, transient_time=settings.transient_time,
               gather_time=settings.gather_time, snapshot_interval=settings.snapshot_interval,
               level_window=settings.level_window, n_pitches=g.n_pitches, wall_s=wall, threads=settings.threads,
               bed_tiled_from=settled.get("tiled_from"), bed_n=int(len(settled["radius"])),
               settings=asdict(settings))
    bad = [k for k, val in res.items() if isinstance(val, float) and not math.isfinite(val)
           and k not in ("h_ratio",)]
    if bad:
        raise ConveyorError(f"non-finite measurements {bad} (ε = {epsilon}, ω = {res['omega_rpm']} rpm): too few "
                            "samples or an empty bed")
    if log:
        log(f"ε = {epsilon:+.2f} ω = {res['omega_rpm']:.1f} rpm: V̇ = {Vdot * 1e6:.3f} cm^3/s, η = {eta:.3f}, "
            f"h_L = {lv['h_L']:.3f}, h_R = {lv['h_R']:.3f}, wall {wall:.0f} s")
    return res
