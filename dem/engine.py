"""The DEM engine: :class:`dem.setup.DemSetup` (a params record) -> :class:`Simulation` (state, lists, run loop).

State is a structure of arrays (one NumPy array per field, index = particle slot, ``ids`` = persistent id):
position x (N,3) m, velocity v (N,3) m/s, angular velocity ω (N,3) rad/s, force F (N,3) N, torque T (N,3) N m,
radius r (N,) m, mass m (N,) kg, moment of inertia I = (2/5) m r² (N,) kg m², material (N,) int, ids (N,) int64.
Masses follow from the material density. Integration, lists and forces: :mod:`dem.kernels`.
"""
from __future__ import annotations

import importlib
import math
import time
from typing import Sequence

import numba
import numpy as np

from .checkpoint import read_checkpoint, write_checkpoint
from .insertion import place_spheres
from .kernels import STATUS_OK, STATUS_OVERLAP, make_stepper
from .materials import DemInputError
from .progress import Progress
from .setup import Callback, DemSetup, Particles
from .timestep import check_dt, time_scales

__all__ = ["Simulation", "SimulationError"]


class SimulationError(RuntimeError):
    """The run was stopped by the run-time watch (overlap too large, non-finite value)."""


def _compile_walls(walls):
    """(compiled wall data, kernel module name) from a WallSet-like builder / compiled data / None.

    The kernel module is the builder's (or data's) ``kernel_module`` attribute, default ``"dem.walls"``."""
    if walls is None:
        return None, None
    module = getattr(walls, "kernel_module", "dem.walls")
    if hasattr(walls, "compile"):
        walls = walls.compile()
    try:
        len(walls.kind), walls.material
    except (AttributeError, TypeError):
        raise DemInputError(f"walls = {type(walls).__name__}: expected a dem.walls.WallSet or WallArrays") from None
    return walls, module


class Simulation:
    """A running DEM system. Build from a :class:`DemSetup`; advance with :meth:`run`.

    Public state (read; write through the methods): ``t``, ``step``, ``position``, ``velocity``, ``omega``,
    ``force``, ``torque``, ``radius``, ``mass``, ``inertia``, ``material``, ``ids``, counters ``inserted``,
    ``removed``, ``inserted_mass``, ``removed_mass``, ``n_rebuilds``.
    """

    def __init__(self, setup: DemSetup, _state=None):
        setup.validate()
        self.setup = setup
        self.mats = setup.materials.compile()
        self.model = setup.contact
        self.P = self.model.params(self.mats)
        self.H = max(1, self.model.history_layout()[3])
        self.periodic = setup.periodic is not None
        self.L = setup.periodic.length if self.periodic else 1.0
        self.z0 = setup.periodic.z0 if self.periodic else 0.0
        self.walls, self.wall_module = _compile_walls(setup.walls)
        self.wdata = self.walls if self.walls is not None else np.zeros(1)
        self.nw = len(self.walls.kind) if self.walls is not None else 0
        self.wall_materials = [int(k) for k in self.walls.material] if self.walls is not None else []
        self.kernels = make_stepper(self.model, self.periodic, self.wall_module)
        self.rebuild_fn, self.forces_fn, self.advance_fn = (self.kernels.rebuild, self.kernels.forces,
                                                            self.kernels.advance)
        self.g = np.asarray(setup.gravity, float)
        self.nch = int(setup.threads)
        self.rng = np.random.default_rng(setup.seed)
        self.t = 0.0
        self.step = 0
        self.inserted = 0
        self.removed = 0
        self.inserted_mass = 0.0
        self.removed_mass = 0.0
        self.n_rebuilds = 0
        self.stats = np.zeros(2, np.int64)
        self._ins_done = [0] * len(setup.insertion)
        self._ins_owed = [0.0] * len(setup.insertion)
        self._ins_last = [0.0] * len(setup.insertion)
        self._next_id = 0
        self.rebuild_time = 0.0
        self._checkpoint_next = setup.checkpoint_every
        p = setup.particles
        if p is None:
            p = Particles(np.zeros((0, 3)), np.zeros(0))
        self._init_arrays(p)
        rmax = [float(self.radius.max())] if len(self.radius) else []
        rmax += [ins.r_mean * (1 + ins.r_spread) for ins in setup.insertion]
        if not rmax:
            raise DemInputError("particles: no particles and no insertion: nothing to simulate")
        self.rmax_expected = max(rmax)
        self.skin = setup.skin if setup.skin is not None else 0.3 * self.rmax_expected
        if self.periodic and self.L < 2 * (2 * self.rmax_expected + self.skin):
            raise DemInputError(f"periodic.length = {self.L!r} m: must be >= 2 (2 r_max + skin) = "
                                f"{2 * (2 * self.rmax_expected + self.skin):.4g} m for the minimum image")
        self._check_pairs_known()
        self._check_dt()
        self.t_build = 0.0
        self._stale_ids = None      # ids the lists were built for, while a deferred rebuild is pending
        self._empty_lists()
        if _state is None:
            self._rebuild(self.ids.copy())
            self._alloc_buffers()
            self._forces()

    # ---------------------------------------------------------------- set-up helpers
    def _init_arrays(self, p):
        x = np.ascontiguousarray(np.asarray(p.position, float).reshape(-1, 3))
        n = len(x)
        r = np.ascontiguousarray(np.asarray(p.radius, float).reshape(n))
        if np.any(~(r > 0)):
            raise DemInputError("particles.radius: every radius must be > 0 m")
        mat = np.broadcast_to(np.asarray(p.material, np.int64), (n,)).copy()
        if n and (mat.min() < 0 or mat.max() >= self.mats.n):
            raise DemInputError(f"particles.material: indices must be in [0, {self.mats.n - 1}]")
        self.position = x
        self.velocity = np.zeros((n, 3)) if p.velocity is None else np.array(p.velocity, float).reshape(n, 3)
        self.omega = np.zeros((n, 3)) if p.omega is None else np.array(p.omega, float).reshape(n, 3)
        self.force = np.zeros((n, 3))
        self.torque = np.zeros((n, 3))
        self.radius = r
        self.material = mat
        self.mass = self.mats.density[mat] * (4.0 / 3.0) * np.pi * r ** 3
        self.inertia = 0.4 * self.mass * r ** 2
        self.ids = np.arange(n, dtype=np.int64) if p.ids is None else np.asarray(p.ids, np.int64).copy()
        if len(np.unique(self.ids)) != n or (n and self.ids.min() < 0):
            raise DemInputError("particles.ids: ids must be unique and >= 0")
        self._next_id = int(self.ids.max()) + 1 if n else 0
        self.xref = self.position.copy()

    def _used_materials(self):
        used = set(np.unique(self.material).tolist()) | {ins.material for ins in self.setup.insertion}
        return sorted(used)

    def _check_pairs_known(self):
        used = self._used_materials()
        wm = self.wall_materials
        for a in used:
            for b in used + wm:
                if not self.mats.pair_set[a, b]:
                    raise DemInputError(f"materials: pair ({self.setup.materials.materials[a].name}, "
                                        f"{self.setup.materials.materials[b].name}) has no set_pair values")

    def _check_dt(self):
        radius = list(self.radius)
        mat = list(self.material)
        for ins in self.setup.insertion:
            radius.append(ins.r_mean * (1 - ins.r_spread))
            mat.append(ins.material)
        wm = self.wall_materials
        self.t_rayleigh, self.t_hertz = time_scales(radius, mat, self.mats, wm, self.setup.v_max)
        check_dt(self.setup.dt, self.t_rayleigh, self.t_hertz, self.setup.rayleigh_fraction,
                 self.setup.hertz_fraction, self.setup.dt_override)

    def _empty_lists(self):
        n = len(self.position)
        H = self.H
        self.NB = (np.zeros(n + 1, np.int64), np.zeros(0, np.int64), np.zeros((0, H)),
                   np.zeros(self.nch + 1, np.int64))
        self.WC = (np.zeros(n + 1, np.int64), np.zeros(0, np.int64), np.zeros(0, np.int64),
                   np.zeros((0, H)), np.zeros(0))

    def _S(self):
        return (self.position, self.velocity, self.omega, self.force, self.torque, self.radius, self.mass,
                self.inertia, self.material, self.ids, self.xref)

    def _alloc_buffers(self):
        n = len(self.position)
        self.fbuf = np.zeros((self.nch, n, 3))
        self.tbuf = np.zeros((self.nch, n, 3))
        self.ovbuf = np.zeros((2, self.nch))
        self.ovidx = np.zeros((2, self.nch), np.int64)
        self.dmax = np.zeros((self.nch, 2))

    def _rebuild(self, old_ids):
        t0 = time.perf_counter()
        self.NB, self.WC = self.rebuild_fn(self.t, self._S(), self.NB, self.WC, self.wdata, self.nw, self.skin,
                                           self.L, self.z0, self.nch, old_ids)
        self.t_build = self.t
        self.n_rebuilds += 1
        self.rebuild_time += time.perf_counter() - t0

    def _invalidate(self, old_ids):
        """The particle set changed: the lists (built for ``old_ids``) must be rebuilt before the next use."""
        if self._stale_ids is None:
            self._stale_ids = old_ids

    def sync_lists(self):
        """Rebuild the lists now if an insertion/removal deferred it (history carried by particle id)."""
        if self._stale_ids is not None:
            old, self._stale_ids = self._stale_ids, None
            self._rebuild(old)
            self._alloc_buffers()

    def _forces(self):
        self.sync_lists()
        numba.set_num_threads(self.nch)
        g = self.g
        return self.forces_fn(self.t, self._S(), self.NB, self.WC, self.P, self.wdata, g[0], g[1], g[2],
                              self.setup.dt, self.L, self.fbuf, self.tbuf, self.ovbuf, self.ovidx)

    def wall_speed(self, t0, t1) -> float:
        """Bound (m/s) of how fast the walls' distance fields change over [t0, t1] (rebuild criterion)."""
        if self.walls is None:
            return 0.0
        speed = importlib.import_module(self.wall_module).wall_max_approach_speed
        return max((max(speed(self.walls, w, t0), speed(self.walls, w, t1)) for w in range(self.nw)), default=0.0)

    # ---------------------------------------------------------------- public helpers
    @property
    def n(self) -> int:
        return len(self.position)

    def index_of(self, ids):
        """Slot indices of the given particle ids (KeyError if one is absent)."""
        pos = {int(k): i for i, k in enumerate(self.ids)}
        return np.array([pos[int(k)] for k in np.atleast_1d(ids)], np.int64)

    def kinetic_energy(self) -> float:
        return float(0.5 * np.sum(self.mass * np.sum(self.velocity ** 2, 1))
                     + 0.5 * np.sum(self.inertia * np.sum(self.omega ** 2, 1)))

    def momentum(self) -> np.ndarray:
        return (self.mass[:, None] * self.velocity).sum(0)

    def add_particles(self, position, radius, material=0, velocity=None, omega=None, defer=False):
        """Append particles (new ids); lists are rebuilt (``defer=True``: at the next run/forces/checkpoint, so
        that a removal and an insertion between two runs cost one rebuild). Returns their ids."""
        position = np.asarray(position, float).reshape(-1, 3)
        k = len(position)
        radius = np.asarray(radius, float).reshape(k)
        if np.any(~(radius > 0)):
            raise DemInputError("add_particles: radius must be > 0 m")
        mat = np.broadcast_to(np.asarray(material, np.int64), (k,)).copy()
        mass = self.mats.density[mat] * (4.0 / 3.0) * np.pi * radius ** 3
        ids = np.arange(self._next_id, self._next_id + k, dtype=np.int64)
        self._next_id += k
        old_ids = self.ids
        vel = np.zeros((k, 3)) if velocity is None else np.broadcast_to(np.asarray(velocity, float), (k, 3))
        om = np.zeros((k, 3)) if omega is None else np.broadcast_to(np.asarray(omega, float), (k, 3))
        self.position = np.ascontiguousarray(np.vstack([self.position, position]))
        self.velocity = np.ascontiguousarray(np.vstack([self.velocity, vel]))
        self.omega = np.ascontiguousarray(np.vstack([self.omega, om]))
        self.force = np.ascontiguousarray(np.vstack([self.force, mass[:, None] * self.g[None, :]]))
        self.torque = np.ascontiguousarray(np.vstack([self.torque, np.zeros((k, 3))]))
        self.radius = np.concatenate([self.radius, radius])
        self.mass = np.concatenate([self.mass, mass])
        self.inertia = np.concatenate([self.inertia, 0.4 * mass * radius ** 2])
        self.material = np.concatenate([self.material, mat])
        self.ids = np.concatenate([self.ids, ids])
        self.xref = self.position.copy()
        self._invalidate(old_ids)
        if not defer:
            self.sync_lists()
        self.inserted += k
        self.inserted_mass += float(mass.sum())
        return ids

    def remove_particles(self, mask, defer=False):
        """Remove the particles where ``mask`` is True; lists are rebuilt (history of survivors kept; ``defer``
        as in :meth:`add_particles`)."""
        mask = np.asarray(mask, bool)
        if not mask.any():
            return 0
        keep = ~mask
        old_ids = self.ids
        self.removed += int(mask.sum())
        self.removed_mass += float(self.mass[mask].sum())
        for name in ("position", "velocity", "omega", "force", "torque", "radius", "mass", "inertia",
                     "material", "ids", "xref"):
            setattr(self, name, np.ascontiguousarray(getattr(self, name)[keep]))
        self._invalidate(old_ids)
        if not defer:
            self.sync_lists()
        return int(mask.sum())

    # ---------------------------------------------------------------- insertion / removal
    def _exchange(self):
        for k, ins in enumerate(self.setup.insertion):
            # owed particles accumulate at the current rate (a callback may change ins.rate during the run)
            a = max(self._ins_last[k], ins.t_start)
            b = min(self.t, ins.t_end)
            if b > a:
                self._ins_owed[k] += ins.rate * (b - a)
            self._ins_last[k] = self.t
            want = int(math.floor(self._ins_owed[k] + 1e-9))
            if want <= 0:
                continue
            lo = np.asarray(ins.lo, float)
            hi = np.asarray(ins.hi, float)
            rr = ins.r_mean * (1.0 + ins.r_spread * (2.0 * self.rng.random(want) - 1.0))
            pos, ok = place_spheres(self.position, self.radius, lo, hi, rr, self.rng, ins.attempts,
                                    self.L if self.periodic else 0.0)
            if ok.any():
                self.add_particles(pos[ok], rr[ok], ins.material, ins.velocity, defer=True)
            self._ins_done[k] += int(ok.sum())
            self._ins_owed[k] -= int(ok.sum())
        for rem in self.setup.removal:
            lo = np.asarray(rem.lo, float)
            hi = np.asarray(rem.hi, float)
            inside = np.all((self.position >= lo) & (self.position <= hi), axis=1)
            self.remove_particles(inside, defer=True)

    # ---------------------------------------------------------------- run loop
    def run(self, t_end: float, callbacks: Sequence[Callback] = (), progress: bool | None = None):
        """Advance to ``t_end`` (s). Callbacks run every ``every`` steps; insertion/removal every
        ``exchange_every`` steps; checkpoints every ``checkpoint_every`` s. Raises :class:`SimulationError`
        when the watch trips (the last checkpoint is kept)."""
        dt = self.setup.dt
        n_total = int(round((t_end - self.t) / dt))
        if n_total <= 0:
            return self
        numba.set_num_threads(self.nch)
        has_ex = bool(self.setup.insertion or self.setup.removal)
        periods = [cb.every for cb in callbacks]
        if has_ex:
            periods.append(self.setup.exchange_every)
        bar = Progress(t_end, self.t, self.setup.progress if progress is None else progress)
        g = self.g
        done = 0
        try:
            while done < n_total:
                chunk = n_total - done
                for p in periods:
                    chunk = min(chunk, p - self.step % p)
                if self._checkpoint_next is not None:
                    k = int(math.ceil((self._checkpoint_next - self.t) / dt - 1e-9))
                    chunk = min(chunk, max(1, k))
                self.sync_lists()   # after an exchange or a callback that changed the particle set
                w0 = time.perf_counter()
                st = self.advance_fn(chunk, self.step, dt, self._S(), self.NB, self.WC, self.P, self.wdata, self.nw,
                                     g[0], g[1], g[2], self.skin, self.L, self.z0,
                                     self.wall_speed(self.t, self.t + chunk * dt), self.t_build,
                                     self.setup.max_overlap, self.setup.check_every, self.fbuf, self.tbuf,
                                     self.ovbuf, self.ovidx, self.dmax, self.stats)
                status, nd, bad, val, self.NB, self.WC, self.t_build = st
                self.step += nd
                done += nd
                self.t = self.step * dt
                self.n_rebuilds = int(self.stats[0]) + 0
                bar.update(self.t, self.step, self.n * nd, time.perf_counter() - w0)
                if status != STATUS_OK:
                    self._stop(status, bad, val)
                if has_ex and self.step % self.setup.exchange_every == 0:
                    self._exchange()
                stop = False
                for cb in callbacks:
                    if self.step % cb.every == 0 and cb.fn(self) == "stop":
                        stop = True
                if self._checkpoint_next is not None and self.t >= self._checkpoint_next - 0.5 * dt:
                    self.checkpoint(self.setup.checkpoint_path)
                    self._checkpoint_next += self.setup.checkpoint_every
                if stop:
                    break
        finally:
            bar.close()
        return self

    def _stop(self, status, bad, val):
        pid = int(self.ids[bad]) if 0 <= bad < self.n else -1
        where = f"particle id {pid} at position {self.position[bad].tolist()}" if pid >= 0 else "unknown particle"
        keep = f"; last checkpoint kept at {self.setup.checkpoint_path}" if self.setup.checkpoint_path else ""
        if status == STATUS_OVERLAP:
            raise SimulationError(
                f"t = {self.t:.6g} s (step {self.step}): overlap {val:.3g} of the radius exceeds max_overlap = "
                f"{self.setup.max_overlap} for {where}: the contacts are too soft or dt too large "
                f"(dt = {self.setup.dt:.3g} s, t_R = {self.t_rayleigh:.3g} s, t_H = {self.t_hertz:.3g} s){keep}")
        raise SimulationError(f"t = {self.t:.6g} s (step {self.step}): non-finite position/velocity/force for "
                              f"{where}: the integration diverged (reduce dt){keep}")

    # ---------------------------------------------------------------- checkpoint / output
    def checkpoint(self, path, extra: dict | None = None):
        """Write the full state (incl. contact history and RNG state) atomically, with the caller's ``extra``
        arrays; see :mod:`dem.checkpoint`."""
        if path is None:
            raise DemInputError("checkpoint path is None: set DemSetup.checkpoint_path")
        self.sync_lists()
        write_checkpoint(self, path, extra)

    @classmethod
    def restart(cls, setup: DemSetup, path) -> "Simulation":
        """Rebuild a Simulation from ``setup`` and the checkpoint at ``path``."""
        return read_checkpoint(cls, setup, path)
