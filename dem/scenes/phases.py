"""The B050H run: loading, transient, steady state, data gathering (thesis 3.2.3 and 3.3), with its monitors.

Phases (labels of ``pipeline.contracts.throughput.PHASES``):

0. loading - ``pour``: particles inserted in a box at the top of the hopper at ``insertion_rate``, screw at
   ``screw_speed_fraction`` ω_S, rolls still, gate closed, until ``target_particles`` are in the device or
   ``max_time``; ``prefill``: barrel, chamber and half the hopper filled geometrically
   (:mod:`dem.scenes.prefill`), then settled with the same wall motion for ``max_time``.
1. transient - gate off, ω_S and ω_R, hopper kept full (top-up of every free site of the insertion box, at most
   ``insertion_rate`` per second).
2. steady - the moment :class:`~dem.scenes.monitors.SteadyStateDetector` holds (an event; gathering starts at once).
   If the criterion does not hold within ``max_transient_time`` the run says so (``steady_reached: false``) and
   gathers anyway.
3. gathering - ``gathering_periods`` screw periods; ``plane`` snapshots at every output interval. The phase origin
   ``phase_origin`` (s; throughput.h5 attribute and metrics) is the last time at or before the gathering start when
   the flight was at its reference angle (θ ≡ 0 mod 2π), so that the CG stage's phase t* = (t − phase_origin)
   mod T_S is the screw angle / ω_S. (Waiting for the next alignment instead would cost up to one screw period of
   simulated time: 1.13 s of the quick scene's 7.65 s.)

With ``ROLLCOMP_DEM_WALL_BUDGET`` (s) set, a run that exceeds that wall time stops at the next output interval
(``status: stopped``) and writes what it has.

Outputs appear under their final names only when the run ends (``status`` ok or stopped): particles.h5 is built in
``.particles.h5.partial``, throughput.h5 at the end. Every ``dem.checkpoint_interval`` s of simulated time the run
checkpoints (:mod:`dem.scenes.restart`) and a rerun resumes from the last checkpoint. A run that fails (the overlap
guard, a non-finite value; ``status: failed``) or is interrupted (SIGINT/SIGTERM, :mod:`pipeline.interrupt`;
``status: interrupted``) writes only metrics.json, with the cause in ``error``, and keeps its checkpoint.

Every output interval Δt (s): mass-weighted mean v_z of the particles in the CG slab of z1 (``vz_inlet``),
top-up, outlet removal (centres past z_out), leak check (a centre outside the device's
free volume is removed and counted as lost: it crossed a wall), crossing count per plane, particle count and mass,
kinetic energy, the largest particle–particle and particle–wall overlaps since the last output (read from the
engine's per-step overlap buffers every ``overlap_every`` steps), wall time. ``plane`` snapshots hold the particles
with |z − z_p| < Δ + r_max for the planes z0, z1, z2 (CG support of the inlet fields at z1 and of the
fig. 3.10 diagnostics at z0 and z2); ``full`` snapshots the whole system every ``full_snapshot_interval``.
"""
from __future__ import annotations

import math
import os
import time
from pathlib import Path

import numba
import numpy as np

from dem.engine import Simulation, SimulationError
from dem.setup import Callback, DemSetup, Particles
from dem.contact import ContactModel
from dem.materials import DemInputError, Material, MaterialTable
from dem.walls.motion import last_alignment, theta_omega
from pipeline import interrupt as _interrupt
from pipeline.atomic import write_json
from pipeline.contracts.common import ContractError
from pipeline.contracts.particles import PartialParticlesWriter
from pipeline.contracts.throughput import write_throughput
from pipeline.progress import StageProgress

from .b050h import B050HGeometry, b050h_geometry, inside_device
from .monitors import CrossingCounter, Series, SteadyStateDetector
from .prefill import prefill, top_up
from . import restart
from .walls import DeviceWalls, build_device_walls

__all__ = ["B050HRun", "materials_of", "PHASE_CODES"]

PHASE_CODES = {"loading": 0, "transient": 1, "steady": 2, "gathering": 3}
PHASE_LABELS = {"loading": "fill", "transient": "transient", "steady": "steady", "gathering": "gathering"}


def materials_of(scene) -> MaterialTable:
    """Particle material 0 and wall material 1 with the scene's pair laws (Table 3.2)."""
    p, w, c = scene.particles, scene.walls, scene.contacts
    cohesive = scene.effects.dem.cohesion == "elastoplastic"
    if cohesive:  # imported only when asked for: a cohesion-free run never compiles the adhesive law
        from dem.contact.normal_elastoplastic import CohesiveMaterialTable  # compiles the adhesive law on import
        mt = CohesiveMaterialTable()
    else:
        mt = MaterialTable()
    mt.add(Material("particle", p.youngs_modulus, p.poisson, p.density))
    mt.add(Material("wall", w.youngs_modulus, w.poisson, 7800.0))
    pp, pw = c.particle_particle, c.particle_wall
    mt.set_pair(0, 0, restitution=pp.restitution, mu_slide=pp.friction, mu_roll=pp.rolling_friction)
    mt.set_pair(0, 1, restitution=pw.restitution, mu_slide=pw.friction, mu_roll=pw.rolling_friction)
    mt.set_pair(1, 1, restitution=pw.restitution, mu_slide=pw.friction, mu_roll=pw.rolling_friction)
    if cohesive:
        law = c.cohesion.model_dump()
        wall_law = c.cohesion_wall.model_dump() if c.cohesion_wall is not None else dict(law, k_c=0.0)
        mt.set_cohesion(0, 0, **law)
        mt.set_cohesion(0, 1, **wall_law)   # walls not adhesive unless contacts.cohesion_wall says so
        mt.set_cohesion(1, 1, **wall_law)
    return mt


class B050HRun:
    """One DEM run of the B050H scene; :meth:`run` writes particles.h5, throughput.h5, metrics.json in outdir."""

    def __init__(self, scene, outdir, *, progress: bool | None = False, log=print, overlap_every: int = 25):
        self.scene = scene
        self.outdir = Path(outdir)
        self.log = log
        self.progress = progress
        self.overlap_every = int(overlap_every)
        self.geom: B050HGeometry = b050h_geometry(scene)
        self.walls: DeviceWalls = build_device_walls(self.geom, mode=scene.effects.dem.walls)
        self.rng = np.random.default_rng(scene.seed)
        g = self.geom
        r = scene.particles
        self.r_mean, self.poly, self.r_max = r.radius, r.polydispersity, r.r_max
        d = scene.dem
        self.dt = d.dt
        self.T_S = scene.device.screw.period
        self.out_dt = d.output_interval
        self.steps_per_out = max(1, int(round(self.out_dt / self.dt)))
        self.out_dt = self.steps_per_out * self.dt
        self.planes = np.array(g.planes, float)
        self.cg_planes = self.planes[:3]
        self.cg_half = scene.cg_width + self.r_max
        # insertion box: top quarter of the hopper, one r_max from its walls
        m = 1.05 * self.r_max
        self.ins_lo = np.array([-g.hopper_w / 2 + m, g.hopper_h - 0.25 * (g.hopper_h - g.R_C), g.hopper_z0 + m])
        self.ins_hi = np.array([g.hopper_w / 2 - m, g.hopper_h - m, g.hopper_z1 - m])
        self.counter = CrossingCounter(self.planes)
        self.series = Series()
        self.events: list[dict] = []
        self.n_inserted = 0
        self.n_removed = 0
        self.n_lost = 0
        self.n_spilled = 0
        self.m_inserted = 0.0
        self.m_removed = 0.0
        self.mass_mismatch = 0
        self._ov = np.zeros(2)
        self.max_ov = np.zeros(2)
        wb = os.environ.get("ROLLCOMP_DEM_WALL_BUDGET")   # s of wall time; stop cleanly and write what we have
        self.wall_budget = float(wb) if wb else None

    # ---------------------------------------------------------------- set-up
    def _contact(self) -> ContactModel:
        eff = self.scene.effects.dem
        if eff.cohesion == "elastoplastic":
            import dem.contact.normal_elastoplastic  # noqa: F401  -- registers the "elastoplastic" piece (see above)
            return ContactModel(normal="elastoplastic", rolling=eff.rolling_friction)
        return ContactModel(rolling=eff.rolling_friction)

    def _initial(self):
        lm = self.scene.dem.loading
        if lm.mode == "prefill":
            x, r = prefill(self.geom, self.walls, self.r_mean, self.poly, self.rng)
            if len(x) > lm.target_particles:
                keep = np.sort(np.argsort(x[:, 1] + 1e-3 * self.rng.random(len(x)))[:lm.target_particles])
                x, r = x[keep], r[keep]   # drop the highest ones (hopper top) to honour target_particles
        else:
            x, r = top_up(self.geom, self.walls, self.ins_lo, self.ins_hi, np.zeros((0, 3)), self.r_mean,
                          self.poly, self.rng, max(1, int(lm.insertion_rate * self.out_dt)), 0.0)
        if len(x) == 0:
            raise ValueError("dem.loading: no particle fits in the device (check the particle radius against the "
                             "hopper and chamber sizes)")
        return x, r

    def _setup(self, x, r) -> DemSetup:
        d = self.scene.dem
        if d.threads:
            threads = d.threads
        else:   # all available cores: Numba's thread count (NUMBA_NUM_THREADS, default the CPU count)
            threads = int(numba.config.NUMBA_NUM_THREADS) or (os.cpu_count() or 1)
        g = self.geom
        v_max = max(1.0, 2 * abs(g.omega_screw) * g.R_B, 2 * g.omega_roll * g.R)   # m/s, impact speed bound
        return DemSetup(materials=materials_of(self.scene), dt=self.dt,
                        particles=Particles(position=x, radius=r, material=0), contact=self._contact(),
                        gravity=(0.0, -self.scene.gravity, 0.0), walls=self.walls.arrays,
                        skin=d.skin * self.r_mean, threads=int(threads), seed=self.scene.seed, v_max=v_max,
                        dt_override=d.dt_override, max_overlap=d.max_overlap, progress=self.progress)

    # ---------------------------------------------------------------- helpers
    def _event(self, name, t, **kw):
        e = {"event": name, "t": float(t), **kw}
        self.events.append(e)
        self.log(f"dem[{self.scene.name}]: t = {t:.4f} s: {name}" + (f" {kw}" if kw else ""))

    def _overlap_cb(self, sim):
        ob = sim.ovbuf
        if ob.size:
            self._ov[0] = max(self._ov[0], float(ob[0].max()))
            self._ov[1] = max(self._ov[1], float(ob[1].max()))
        if _interrupt.pending() is not None:   # a signal: leave the engine's loop (run() stops cleanly)
            return "stop"

    def _insert(self, sim, x, r):
        if len(x) == 0:
            return
        ids = sim.add_particles(x, r, 0, defer=True)   # one rebuild for outlet removal + top-up (next run)
        self.counter.insert(ids, x[:, 2], r)
        self.n_inserted += len(ids)
        self.m_inserted += float(sim.mass[-len(ids):].sum())

    def _remove(self, sim, mask, lost=False):
        if not mask.any():
            return 0
        self.counter.remove(sim.ids[mask], sim.position[mask, 2])
        k = int(mask.sum())
        self.m_removed += float(sim.mass[mask].sum())
        sim.remove_particles(mask, defer=True)
        self.n_removed += k
        if lost:
            self.n_lost += k
        return k

    def _screw_theta(self, t):
        return theta_omega(self.walls.arrays, self.walls.walls_with("screw")[0], t)

    def _last_alignment(self, t):
        """Last time <= t when the screw angle θ was a multiple of 2π at the current speed (t itself if ω = 0)."""
        return last_alignment(t, *self._screw_theta(t))

    def _expected_end(self, t, phase):
        """The simulated time the run will end at, as far as it is known in ``phase`` (entered at ``t``): the
        loading and transient budgets are upper bounds, the gathering end is exact."""
        d = self.scene.dem
        gather = d.gathering_periods * self.T_S
        if phase == "loading":
            return t + d.loading.max_time + d.steady.max_transient_time + gather
        return t + d.steady.max_transient_time + gather

    # ---------------------------------------------------------------- run
    def _resumable(self, ck_path):
        """The checkpoint's run state if this run can resume from it, else None (and a line saying why)."""
        if not ck_path.exists():
            return None
        try:
            return restart.load(ck_path, self)
        except restart.ResumeRefused as exc:
            self.log(f"dem[{self.scene.name}]: not resuming: {exc}; starting again at t = 0")
            return None

    def _resume_hint(self, ck_path, ck_last) -> str:
        if ck_last is None:
            return "no checkpoint yet: a rerun starts again at t = 0"
        return f"a rerun resumes from the checkpoint at t = {ck_last:.4f} s ({ck_path})"

    def run(self) -> dict:
        """Run (or resume) the whole stage. A signal (pipeline.interrupt) is only recorded while it runs: the loop
        leaves the engine at its next callback, and stops with Interrupted at the next output time."""
        with _interrupt.deferred():
            return self._run()

    def _run(self) -> dict:
        sc, d, g = self.scene, self.scene.dem, self.geom
        wall0 = time.perf_counter()
        self.outdir.mkdir(parents=True, exist_ok=True)
        for name in ("particles.h5", "throughput.h5", "metrics.json"):   # a previous run's, superseded from now on
            (self.outdir / name).unlink(missing_ok=True)
        ck_path = self.outdir / restart.CHECKPOINT
        self.restart_values = restart.dem_values(sc)
        resume = self._resumable(ck_path)
        _interrupt.check("before the first step", self._resume_hint(ck_path, resume and resume["meta"]["t"]))
        x, r = self._initial()
        self.walls.set_loading(0.0, d.loading.screw_speed_fraction)
        setup = self._setup(x, r)
        if resume is not None:
            try:
                sim = Simulation.restart(setup, ck_path)
                writer = PartialParticlesWriter(self.outdir / "particles.h5", resume=resume["meta"]["particles"])
            except (DemInputError, ContractError) as exc:
                self.log(f"dem[{sc.name}]: not resuming: {exc}; starting again at t = 0")
                resume = None
        if resume is None:
            ck_path.unlink(missing_ok=True)
            sim = Simulation(setup)
            self.counter.insert(sim.ids, sim.position[:, 2], sim.radius)
            self.n_inserted = sim.n
            self.m_inserted = float(sim.mass.sum())
            writer = PartialParticlesWriter(self.outdir / "particles.h5", scene_text=sc.source_text,
                                            attrs={"scene": sc.name, "cg_planes": self.cg_planes.tolist(),
                                                   "cg_half_width": self.cg_half, "dt": self.dt})
            self._event("loading", 0.0, mode=d.loading.mode, particles=sim.n)
            phase = "loading"
            t_transient = t_steady = t_gather = t_end = phase_origin = None
            steady_reached = False
            detector = None
            next_full = 0.0
            n_plane_sum = 0
            n_all_sum = 0
            n_plane_snaps = 0
            t_resumed = ck_last = None
        else:
            st = restart.restore(self, resume)
            (phase, t_transient, t_steady, t_gather, t_end, phase_origin, steady_reached, next_full, n_plane_sum,
             n_all_sum, n_plane_snaps) = (st[k] for k in restart.LOCALS)
            detector = st["detector"]
            if phase != "loading":
                self.walls.set_operational(t_transient)
            wall0 -= resume["meta"]["wall_elapsed"]
            t_resumed = ck_last = sim.t
            self._event("resumed", sim.t, phase=phase, checkpoint=ck_path.name)
        self.sim = sim
        _interrupt.check(f"at t = {sim.t:.4f} s, before the first step", self._resume_hint(ck_path, ck_last))
        cbs = [Callback(self.overlap_every, self._overlap_cb)]
        ck_every = d.checkpoint_interval
        ck_next = (math.floor(sim.t / ck_every + 1e-9) + 1) * ck_every
        status, error, stop = "ok", None, None
        bar = StageProgress(self._expected_end(0.0, "loading"), stage="DEM", flag=self.progress)
        outer_log = self.log
        self.log = lambda msg: bar.above(outer_log, msg)     # event lines above the bar, not through it
        insert_per_out = int(math.ceil(d.loading.insertion_rate * self.out_dt))
        try:
            while True:
                t_next = sim.t + self.out_dt
                self._ov[:] = 0.0
                sim.run(t_next, callbacks=cbs, progress="off")   # the stage's one display is `bar`
                self._overlap_cb(sim)
                t = sim.t
                _interrupt.check(f"at t = {t:.4f} s ({PHASE_LABELS[phase]})", self._resume_hint(ck_path, ck_last))
                bar.update(t, PHASE_LABELS[phase], f"{sim.n} particles")
                # --- exchange: outlet, leaks, top-up
                out = sim.position[:, 2] > g.z_out
                self._remove(sim, out)
                xs = sim.position
                leak = ~inside_device(g, xs) & ~(xs[:, 2] > g.z_out)
                spill = leak & (xs[:, 1] >= g.hopper_h) & (np.abs(xs[:, 0]) < g.hopper_w / 2) \
                    & (xs[:, 2] > g.hopper_z0) & (xs[:, 2] < g.hopper_z1)
                if spill.any():
                    self.n_spilled += int(spill.sum())
                    self._remove(sim, spill)
                    leak = ~inside_device(g, sim.position) & ~(sim.position[:, 2] > g.z_out)
                if leak.any():
                    i = int(np.flatnonzero(leak)[0])
                    self._event("leak", t, n=int(leak.sum()), id=int(sim.ids[i]),
                                position=sim.position[i].tolist())
                    self._remove(sim, leak, lost=True)
                if phase != "loading" or d.loading.mode == "pour":
                    if phase == "loading" and sim.n >= d.loading.target_particles:
                        pass
                    else:
                        xi, ri = top_up(g, self.walls, self.ins_lo, self.ins_hi, sim.position, self.r_mean,
                                        self.poly, self.rng, insert_per_out, t)
                        self._insert(sim, xi, ri)
                # --- monitors
                crossed = self.counter.sample(sim.ids, sim.position[:, 2])
                rate = crossed / self.out_dt
                if sim.n != self.n_inserted - self.n_removed:
                    self.mass_mismatch += 1
                self.max_ov = np.maximum(self.max_ov, self._ov)
                inl = np.abs(sim.position[:, 2] - g.z1) < self.cg_half
                vz_in = float(np.average(sim.velocity[inl, 2], weights=sim.mass[inl])) if inl.any() else 0.0
                self.series.add(t, rate, PHASE_CODES[phase], particle_count=sim.n, inserted=self.n_inserted,
                                removed=self.n_removed, lost=self.n_lost, mass_present=float(sim.mass.sum()),
                                mass_inserted=self.m_inserted, mass_removed=self.m_removed,
                                kinetic_energy=sim.kinetic_energy(), max_overlap_pp=self._ov[0],
                                max_overlap_pw=self._ov[1], vz_inlet=vz_in, wall_time=time.perf_counter() - wall0)
                # --- output
                if t >= next_full - 0.5 * self.dt:
                    self._snapshot(writer, sim, t, None, "full")
                    next_full += d.full_snapshot_interval
                if phase == "gathering":
                    k = self._snapshot(writer, sim, t, self._plane_mask(sim), "plane")
                    n_plane_sum += k
                    n_all_sum += sim.n
                    n_plane_snaps += 1
                # --- phase logic
                if phase == "loading":
                    done = t >= d.loading.max_time - 0.5 * self.dt
                    if d.loading.mode == "pour" and sim.n >= d.loading.target_particles:
                        done = True
                    if done:
                        phase, t_transient = "transient", t
                        self.walls.set_operational(t)
                        detector = SteadyStateDetector(self.T_S, d.steady.window_periods * self.T_S,
                                                       d.steady.threshold, t)
                        self._event("transient", t, particles=sim.n)
                        bar.set_total(self._expected_end(t, "transient"))
                elif phase == "transient":
                    steady_reached = detector.add(t, rate)
                    if steady_reached or t - t_transient >= d.steady.max_transient_time - 0.5 * self.dt:
                        t_steady = t_gather = t   # gather from now on; the phase origin is the last screw alignment
                        self._event("steady" if steady_reached else "steady_not_reached", t,
                                    sigma=None if detector.last_sigma is None else detector.last_sigma.tolist(),
                                    gathering_from=t)
                        phase = "gathering"
                        t_end = t_gather + d.gathering_periods * self.T_S
                        phase_origin = self._last_alignment(t)
                        self._event("gathering", t, until=t_end, phase_origin=phase_origin)
                        bar.set_total(t_end)
                elif phase == "gathering":
                    if t >= t_end - 1e-6 * self.out_dt:   # first output time at or after the end: CG needs the whole window
                        self._event("end", t)
                        break
                if self.wall_budget is not None and time.perf_counter() - wall0 > self.wall_budget:
                    status = "stopped"
                    self._event("stopped_wall_budget", t, phase=phase, budget_s=self.wall_budget)
                    break
                if t >= ck_next - 0.5 * self.dt:
                    restart.save(ck_path, self, sim, writer, dict(
                        phase=phase, t_transient=t_transient, t_steady=t_steady, t_gather=t_gather, t_end=t_end,
                        phase_origin=phase_origin, steady_reached=steady_reached, next_full=next_full,
                        n_plane_sum=n_plane_sum, n_all_sum=n_all_sum, n_plane_snaps=n_plane_snaps,
                        detector=detector), time.perf_counter() - wall0)
                    ck_last = t
                    ck_next = (math.floor(t / ck_every + 1e-9) + 1) * ck_every
                    self.log(f"dem[{sc.name}]: t = {t:.4f} s: checkpoint ({PHASE_LABELS[phase]})")
        except SimulationError as exc:
            status, error = "failed", str(exc)
            self.events.append({"event": "failed", "t": float(sim.t), "cause": str(exc)})
        except _interrupt.Interrupted as exc:
            if not exc.where:   # raised by a second signal: say where all the same
                exc = _interrupt.Interrupted(exc.signum, f"at t = {sim.t:.4f} s ({PHASE_LABELS[phase]})",
                                             self._resume_hint(ck_path, ck_last))
            status, error, stop = "interrupted", str(exc), exc
            self.events.append({"event": "interrupted", "t": float(sim.t), "signal": exc.signum})
        finally:
            bar.close(done=t_end is not None and sim.t >= t_end - 1e-6 * self.out_dt)   # reached its end
            self.log = outer_log
            if status not in ("ok", "stopped"):   # failed, interrupted, or an error on its way out: no contract
                writer.close()                    # the partial particles file stays for a resume
        if status in ("ok", "stopped"):
            writer.finish()
            S = self.series
            extra = {k: np.asarray(v, float) for k, v in S.extra.items()}
            write_throughput(self.outdir / "throughput.h5", plane_z=self.planes,
                             times=np.asarray(S.times, float),
                             volume_rate=np.asarray(S.rate, float).reshape(len(S.times), len(self.planes)),
                             scene_text=sc.source_text, extra=extra, phase=np.asarray(S.phase, np.int8),
                             plane_names=["z0", "z1", "z2", "z3", "z4"][:len(self.planes)],
                             attrs={"scene": sc.name, "period": self.T_S,
                                    **({} if phase_origin is None else {"phase_origin": float(phase_origin)})})
        metrics = self._metrics(status, error, steady_reached, t_transient, t_steady, t_gather, t_end,
                                n_plane_sum, n_all_sum, n_plane_snaps, time.perf_counter() - wall0)
        metrics["phase_origin"] = phase_origin
        metrics["resumed_from_t"] = t_resumed
        metrics["checkpoint_t"] = None if status in ("ok", "stopped") else ck_last
        write_json(self.outdir / "metrics.json", metrics)
        if status in ("ok", "stopped"):   # the outputs are written (the partial file is particles.h5 now)
            ck_path.unlink(missing_ok=True)
        if stop is not None:
            raise stop
        if status == "failed":
            raise SimulationError(error)
        return metrics

    def _plane_mask(self, sim):
        z = sim.position[:, 2]
        return np.any(np.abs(z[:, None] - self.cg_planes[None, :]) < self.cg_half, axis=1)

    def _snapshot(self, writer, sim, t, mask, group):
        if mask is None:
            mask = slice(None)
        ids = sim.ids[mask]
        writer.add_snapshot(t, ids=ids, position=sim.position[mask], velocity=sim.velocity[mask],
                            omega=sim.omega[mask], radius=sim.radius[mask], mass=sim.mass[mask], group=group)
        return len(ids)

    def _metrics(self, status, error, steady_reached, t_tr, t_st, t_ga, t_end, n_plane, n_all, n_snap, wall):
        S = self.series
        T = np.asarray(S.times)
        R = np.asarray(S.rate).reshape(len(T), len(self.planes)) if len(T) else np.zeros((0, len(self.planes)))
        ph = np.asarray(S.phase)
        gat = ph == PHASE_CODES["gathering"]
        mean_rate = R[gat].mean(0).tolist() if gat.any() else None
        vz = np.asarray(S.extra.get("vz_inlet", []), float)
        last = T > (T[-1] - self.T_S) if len(T) else np.zeros(0, bool)
        vz_gather = float(vz[gat].mean()) if gat.any() else None
        rate_last = R[last].mean(0).tolist() if last.any() else None
        cont = None
        if gat.any():
            mr = R[gat].mean(0)[:4]
            ref = mr.mean()
            cont = float(np.max(np.abs(mr - ref)) / abs(ref)) if ref != 0 else None
        sim = self.sim
        vz_inlet = None
        sel = np.abs(sim.position[:, 2] - self.geom.z1) < self.cg_half
        if sel.any():
            vz_inlet = float(np.average(sim.velocity[sel, 2], weights=sim.mass[sel]))
        steps = int(sim.step)
        return {
            "status": status, "error": error, "scene": self.scene.name, "fidelity": self.scene.fidelity,
            "engine": "numba", "dt": self.dt, "t_end": float(sim.t), "steps": steps,
            "wall_time_s": wall, "particle_steps_per_s": float(np.mean(S.extra.get("particle_count", [0]))) * steps
            / wall if wall > 0 else None,
            "phases": self.events, "t_transient": t_tr, "t_steady": t_st, "t_gathering": t_ga,
            "t_gathering_end": t_end, "steady_reached": bool(steady_reached),
            "steady_time_after_transient": (t_st - t_tr) if (steady_reached and t_tr is not None) else None,
            "particles_final": int(sim.n), "inserted": self.n_inserted, "removed": self.n_removed,
            "lost": self.n_lost, "spilled": self.n_spilled, "mass_inserted": self.m_inserted,
            "mass_removed": self.m_removed,
            "mass_present": float(sim.mass.sum()), "bookkeeping_mismatches": self.mass_mismatch,
            "max_overlap_pp_frac": float(self.max_ov[0]), "max_overlap_pw_frac": float(self.max_ov[1]),
            "plane_z": self.planes.tolist(), "mean_volume_rate_gathering": mean_rate,
            "continuity_rel_spread_z0_z3": cont, "mean_vz_inlet_final": vz_inlet,
            "mean_vz_inlet_gathering": vz_gather, "mean_volume_rate_last_period": rate_last,
            "plane_snapshot_fraction": (n_plane / n_all) if n_all else None, "plane_snapshots": n_snap,
            "cg_planes": self.cg_planes.tolist(), "cg_half_width": self.cg_half,
            "screw_period": self.T_S, "output_interval": self.out_dt,
        }


