"""Run a B050H scene on LIGGGHTS: ``run_scene(scene, outdir, np=..., dry_run=...)`` (the DEM stage calls it).

The press is the one the Numba engine builds (:func:`dem.scenes.b050h.b050h_geometry`): every part is triangulated
(``dem.scenes.walls.part_triangles``, largest edge ``resolution``, default the mean particle radius) and written as
an STL; LIGGGHTS walls are triangle meshes (one mesh wall fix), with the same motion (screw parts about +z at the
signed ω_S, rolls about +x at ∓ω_R, right-hand rule); the loading gate is the primitive plane z = z4, switched off
after loading (LIGGGHTS 3.8 allows only one mesh wall fix; inside the device the gap is the only free section at z4).
Materials: particle atom type 1, wall type 2
(scene ``particles``, ``walls``, ``contacts``); Hertz + tangential history + the scene's rolling model; gravity −y.

Schedule (fixed in the deck, since LIGGGHTS cannot run the Numba stage's live steady-state test):
loading for ``dem.loading.max_time`` (screw at ``screw_speed_fraction`` ω_S, rolls still, gate on; ``prefill``:
the Numba engine's FCC pre-fill, ``pour``: insertion at ``insertion_rate`` up to ``target_particles``), then the
transient for ``dem.steady.max_transient_time`` (or ``transient_time``; gate off, full speeds, hopper topped up at
``insertion_rate`` in the top quarter of the hopper), then gathering from the next time the screw angle is a
multiple of 2π for ``gathering_periods`` T_S. Particles past the outlet z_out are deleted after every output
interval (``delete_atoms region ... compress no``, ids kept). Output: a ``dump custom`` per output interval, turned
into ``particles.h5`` (group "full" every ``full_snapshot_interval``, group "plane" during gathering: particles within
the CG half-width of z0, z1, z2) and ``throughput.h5`` (signed particle-volume crossings per interval, phase
labels), plus ``metrics.json``.

Refused with :class:`~dem.liggghts.deck.UnsupportedByLiggghts`: devices other than ``b050h``, the elasto-plastic
cohesion (no such model in LIGGGHTS-PUBLIC 3.8), periodic boundaries.
"""

from __future__ import annotations

import json
import math
import shlex
import sys
import time
from pathlib import Path

import numpy as np

from dem.scenes.b050h import b050h_geometry
from dem.scenes.prefill import prefill
from dem.scenes.walls import build_device_walls, part_triangles
from dem.walls.motion import last_alignment
from pipeline.atomic import write_json
from pipeline.contracts.liggghts_dump import iter_dumps
from pipeline.contracts.particles import ParticlesWriter
from pipeline.contracts.throughput import write_throughput

from .convert import frame_arrays, plane_crossings
from .deck import Deck, UnsupportedByLiggghts
from .mesh import lean_triangles
from .runner import liggghts_command, run_liggghts

__all__ = ["scene_deck", "run_scene"]

_PHASES = {"loading": 0, "transient": 1, "steady": 2, "gathering": 3}
_RADIUS_CLASSES = 5


def _check(scene):
    kind = getattr(scene.device, "kind", None)
    if kind != "b050h":
        raise UnsupportedByLiggghts(f"device.kind = {kind!r}: the LIGGGHTS scene runner builds 'b050h' scenes only")
    eff = scene.effects.dem
    if eff.cohesion != "none":
        raise UnsupportedByLiggghts(f"effects.dem.cohesion = {eff.cohesion!r}: LIGGGHTS-PUBLIC 3.8 has no "
                                    "elasto-plastic adhesive (Luding) Hertz model; use engine 'numba'")
    if eff.periodic:
        raise UnsupportedByLiggghts("effects.dem.periodic = true: the B050H press is not periodic")


def _radius_classes(r_mean, poly):
    """Midpoints of equal-width classes of the uniform radius distribution, equal number weights."""
    k = _RADIUS_CLASSES if poly > 0 else 1
    edges = np.linspace(r_mean * (1 - poly), r_mean * (1 + poly), k + 1)
    return 0.5 * (edges[1:] + edges[:-1]), np.full(k, 1.0 / k)


def _rotate(deck, name, part, fraction):
    """move/mesh rotate of a part at ``fraction`` of its signed ω about its axis (axis sign = sense of rotation)."""
    om = fraction * part.omega
    if om == 0:
        deck.stop_motion(name)
        return
    ax = math.copysign(1.0, om) * np.asarray(part.rot_axis, float)
    deck.set_rotation(name, tuple(map(float, part.rot_point)), tuple(map(float, ax)), 2 * math.pi / abs(om))


def scene_deck(scene, deck_dir, *, resolution: float | None = None, transient_time: float | None = None,
               flat_factor: float = 3.0, loading_time: float | None = None, gathering_time: float | None = None,
               align_gathering: bool = False, mesh: str = "lean", skin: float | None = None):
    """Write the deck, STL meshes and data file of ``scene`` into ``deck_dir``; returns the schedule (dict).

    ``resolution``: largest triangle edge of curved parts (m, default the mean radius); flat parts (rectangles,
    discs, annuli: exact at any size except their circular rims) use ``flat_factor`` times it, since LIGGGHTS' cost
    grows quickly with the triangle count. ``loading_time``, ``transient_time``, ``gathering_time`` (s) override the
    scene's dem.loading.max_time, dem.steady.max_transient_time and gathering_periods · T_S (short test runs);
    Gathering starts right after the transient (as the Numba runner does) with the phase origin at the last screw
    alignment (``plan["phase_origin"]``); ``align_gathering=True`` waits for the next alignment instead.
    ``mesh``: "lean" (default, :func:`dem.liggghts.mesh.lean_triangles`: the same polyhedral surfaces with the
    redundant subdivision along straight rulings dropped, roll side discs left out; ``flat_factor`` unused) or
    "uniform" (``dem.scenes.walls.part_triangles``, every edge ≤ ``resolution``, ``flat_factor`` on flat parts).
    ``skin`` (m): LIGGGHTS' Verlet skin, default the scene's ``dem.skin`` · r_P; not a physical parameter (lists are
    rebuilt when any particle or mesh node has moved half of it)."""
    _check(scene)
    deck_dir = Path(deck_dir)
    deck_dir.mkdir(parents=True, exist_ok=True)
    g = b050h_geometry(scene)
    sp, d = scene.particles, scene.dem
    res = float(resolution or sp.radius)
    dt = float(d.dt)
    n_out = max(1, int(round(d.output_interval / dt)))
    out_dt = n_out * dt
    T_S = float(scene.device.screw.period)
    if mesh not in ("lean", "uniform"):
        raise ValueError(f"mesh = {mesh!r}: allowed 'lean' or 'uniform'")
    meshes = {}
    for part in g.parts:
        if part.role.startswith("roll") and not scene.effects.dem.rolls:
            continue
        if mesh == "lean":
            meshes[part.name] = (part, *lean_triangles(part, res))
        else:
            flat = part.kind in ("rectangle", "disc", "annulus")
            meshes[part.name] = (part, *part_triangles(part, flat_factor * res if flat else res))
    allv = np.concatenate([v for _, v, _ in meshes.values()])
    lo0, hi0 = g.bounding_box()
    lo = [float(v) for v in np.minimum(allv.min(0), lo0) - 4 * g.r_max]
    hi = [float(v) for v in np.maximum(allv.max(0), hi0) + 4 * g.r_max]
    pp, pw = scene.contacts.particle_particle, scene.contacts.particle_wall
    deck = Deck(box_lo=tuple(lo), box_hi=tuple(hi), youngs=(sp.youngs_modulus, scene.walls.youngs_modulus),
                poisson=(sp.poisson, scene.walls.poisson),
                restitution=[[pp.restitution, pw.restitution], [pw.restitution, pw.restitution]],
                friction=[[pp.friction, pw.friction], [pw.friction, pw.friction]],
                rolling_friction=[[pp.rolling_friction, pw.rolling_friction],
                                  [pw.rolling_friction, pw.rolling_friction]],
                rolling=scene.effects.dem.rolling_friction, dt=dt, gravity=(0.0, -scene.gravity, 0.0),
                skin=float(skin if skin is not None else d.skin * sp.radius), thermo_every=n_out * 10)
    rng = np.random.default_rng(scene.seed)
    lm = d.loading
    if lm.mode == "prefill":
        x, r = prefill(g, build_device_walls(g), sp.radius, sp.polydispersity, rng)
        if len(x) > lm.target_particles:
            keep = np.sort(np.argsort(x[:, 1] + 1e-3 * rng.random(len(x)))[:lm.target_particles])
            x, r = x[keep], r[keep]
        deck.add_particles(x, r, sp.density)
    f_load = float(lm.screw_speed_fraction)
    gate = None
    for name, (part, V, F) in meshes.items():
        if part.role == "gate":
            # LIGGGHTS 3.8 takes one mesh wall fix only, so the gate is the primitive plane z = z4 (the gate's
            # plane): inside the device the only free section at z4 is the gap the gate rectangle covers
            gate = deck.add_plane("z", float(part.params["corner"][2]), 2)
            continue
        deck.add_mesh_arrays(name, V, F, 2, deck_dir)
        if part.role == "screw" and f_load > 0:
            _rotate(deck, name, part, f_load)
    m = 1.05 * g.r_max
    ins_lo = (-g.hopper_w / 2 + m, g.hopper_h - 0.25 * (g.hopper_h - g.R_C), g.hopper_z0 + m)
    ins_hi = (g.hopper_w / 2 - m, g.hopper_h - m, g.hopper_z1 - m)
    radii, weights = _radius_classes(sp.radius, sp.polydispersity)
    seed = 15485863 + 2 * int(scene.seed)
    ins = None
    if lm.mode == "pour":
        ins = deck.add_insertion(ins_lo, ins_hi, radii=radii, weights=weights, density=sp.density,
                                 rate=lm.insertion_rate, n_particles=lm.target_particles, insert_every=n_out,
                                 seed=seed, all_in=False)
    deck.add_dump(n_out)
    ob = [lo[0], hi[0], lo[1], hi[1], g.z_out, hi[2]]
    deck.add_raw("region outlet block " + " ".join(repr(float(v)) for v in ob) + " units box")
    # --- schedule (steps, multiples of the output interval)
    k_load = max(1, int(math.ceil((lm.max_time if loading_time is None else loading_time) / out_dt - 1e-9)))
    t_load = k_load * out_dt
    t_tr = float(d.steady.max_transient_time if transient_time is None else transient_time)
    th = g.omega_screw * f_load * t_load  # screw angle at the end of loading
    t_min = t_load + t_tr
    th_min = th + g.omega_screw * t_tr
    n_rev = math.ceil(abs(th_min) / (2 * math.pi) - 1e-9)
    t_gather = t_load + (n_rev * 2 * math.pi - abs(th)) / abs(g.omega_screw) if g.omega_screw else t_min
    if not align_gathering:
        t_gather = t_min
    k_gather = int(math.ceil(t_gather / out_dt - 1e-9))
    # phase origin: last time <= the gathering start when θ ≡ 0 mod 2π (θ = ω f t_load + ω (t − t_load))
    origin = last_alignment(k_gather * out_dt, th + g.omega_screw * (k_gather * out_dt - t_load), g.omega_screw)
    t_gath = d.gathering_periods * T_S if gathering_time is None else float(gathering_time)
    k_end = k_gather + max(1, int(math.ceil(t_gath / out_dt - 1e-9)))

    def chunk():
        deck.run(n_out)
        deck.add_raw("delete_atoms region outlet compress no")

    for _ in range(k_load):
        chunk()
    # --- operational: gate off, full speeds, top-up
    if ins is not None:
        deck.remove_fix(ins)
    if gate is not None:
        deck.remove_fix(gate)
    for name, (part, V, F) in meshes.items():
        if part.role == "screw" or part.role.startswith("roll"):
            _rotate(deck, name, part, 1.0)
    if scene.effects.dem.insertion:
        deck.add_insertion(ins_lo, ins_hi, radii=radii, weights=weights, density=sp.density,
                           rate=lm.insertion_rate, n_particles=max(1, int(lm.insertion_rate * (k_end - k_load)
                                                                          * out_dt)),
                           insert_every=n_out, seed=seed + 4, all_in=False)
    for _ in range(k_end - k_load):
        chunk()
    path = deck.write(deck_dir)
    plan = {"deck": str(path), "dt": dt, "steps_per_output": n_out, "output_interval": out_dt,
            "t_transient": k_load * out_dt, "t_gathering": k_gather * out_dt, "t_end": k_end * out_dt,
            "phase_origin": origin,
            "screw_period": T_S, "planes": list(map(float, g.planes)), "cg_planes": list(map(float, g.planes[:3])),
            "cg_half_width": float(scene.cg_width + sp.r_max), "z_out": float(g.z_out),
            "particles_initial": int(len(x)) if lm.mode == "prefill" else 0,
            "meshes": sum(p.role != "gate" for p, _, _ in meshes.values()),
            "triangles": int(sum(len(F) for p, _, F in meshes.values() if p.role != "gate")), "resolution": res,
            "mesh": mesh, "skin": deck.skin}
    (deck_dir / "schedule.json").write_text(json.dumps(plan, indent=1))
    return plan


def _convert(scene, deck_dir, outdir, plan):
    dt = plan["dt"]
    planes = np.asarray(plan["planes"])
    cg = np.asarray(plan["cg_planes"])
    half = plan["cg_half_width"]
    full_every = max(1, int(round(scene.dem.full_snapshot_interval / plan["output_interval"])))
    t_tr, t_ga, t_end = plan["t_transient"], plan["t_gathering"], plan["t_end"]
    tol = 0.5 * plan["output_interval"]
    times, rates, phase, count, ke = [], [], [], [], []
    prev = None
    n_plane = n_all = n_snap = 0
    attrs = {"scene": scene.name, "cg_planes": cg.tolist(), "cg_half_width": half, "dt": dt, "engine": "liggghts"}
    with ParticlesWriter(outdir / "particles.h5", scene_text=scene.source_text, attrs=attrs) as w:
        for k, fr in enumerate(iter_dumps(Path(deck_dir) / "post" / "dump.*.txt")):
            a = frame_arrays(fr)
            t = fr.timestep * dt
            if k % full_every == 0:
                w.add_snapshot(t, **a, group="full")
            gathering = t >= t_ga - tol
            if gathering:
                z = a["position"][:, 2]
                near = np.any(np.abs(z[:, None] - cg[None, :]) < half, axis=1)
                w.add_snapshot(t, **{key: v[near] for key, v in a.items()}, group="plane")
                n_plane += int(near.sum())
                n_all += len(z)
                n_snap += 1
            if prev is not None:
                vol = plane_crossings(prev[0], prev[1], a["ids"], a["position"][:, 2], a["radius"], planes)
                times.append(t)
                rates.append(vol / (t - prev[2]))
                # the rate at t is over (t_prev, t]: label the interval by its start
                t0 = prev[2]
                phase.append(_PHASES["gathering"] if t0 >= t_ga - tol else
                             _PHASES["transient"] if t0 >= t_tr - tol else _PHASES["loading"])
                count.append(len(a["ids"]))
                m, r = a["mass"], a["radius"]
                ke.append(0.5 * np.sum(m * np.sum(a["velocity"] ** 2, 1))
                          + 0.2 * np.sum(m * r ** 2 * np.sum(a["omega"] ** 2, 1)))
            prev = (a["ids"], a["position"][:, 2].copy(), t)
    R = np.asarray(rates, float).reshape(len(times), len(planes))
    write_throughput(outdir / "throughput.h5", plane_z=planes, times=np.asarray(times), volume_rate=R,
                     scene_text=scene.source_text,
                     extra={"particle_count": np.asarray(count, float), "kinetic_energy": np.asarray(ke)},
                     phase=np.asarray(phase, np.int8), plane_names=["z0", "z1", "z2", "z3", "z4"][:len(planes)],
                     attrs={"scene": scene.name, "period": plan["screw_period"], "engine": "liggghts",
                            **({"phase_origin": plan["phase_origin"]} if "phase_origin" in plan else {})})
    gat = np.asarray(phase) == _PHASES["gathering"]
    return {"mean_volume_rate_gathering": R[gat].mean(0).tolist() if gat.any() else None,
            "particles_final": int(count[-1]) if count else None, "plane_snapshots": n_snap,
            "plane_snapshot_fraction": n_plane / n_all if n_all else None}


def run_scene(scene, outdir, *, np: int | None = None, dry_run: bool = False, timeout: float | None = None,
              **deck_kw) -> dict:
    """Write the deck of ``scene`` into ``outdir/liggghts``; unless ``dry_run``, run it on ``np`` ranks and write
    particles.h5, throughput.h5 and metrics.json into ``outdir``. ``deck_kw`` go to :func:`scene_deck`.
    Returns the metrics."""
    outdir = Path(outdir)
    deck_dir = outdir / "liggghts"
    t0 = time.perf_counter()
    plan = scene_deck(scene, deck_dir, **deck_kw)
    ranks = int(np or 1)
    metrics = {"status": "dry_run" if dry_run else "ok", "error": None, "scene": scene.name, "engine": "liggghts",
               "fidelity": getattr(scene, "fidelity", None), **plan, "np": ranks,
               "steady_reached": None, "steady_note": "fixed schedule: the transient runs its full time budget"}
    if dry_run:
        cmd = liggghts_command("in.deck", ranks, portable=True)
        metrics["command"] = f"cd {shlex.quote(str(deck_dir))} && {shlex.join(cmd)}"
        print(metrics["command"], file=sys.stdout, flush=True)
    else:
        res = run_liggghts(deck_dir, np=ranks, timeout=timeout)
        steps = sum(lp.steps for lp in res.loops)
        psteps = sum(lp.steps * lp.atoms for lp in res.loops)
        metrics.update({"steps": steps, "liggghts_loop_s": sum(lp.seconds for lp in res.loops),
                        "particle_steps_per_s": psteps / res.wall_s if res.wall_s > 0 else None,
                        "log": str(res.log)})
        metrics.update(_convert(scene, deck_dir, outdir, plan))
    metrics["wall_time_s"] = time.perf_counter() - t0
    write_json(outdir / "metrics.json", metrics, indent=1)
    return metrics
