"""Where the feeder scene's DEM time goes: a per-phase breakdown of one run of the B050H stage (issue 28).

The stage (:class:`dem.scenes.phases.B050HRun`) runs as in ``make demo``, except that the engine's compiled step loop
(``advance``) is replaced by the same loop written in Python, calling the same compiled kernels one at a time under
a clock. It prints, for the run after loading, wall time per phase in µs per particle-step and as a share:

* kick + drift (``kick_drift``), pair forces (``pair_forces``), force sum and wall contacts (``sum_forces``; the
  wall-contact part is measured every ``--wall-sample`` steps by a second call with an empty wall list),
* rebuilds inside the loop (pair list ``build_pairs``, wall candidates ``build_walls``), with their count, the
  mean steps between them and the criterion that fired (the two largest displacements d1 + d2 > skin, or d1 plus
  the walls' approach bound > skin), and the speed of the fastest particle at each rebuild,
* the stage's Python work between engine calls: list rebuilds after insertion/removal (``sync_lists``), the
  overlap callback, top-up, removal, plane monitors, snapshots, the rest of the output loop.

The Python loop adds one dispatch per kernel call (a few µs a step); the total is printed beside the stage's own
time. With one thread every figure is the calling thread's CPU time (robust to other jobs on the machine), with more
the wall time. Numbers go to docs/performance.md (## Feeder scene). No timed asserts.

    .venv/bin/python benchmarks/dem_quick_profile.py [--scene scenes/b050h_quick.yaml] [--transient 1.0]
        [--periods 1] [--threads 1] [--json out.json] [--plain] [--skin 0.4] [--walls mesh]
"""
from __future__ import annotations

import argparse
import contextlib
import json
import os
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from dem.kernels import STATUS_NONFINITE, STATUS_OK, STATUS_OVERLAP  # noqa: E402
from dem.scenes import phases  # noqa: E402
from pipeline.scene import parse_scene  # noqa: E402

import yaml  # noqa: E402

#: the clock of every phase: the calling thread's CPU time with one thread (robust to other jobs on the machine),
#: wall time with more (set in main)
clock = time.thread_time


class Profile:
    """Wall-time accumulators (s), event counters and per-rebuild records of one run."""

    def __init__(self):
        self.t = defaultdict(float)
        self.n = defaultdict(int)
        self.particle_steps = 0
        self.steps = 0
        self.rebuild_gaps = []
        self.rebuild_vmax = []
        self.last_rebuild_step = None
        self.active = False
        self.wall_candidates = None     # per wall: Σ over rebuilds of candidates (particle, wall) in the list
        self.wall_touching = None       # per wall: Σ over rebuilds of the candidates in contact
        self.wall_names = {}

    @contextlib.contextmanager
    def timed(self, key):
        t0 = clock()
        try:
            yield
        finally:
            if self.active:
                self.t[key] += clock() - t0


def profiled_advance(K, prof: Profile, wall_sample: int):
    """The engine's ``advance`` (dem/_step_template.py) in Python, one clock per kernel call."""

    def advance(nsteps, step0, dt, S_, NB, WC, P, walls, nw, gx, gy, gz, skin, L, z0, wall_speed, t_build,
                max_overlap, check_every, fbuf, tbuf, ovbuf, ovidx, dmax, stats):
        x, v, w, f, tq, r, m, inertia, mat, ids, xref = S_
        nch = fbuf.shape[0]
        Pn, Pt, Pr = P
        for s in range(nsteps):
            step = step0 + s + 1
            t = step * dt
            t0 = clock()
            K.kick_drift(x, v, w, f, tq, m, inertia, xref, dt, dmax)
            t1 = tk = clock()
            d1, d2 = K.largest_two(dmax)
            by_disp = d1 + d2 > skin
            if by_disp or d1 + wall_speed * (t - t_build) > skin:
                start, nbj, hist, _ = NB
                wc_start, wc_w, wkey, whist, wgap = WC
                nstart, nj, nh = K.build_pairs(x, r, ids, skin, K.PERIODIC, L, z0, start, nbj, hist, ids)
                t2 = clock()
                WC = K.build_walls(x, r, ids, walls, nw, t, skin, wc_start, wc_w, wkey, whist, ids, whist.shape[1])
                xref[:] = x
                NB = (nstart, nj, nh, K.split_chunks(nstart, nch))
                t3 = clock()
                if prof.active:
                    S = wkey.shape[0] // max(len(wc_w), 1) if len(wc_w) else 1
                    touching = (wkey.reshape(-1, S) >= 0).any(axis=1) if len(wc_w) else np.zeros(0, bool)
                    if prof.wall_candidates is None:
                        prof.wall_candidates = np.zeros(nw)
                        prof.wall_touching = np.zeros(nw)
                    prof.wall_candidates += np.bincount(wc_w, minlength=nw)[:nw]
                    prof.wall_touching += np.bincount(wc_w[touching], minlength=nw)[:nw]
                    prof.t["rebuild: pair list"] += t2 - t1
                    prof.t["rebuild: wall candidates"] += t3 - t2
                    prof.n["rebuild by displacement" if by_disp else "rebuild by wall approach"] += 1
                    if prof.last_rebuild_step is not None:
                        prof.rebuild_gaps.append(step - prof.last_rebuild_step)
                    prof.rebuild_vmax.append(float(np.sqrt((v * v).sum(axis=1).max())) if len(v) else 0.0)
                prof.last_rebuild_step = step
                t_build = t
                stats[0] += 1
                t1 = clock()
            start, nbj, hist, chunks = NB
            wc_start, wc_w, wkey, whist, wgap = WC
            reach = wall_speed * (t - t_build)
            K.pair_forces(x, v, w, r, m, mat, fbuf, tbuf, start, nbj, hist, chunks, Pn, Pt, Pr, dt, L,
                          ovbuf[0], ovidx[0])
            t4 = clock()
            if prof.active and wall_sample and prof.steps % wall_sample == 0:
                # the force sum alone: the same pass over empty wall lists (fbuf is read, so run it before)
                f2, tq2 = f.copy(), tq.copy()
                fb2, tb2 = fbuf.copy(), tbuf.copy()
                empty = np.zeros(len(x) + 1, np.int64)
                t5 = clock()
                K.sum_forces(t, x, v, w, r, m, mat, f2, tq2, fb2, tb2, gx, gy, gz, empty, wc_w, wkey, whist, wgap,
                             walls, Pn, Pt, Pr, dt, ovbuf[1].copy(), ovidx[1].copy(), inertia, 0.0, xref, reach)
                prof.t["_sum sample"] += clock() - t5
                prof.n["_sum samples"] += 1
                t4 = clock()
            K.sum_forces(t, x, v, w, r, m, mat, f, tq, fbuf, tbuf, gx, gy, gz, wc_start, wc_w, wkey, whist, wgap,
                         walls, Pn, Pt, Pr, dt, ovbuf[1], ovidx[1], inertia, dt, xref, reach)
            t6 = clock()
            if prof.active:
                prof.t["kick + drift"] += tk - t0
                prof.t["pair forces"] += t4 - t1 if not (wall_sample and prof.steps % wall_sample == 0) else 0.0
                prof.t["force sum + wall contacts"] += t6 - t4
                if wall_sample and prof.steps % wall_sample == 0:
                    prof.t["_sum full sample"] += t6 - t4
                prof.steps += 1
                prof.particle_steps += len(x)
            stats[1] += 1
            worst, wi = 0.0, -1
            for a in range(2):
                c = int(np.argmax(ovbuf[a])) if ovbuf.shape[1] else 0
                if ovbuf.shape[1] and ovbuf[a, c] > worst:
                    worst, wi = float(ovbuf[a, c]), int(ovidx[a, c])
            if worst > max_overlap:
                return STATUS_OVERLAP, s + 1, wi, worst, NB, WC, t_build
            if (s + 1) % check_every == 0 or s == nsteps - 1:
                for a in (x, v, w, f):
                    if not np.isfinite(a).all():
                        return STATUS_NONFINITE, s + 1, int(np.flatnonzero(~np.isfinite(a).all(axis=1))[0]), -1.0, \
                            NB, WC, t_build
        return STATUS_OK, nsteps, -1, 0.0, NB, WC, t_build

    return advance


def _wrap(obj, name, prof: Profile, key):
    fn = getattr(obj, name)

    def wrapped(*a, **kw):
        with prof.timed(key):
            return fn(*a, **kw)

    setattr(obj, name, wrapped)


def _scene(scene_path, transient, periods, threads, skin, walls=None):
    """The scene with a transient of exactly ``transient`` s and ``periods`` gathering periods."""
    data = yaml.safe_load(Path(scene_path).read_text())
    d = data.setdefault("dem", {})
    d["threads"] = threads
    d["gathering_periods"] = periods
    d.setdefault("steady", {})["max_transient_time"] = transient
    d["steady"]["threshold"] = 1e-9   # never steady: the transient lasts exactly ``transient`` s
    if skin is not None:
        d["skin"] = skin
    if walls is not None:
        data.setdefault("effects", {}).setdefault("dem", {})["walls"] = walls
    return parse_scene(data, source=str(scene_path), text=yaml.safe_dump(data))


def run(scene_path, transient, periods, threads, wall_sample, skin=None, walls=None):
    scene = _scene(scene_path, transient, periods, threads, skin, walls)
    prof = Profile()
    Sim = phases.Simulation

    class ProfiledSimulation(Sim):
        def __init__(self, setup, _state=None):
            super().__init__(setup, _state)
            self.advance_fn = profiled_advance(self.kernels, prof, wall_sample)
            sync = self.sync_lists

            def sync_lists():
                if self._stale_ids is not None and prof.active:
                    prof.n["rebuild after insertion/removal"] += 1
                with prof.timed("rebuild after insertion/removal"):
                    sync()

            self.sync_lists = sync_lists

    phases.Simulation = ProfiledSimulation
    stage_t = {}
    with tempfile.TemporaryDirectory() as tmp:
        job = phases.B050HRun(scene, tmp, progress=False, log=lambda m: None)
        prof.wall_names = {i: n for n, i in job.walls.index.items()}
        _wrap(job, "_overlap_cb", prof, "overlap callback")
        _wrap(job, "_snapshot", prof, "snapshots (HDF5)")
        _wrap(job, "_insert", prof, "top-up insertion")
        _wrap(job, "_remove", prof, "removal (outlet, leaks)")
        _wrap(job.counter, "sample", prof, "plane monitors")
        _wrap(job.series, "add", prof, "plane monitors")
        top_up = phases.top_up

        def timed_top_up(*a, **kw):
            with prof.timed("top-up placement"):
                return top_up(*a, **kw)

        phases.top_up = timed_top_up
        orig_run = ProfiledSimulation.run

        def sim_run(self, t_end, callbacks=(), progress=None):
            # profile after loading: the loading phase has its own schedule and no screw
            prof.active = self.t >= scene.dem.loading.max_time - 0.5 * scene.dem.dt
            t0 = clock()
            out = orig_run(self, t_end, callbacks, progress)
            if prof.active:
                prof.t["_engine run"] += clock() - t0
            return out

        ProfiledSimulation.run = sim_run
        t0 = clock()
        try:
            metrics = job.run()
        finally:
            phases.Simulation, phases.top_up = Sim, top_up
        stage_t["stage"] = clock() - t0
    return prof, metrics, stage_t


def run_plain(scene_path, transient, periods, threads, skin=None, walls=None) -> dict:
    """The stage as it runs in ``make demo`` (no instrumentation): process CPU and wall time per particle-step."""
    scene = _scene(scene_path, transient, periods, threads, skin, walls)
    with tempfile.TemporaryDirectory() as tmp:
        job = phases.B050HRun(scene, tmp, progress=False, log=lambda m: None)
        c0, w0 = time.process_time(), time.perf_counter()
        m = job.run()
        cpu, wall = time.process_time() - c0, time.perf_counter() - w0
        ps = float(np.asarray(job.series.extra["particle_count"], float).mean()) * m["steps"]
    out = {"steps": m["steps"], "cpu_s": cpu, "wall_s": wall, "particle_steps": ps,
           "cpu_us_per_particle_step": 1e6 * cpu / ps, "wall_us_per_particle_step": 1e6 * wall / ps,
           "rebuilds": job.sim.n_rebuilds, "particles_final": m["particles_final"],
           "volume_rate_z1": m["mean_volume_rate_gathering"][1]}
    print(json.dumps(out))
    return out


def report(prof: Profile, metrics: dict, stage_t: dict, threads: int) -> dict:
    t = dict(prof.t)
    if prof.n["_sum samples"]:
        walls = (t.pop("_sum full sample") - t.pop("_sum sample")) / prof.n["_sum samples"] * prof.steps
        walls = max(0.0, walls)
        t["force sum + wall contacts"] -= walls
        t["force sum"] = t.pop("force sum + wall contacts")
        t["wall contacts"] = walls
    engine = t.pop("_engine run", 0.0)
    in_loop = sum(v for k, v in t.items() if k in ("kick + drift", "pair forces", "force sum", "wall contacts",
                                                  "force sum + wall contacts", "rebuild: pair list",
                                                  "rebuild: wall candidates"))
    t["engine: Python loop, watch, dispatch"] = max(0.0, engine - in_loop - t.get("overlap callback", 0.0)
                                                    - t.get("rebuild after insertion/removal", 0.0))
    total = stage_t["stage"]
    rows = sorted(t.items(), key=lambda kv: -kv[1])
    ps = max(prof.particle_steps, 1)
    print(f"\nquick-scene DEM profile: {threads} thread(s), {prof.steps} steps after loading, "
          f"{prof.particle_steps / max(prof.steps, 1):.0f} particles on average, load {os.getloadavg()[0]:.1f}")
    print(f"{'phase':44s} {'s':>9s} {'share':>7s} {'µs / particle-step':>19s}")
    accounted = 0.0
    for k, v in rows:
        accounted += v
        print(f"{k:44s} {v:9.2f} {v / total:7.1%} {1e6 * v / ps:19.4f}")
    print(f"{'stage total (incl. loading, set-up, output)':44s} {total:9.2f} {1.0:7.1%} {1e6 * total / ps:19.4f}")
    n_reb = prof.n["rebuild by displacement"] + prof.n["rebuild by wall approach"]
    gaps = np.asarray(prof.rebuild_gaps, float)
    vm = np.asarray(prof.rebuild_vmax, float)
    print(f"\nrebuilds in the loop: {n_reb} ({prof.n['rebuild by displacement']} by d1 + d2 > skin, "
          f"{prof.n['rebuild by wall approach']} by the walls' approach bound); after insertion/removal: "
          f"{prof.n['rebuild after insertion/removal']}")
    if len(gaps):
        print(f"steps between loop rebuilds: mean {gaps.mean():.1f}, median {np.median(gaps):.0f}, "
              f"min {gaps.min():.0f}, max {gaps.max():.0f}")
        print(f"fastest particle at a rebuild: median {np.median(vm):.3f} m/s, max {vm.max():.3f} m/s")
    if prof.wall_candidates is not None:
        k = max(n_reb, 1)
        print(f"\nwall candidates per rebuild (mean over {k}): all walls {prof.wall_candidates.sum() / k:.0f}, "
              f"in contact {prof.wall_touching.sum() / k:.0f}")
        for w in np.argsort(-prof.wall_candidates)[:8]:
            print(f"  {prof.wall_names.get(int(w), w)!s:28s} candidates {prof.wall_candidates[w] / k:7.0f}   "
                  f"in contact {prof.wall_touching[w] / k:7.0f}")
    return {"threads": threads, "steps": prof.steps, "particle_steps": prof.particle_steps, "seconds": t,
            "stage_seconds": total, "rebuilds": dict(prof.n), "rebuild_gap_mean": float(gaps.mean()) if len(gaps)
            else None, "rebuild_vmax_median": float(np.median(vm)) if len(vm) else None,
            "particles_final": metrics.get("particles_final")}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", default=str(Path(__file__).resolve().parents[1] / "scenes" / "b050h_quick.yaml"))
    ap.add_argument("--transient", type=float, default=1.0, help="s of transient after loading (default 1)")
    ap.add_argument("--periods", type=int, default=1, help="gathering screw periods (default 1)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--skin", type=float, default=None, help="dem.skin (r_P) instead of the scene's")
    ap.add_argument("--walls", choices=("analytic", "mesh"), default=None,
                    help="effects.dem.walls instead of the scene's")
    ap.add_argument("--wall-sample", type=int, default=20, help="steps between wall-contact cost samples")
    ap.add_argument("--json", default=None, help="write the breakdown as JSON here")
    ap.add_argument("--plain", action="store_true", help="no breakdown: time the stage as make demo runs it "
                    "(for before/after pairs)")
    a = ap.parse_args(argv)
    global clock
    clock = time.thread_time if a.threads == 1 else time.perf_counter
    if a.plain:
        out = run_plain(a.scene, a.transient, a.periods, a.threads, a.skin, a.walls)
        if a.json:
            Path(a.json).write_text(json.dumps(out, indent=1))
        return
    prof, metrics, stage_t = run(a.scene, a.transient, a.periods, a.threads, a.wall_sample, a.skin, a.walls)
    out = report(prof, metrics, stage_t, a.threads)
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
