"""Dense-bed benchmark of the DEM engine (issue 3), side by side with LIGGGHTS where ``liggghts`` is on PATH.

The bed is the engine-neutral definition of ``dem.liggghts.dense_bed`` (n polydisperse spheres r = 0.9 mm ± 10 %,
Table 3.2 materials, Hertz + tangential history + CDT rolling, a box of six plane walls, dt = 1e-6 s, gravity).
Protocol for each n: settle the lattice under gravity (the bed's ``n_settle`` steps; by LIGGGHTS when it is on
PATH, so both engines are timed from the identical settled state, else by this engine), then time ``--steps``
steps for threads = 1 and 2 with CDT rolling, with rolling off, and with the elasto-plastic adhesive normal law of
chapters 4-5 (cohesion on; stiffness matched to the Hertz bed, see _cohesive_stiffness) instead of Hertz (contact
history starts empty, as in the
LIGGGHTS restart). Prints µs per particle-step
(wall time of the stepping loop / (steps · particles); also the process CPU time per particle-step, which with one
thread is robust to other jobs on the machine), the neighbour-rebuild share, the 1 -> 2 thread speed-up,
and the LIGGGHTS µs per particle-step for the same bed and protocol (np = 1) and the time ratio.

    .venv/bin/python benchmarks/dem_dense_bed.py [--n 20000 80000] [--settle 3000] [--steps 500] [--no-liggghts]

No timed asserts; numbers go to docs/performance.md (## DEM engine). The machine load is printed (os.getloadavg).
"""
from __future__ import annotations

import argparse
import copy
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dem import ContactModel, DemSetup, Material, MaterialTable, Particles, Simulation  # noqa: E402
from dem.liggghts.dense_bed import dense_bed  # noqa: E402
from dem.plane_standin import Planes  # noqa: E402


def _cohesive_stiffness(bed):
    """k_e^max (N/m): the Hertz normal stiffness k_n = (4/3) Y* sqrt(R* δ) of two mean spheres at the overlap that
    carries the weight of a column of the bed (δ from F = m g · (bed height / 2 r), F = (4/3) Y* sqrt(R*) δ^1.5), so
    that the cohesive bed has contacts of the same stiffness and duration as the Hertz bed it is timed against."""
    m = bed.materials
    r = 0.9e-3
    Ys = m["youngs_particle"] / (2 * (1 - m["poisson"] ** 2))
    Rs = r / 2
    F = m["density"] * 4 / 3 * np.pi * r ** 3 * 9.81 * (bed.box_hi[2] - bed.box_lo[2]) / (2 * r)
    delta = (F / (4 / 3 * Ys * np.sqrt(Rs))) ** (2 / 3)
    return 4 / 3 * Ys * np.sqrt(Rs * delta)


def _setup(bed, rolling, threads, particles, cohesion=False):
    m = bed.materials
    if cohesion:
        from dem.contact.normal_elastoplastic import CohesiveMaterialTable  # noqa: PLC0415
        mt = CohesiveMaterialTable()
    else:
        mt = MaterialTable()
    mt.add(Material("particle", m["youngs_particle"], m["poisson"], m["density"]))
    mt.add(Material("steel", m["youngs_wall"], m["poisson"], 7800.0))
    mt.set_pair(0, 0, restitution=m["e_pp"], mu_slide=m["mu_pp"], mu_roll=m["mu_r_pp"])
    mt.set_pair(0, 1, restitution=m["e_pw"], mu_slide=m["mu_pw"], mu_roll=m["mu_r_pw"])
    if cohesion:   # thesis-like ratios (Table 5.1: k_e^max / k_p = 5, k_c / k_p = 0.2 ... 1, φ = 0.05)
        ke = _cohesive_stiffness(bed)
        for b in (0, 1):
            mt.set_cohesion(0, b, k_p=0.2 * ke, k_e_max=ke, k_c=0.1 * ke, phi=0.05)
    walls = Planes()
    for d in range(3):
        n = np.zeros(3)
        n[d] = 1.0
        walls.add_plane(np.asarray(bed.box_lo), n, material=1)
        walls.add_plane(np.asarray(bed.box_hi), -n, material=1)
    if cohesion:
        import dem.contact.normal_elastoplastic  # noqa: F401,PLC0415  -- registers the "elastoplastic" piece
        model = ContactModel(normal="elastoplastic", rolling=rolling)
    else:
        model = ContactModel(rolling=rolling)
    return DemSetup(materials=mt, dt=bed.dt, particles=particles, contact=model, gravity=bed.gravity, walls=walls,
                    skin=bed.skin, threads=threads, v_max=1.0, progress=False, dt_override=cohesion)


def _time(sim, steps):
    sim.run(sim.t + 120 * sim.setup.dt)          # compile / warm (the first ~100 steps after a start run slower)
    r0, w0, c0 = sim.stats[0], time.perf_counter(), time.process_time()
    sim.run(sim.t + steps * sim.setup.dt)
    wall = time.perf_counter() - w0
    cpu = time.process_time() - c0      # all threads of the process: with 1 thread the load-robust figure
    nreb = int(sim.stats[0] - r0)
    # cost of one rebuild (same code path as inside the loop), measured separately
    t0 = time.perf_counter()
    for _ in range(3):
        sim._rebuild(sim.ids)
    per_rebuild = (time.perf_counter() - t0) / 3
    return wall, nreb, per_rebuild, cpu


def settle_ours(bed, settle_steps):
    sim = Simulation(_setup(bed, "cdt", 1, Particles(bed.position, bed.radius, 0)))
    w0 = time.perf_counter()
    sim.run(settle_steps * bed.dt)
    wall = time.perf_counter() - w0
    return Particles(sim.position.copy(), sim.radius.copy(), 0, sim.velocity.copy(), sim.omega.copy(),
                     sim.ids.copy()), 1e6 * wall / (settle_steps * bed.n)


VARIANTS = (("cdt", False), ("none", False), ("cdt", True))   # (rolling, cohesion): Hertz+CDT, Hertz, elasto-plastic+CDT


def engine_rows(bed, state, steps, threads_list=(1, 2), repeat=1, variants=VARIANTS):
    contacts = None
    rows = []
    for rolling, cohesion in variants:
        for th in threads_list:
            numba.set_num_threads(th)
            best = None
            for _ in range(repeat):          # the minimum over repeats is the least load-disturbed sample
                s = Simulation(_setup(bed, rolling, th, copy.deepcopy(state), cohesion))
                res = _time(s, steps)
                if best is None or res[0] < best[0]:
                    best = res
            wall, nreb, per, cpu = best
            if contacts is None:
                d = np.linalg.norm(s.position[s.NB[1]] - np.repeat(s.position, np.diff(s.NB[0]), axis=0), axis=1)
                rr = s.radius[s.NB[1]] + np.repeat(s.radius, np.diff(s.NB[0]))
                contacts = int(np.sum(d < rr))
            rows.append(dict(n=bed.n, rolling=rolling + (" + cohesion" if cohesion else ""), threads=th,
                             us=1e6 * wall / (steps * bed.n), us_cpu=1e6 * cpu / (steps * bed.n),
                             rebuilds=nreb, rebuild_share=min(1.0, nreb * per / wall), steps=steps))
    return rows, contacts


def liggghts_settled(n, steps, workdir, n_settle=None):
    """Settle with LIGGGHTS (cached in workdir) and time it (np = 1); returns (state, timings)."""
    from dem.liggghts.dense_bed import run_dense_bed, settled_state  # noqa: PLC0415
    kw = {} if n_settle is None else {"n_settle": n_settle}
    ref = run_dense_bed(n, directory=workdir, np=1, n_time=steps, **kw)
    st = settled_state(Path(workdir) / "settle" / "settled.dump")
    order = np.argsort(st["ids"])
    state = Particles(st["position"][order], st["radius"][order], 0, st["velocity"][order], st["omega"][order],
                      st["ids"][order].astype(np.int64))
    return state, ref


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, nargs="+", default=[20000, 80000])
    ap.add_argument("--settle", type=int, default=None, help="settling steps (default: the bed's n_settle)")
    ap.add_argument("--workdir", default=str(Path(tempfile.gettempdir()) / "rollcomp_dem_dense_bed"),
                    help="where the LIGGGHTS runs and the settled beds are kept (reused)")
    ap.add_argument("--steps", type=int, default=500)
    ap.add_argument("--no-liggghts", action="store_true")
    ap.add_argument("--repeat", type=int, default=1, help="repeat each timing, report the minimum (loaded machines)")
    a = ap.parse_args(argv)
    lig = shutil.which("liggghts") and not a.no_liggghts
    print(f"cores: {os.cpu_count()}, load average at start: {os.getloadavg()}")
    table = []
    for n in a.n:
        kw = {} if a.settle is None else {"n_settle": a.settle}
        bed = dense_bed(n, n_time=a.steps, **kw)
        ref = None
        if lig:
            state, ref = liggghts_settled(n, a.steps, Path(a.workdir) / f"n{n}", a.settle)
            for _ in range(a.repeat - 1):
                _, again = liggghts_settled(n, a.steps, Path(a.workdir) / f"n{n}", a.settle)
                if again["us_per_particle_step"] < ref["us_per_particle_step"]:
                    ref = again
            print(f"n = {n}: settled by LIGGGHTS ({ref['settle_steps']} steps); LIGGGHTS np=1: "
                  f"{ref['us_per_particle_step']:.3f} us/particle-step over {ref['time_steps']} timed steps")
        else:
            state, us_settle = settle_ours(bed, bed.n_settle)
            print(f"n = {n}: settled by this engine ({bed.n_settle} steps, {us_settle:.3f} us/particle-step)")
        rows, contacts = engine_rows(bed, state, a.steps, repeat=a.repeat)
        print(f"  {contacts} contacts ({2 * contacts / n:.2f} per particle); load {os.getloadavg()[0]:.2f}")
        base = {r["rolling"]: r["us"] for r in rows if r["threads"] == 1}
        for r in rows:
            r["speedup"] = base[r["rolling"]] / r["us"]
            r["liggghts_us"] = ref["us_per_particle_step"] if (ref and r["rolling"] == "cdt") else float("nan")
            r["ratio"] = r["us"] / r["liggghts_us"] if ref and r["rolling"] == "cdt" else float("nan")
            table.append(r)
    print()
    print("| n | rolling | threads | µs/particle-step | CPU µs/particle-step | speed-up 1->T | rebuild share | rebuilds "
          "| LIGGGHTS np=1 µs | ours/LIGGGHTS |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in table:
        print(f"| {r['n']} | {r['rolling']} | {r['threads']} | {r['us']:.3f} | {r['us_cpu']:.3f} | {r['speedup']:.2f} | "
              f"{100 * r['rebuild_share']:.1f} % | {r['rebuilds']} | {r['liggghts_us']:.3f} | {r['ratio']:.2f} |")
    print(f"load average at end: {os.getloadavg()}")


if __name__ == "__main__":
    main()
