"""The dense-bed benchmark of issue 3, defined once for both engines (SI units).

The bed (engine-neutral, :func:`dense_bed`):

- n spheres, radii uniform in r = 0.9 mm ± 10 % (seeded ``numpy.random.default_rng(seed)``), ρ = 1560 kg/m³;
- placed on an FCC lattice of nearest-neighbour distance d = 2 r_max (1 + gap) (no initial overlap), filled layer by
  layer from the floor, each centre jittered by a uniform random offset of at most (d/2 - r_i) / 2 per axis so the
  crystal is broken; square footprint chosen so that the bed is about as high as it is wide;
- a closed box of six plane walls (steel) touching the outermost lattice spheres, top wall 3 d above the bed;
- Table 3.2 materials: particle Y_P = 1e10 Pa (``hard_particles yes`` in LIGGGHTS), wall Y_C = 1.8e11 Pa, ν = 0.3,
  e_PP = 0.83, e_PC = 0.80, μ_PP = 0.53, μ_PC = 0.20, μr_PP = 0.25, μr_PC = 0.10; Hertz + tangential history + CDT
  rolling; gravity 9.81 m/s² along -z; dt = 1e-6 s (below the Rayleigh time 1.75e-6 s of r = 0.81 mm);
- protocol: ``n_settle`` steps of settling from the lattice under gravity (the "pour" is the lattice collapse, which
  sinks the top by ~10 % of the bed height; default n_settle = 1.5 sqrt(0.2 H / g) / dt, H the lattice height), then
  ``n_time`` steps that are timed, both reported in µs per particle-step (loop time / (steps · particles)).
  Verlet skin 0.1 r_mean = 0.09 mm, rebuild on half-skin displacement (LIGGGHTS ``neigh_modify delay 0``).

:func:`dense_bed_deck` writes the LIGGGHTS settling deck; :func:`settle_dense_bed` runs it once and keeps the settled
state (``settled.dump``, full precision, readable with :func:`settled_state` by any engine); :func:`run_dense_bed`
restarts from that state on np ranks (contact history empty at the restart, as for any engine loading the arrays)
and returns the timings of the ``n_time`` timed steps.
"""

from __future__ import annotations

import json
import math
import resource
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pipeline.contracts.liggghts_dump import read_dump

from .convert import frame_arrays
from .deck import Deck
from .runner import parse_loop_times, run_liggghts

__all__ = ["DenseBed", "dense_bed", "dense_bed_deck", "settle_dense_bed", "settled_state", "timed_bed_deck",
           "run_dense_bed", "TABLE_3_2"]

TABLE_3_2 = dict(density=1560.0, youngs_particle=1.0e10, youngs_wall=1.8e11, poisson=0.30, e_pp=0.83, e_pw=0.80,
                 mu_pp=0.53, mu_pw=0.20, mu_r_pp=0.25, mu_r_pw=0.10)


@dataclass(frozen=True)
class DenseBed:
    n: int
    seed: int
    position: np.ndarray  # (n, 3) m
    radius: np.ndarray  # (n,) m
    box_lo: tuple  # m, wall planes
    box_hi: tuple
    dt: float
    skin: float
    n_settle: int
    n_time: int
    rolling: str
    materials: dict = field(default_factory=lambda: dict(TABLE_3_2))
    gravity: tuple = (0.0, 0.0, -9.81)


def _fcc_sites(nx, ny, nz, d):
    a = d * math.sqrt(2.0)  # cubic cell side
    basis = np.array([[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]) * a
    ii, jj, kk = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(nz), indexing="ij")
    cells = np.stack([ii.ravel(), jj.ravel(), kk.ravel()], axis=1) * a
    sites = (cells[:, None, :] + basis[None, :, :]).reshape(-1, 3)
    order = np.lexsort((sites[:, 0], sites[:, 1], sites[:, 2]))  # by height, then y, then x
    return sites[order], a


def dense_bed(n: int, seed: int = 2026, *, r_mean: float = 0.9e-3, spread: float = 0.10, gap: float = 0.01,
              dt: float = 1e-6, n_settle: int | None = None, n_time: int = 2000, rolling: str = "cdt",
              youngs_particle: float | None = None) -> DenseBed:
    """The engine-neutral bed (initial lattice state, box, materials, protocol)."""
    if not (isinstance(n, (int, np.integer)) and n >= 8):
        raise ValueError(f"n = {n!r}: the dense bed needs an integer number of particles >= 8")
    if not (0 <= spread < 1 and r_mean > 0 and gap >= 0):
        raise ValueError(f"r_mean={r_mean}, spread={spread}, gap={gap}: need r_mean > 0, 0 <= spread < 1, gap >= 0")
    rng = np.random.default_rng(seed)
    r = rng.uniform(r_mean * (1 - spread), r_mean * (1 + spread), n)
    r_max = r_mean * (1 + spread)
    d = 2 * r_max * (1 + gap)
    a = d * math.sqrt(2.0)
    nx = max(1, int(round((n / 4.0) ** (1.0 / 3.0))))  # square footprint, height ≈ width
    nz = int(math.ceil(n / (4.0 * nx * nx)))
    sites, a = _fcc_sites(nx, nx, nz, d)
    x = sites[:n].copy()
    jitter = (d / 2 - r)[:, None] / 2 * rng.uniform(-1, 1, (n, 3))
    x += jitter
    margin = r_max * (1 + gap)  # wall to the outermost lattice centre
    lo = (-margin, -margin, -margin)
    top = float(x[:, 2].max()) + 3 * d
    hi = ((nx - 0.5) * a + margin, (nx - 0.5) * a + margin, top)
    if n_settle is None:  # 1.5 x the free-fall time over 10 % of the bed height (the lattice collapse)
        n_settle = int(math.ceil(1.5 * math.sqrt(2 * 0.1 * (top - 3 * d) / 9.81) / dt))
    mats = dict(TABLE_3_2)
    if youngs_particle is not None:
        mats["youngs_particle"] = float(youngs_particle)
    return DenseBed(int(n), int(seed), x, r, lo, hi, float(dt), 0.1 * r_mean, int(n_settle), int(n_time), rolling,
                    mats)


_DUMP_COLS = "id radius mass x y z vx vy vz omegax omegay omegaz"
_DUMP_FMT = "%d " + " ".join(["%.17g"] * 11)


def _deck(b: DenseBed, positions, radii, velocities=None, omegas=None) -> Deck:
    m = b.materials
    deck = Deck(box_lo=b.box_lo, box_hi=b.box_hi, youngs=(m["youngs_particle"], m["youngs_wall"]),
                poisson=(m["poisson"], m["poisson"]),
                restitution=[[m["e_pp"], m["e_pw"]], [m["e_pw"], m["e_pw"]]],
                friction=[[m["mu_pp"], m["mu_pw"]], [m["mu_pw"], m["mu_pw"]]],
                rolling_friction=[[m["mu_r_pp"], m["mu_r_pw"]], [m["mu_r_pw"], m["mu_r_pw"]]],
                rolling=b.rolling, dt=b.dt, gravity=b.gravity, skin=b.skin, thermo_every=1000)
    deck.add_particles(positions, radii, m["density"], velocities=velocities, omegas=omegas)
    deck.add_box_walls(b.box_lo, b.box_hi, 2)
    return deck


def dense_bed_deck(n: int, seed: int = 2026, directory=".", *, bed: DenseBed | None = None, **kw) -> Path:
    """Write the LIGGGHTS settling deck of :func:`dense_bed` (``dense_bed(n, seed, **kw)`` unless ``bed`` is given).

    It runs ``n_settle`` steps from the lattice and writes the settled state, full precision, to
    ``settled.dump`` (dump custom id radius mass x y z vx vy vz omegax omegay omegaz).
    """
    b = bed if bed is not None else dense_bed(n, seed, **kw)
    deck = _deck(b, b.position, b.radius)
    deck.run(b.n_settle)
    deck.add_raw(f'write_dump all custom settled.dump {_DUMP_COLS} modify format "{_DUMP_FMT}" sort id')
    return deck.write(directory)


def settled_state(path) -> dict:
    """Arrays of a settled bed (``settled.dump``): ids, position, velocity, omega, radius, mass (SI)."""
    return frame_arrays(read_dump(path))


def timed_bed_deck(bed: DenseBed, settled: dict, directory, n_time: int | None = None) -> Path:
    """Deck that restarts from a settled state (contact history starts empty) and runs ``n_time`` timed steps."""
    deck = _deck(bed, settled["position"], settled["radius"], settled["velocity"], settled["omega"])
    deck.run(bed.n_time if n_time is None else n_time)
    return deck.write(directory)


def settle_dense_bed(n: int, seed: int = 2026, directory=".", *, timeout: float | None = None, nice: int = 0,
                     **kw) -> Path:
    """Run the settling deck once (np = 1) and return ``directory/settled.dump``; reused when already there for the
    same bed parameters (``bed.json``)."""
    directory = Path(directory)
    b = dense_bed(n, seed, **kw)
    key = json.dumps({"n": b.n, "seed": b.seed, "dt": b.dt, "n_settle": b.n_settle, "rolling": b.rolling,
                      "materials": b.materials}, sort_keys=True)
    out = directory / "settled.dump"
    if out.is_file() and (directory / "bed.json").is_file() and (directory / "bed.json").read_text() == key:
        return out
    dense_bed_deck(n, seed, directory, bed=b)
    res = run_liggghts(directory, np=1, timeout=timeout, nice=nice)
    if not out.is_file() or res.loops[-1].atoms != n:
        raise RuntimeError(f"settling lost particles or wrote no settled.dump (see {res.log})")
    (directory / "bed.json").write_text(key)
    return out


def run_dense_bed(n: int, seed: int = 2026, directory=".", *, np: int = 1, timeout: float | None = None,
                  settle_nice: int = 0, **kw) -> dict:
    """Settle (cached in ``directory/settle``) and time ``n_time`` steps on ``np`` ranks in ``directory/np<np>``.

    Returns µs per particle-step from LIGGGHTS' loop (wall) time, and from the CPU time of the timed process tree
    (all ranks, including reading the data file), with the settling cost when it ran now.
    """
    directory = Path(directory)
    bed = dense_bed(n, seed, **kw)
    settled = settle_dense_bed(n, seed, directory / "settle", timeout=timeout, nice=settle_nice, **kw)
    settle_log = (directory / "settle" / "log.liggghts").read_text(errors="replace")
    settle_loop = parse_loop_times(settle_log)[0]
    state = settled_state(settled)
    tdir = directory / f"np{np}"
    timed_bed_deck(bed, state, tdir)
    cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = run_liggghts(tdir, np=np, timeout=timeout)
    cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    (timed,) = res.loops
    if timed.atoms != n:
        raise RuntimeError(f"the bed lost particles: {timed.atoms} of {n} left (see {res.log})")
    return {"n": n, "np": np, "dt": bed.dt, "youngs_particle": bed.materials["youngs_particle"],
            "settle_steps": settle_loop.steps, "settle_us_per_particle_step": settle_loop.us_per_particle_step,
            "time_steps": timed.steps, "us_per_particle_step": timed.us_per_particle_step,
            "cpu_us_per_particle_step": 1e6 * cpu / (timed.steps * n), "loop_s": timed.seconds,
            "wall_s": res.wall_s, "log": str(res.log)}
