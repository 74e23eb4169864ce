"""Checkpoint/restart: the full state (particles, forces, contact lists and history, wall contact slots, counters,
RNG state, time, step) in one ``.npz``, written atomically (temporary file, then ``os.replace``).

With the same setup and thread count, a resumed run reproduces the uninterrupted trajectory exactly (the lists, the
displacement reference and the last build time are restored, so rebuilds happen at the same steps).
A caller's own state (a scene runner's phase, monitors, series) rides in the same file as ``extra`` arrays
(:func:`read_extra`), so engine and caller state are replaced together or not at all.
"""
from __future__ import annotations

import json
import zipfile
from pathlib import Path

import numpy as np

from pipeline.atomic import atomic_path

from .materials import DemInputError

__all__ = ["write_checkpoint", "read_checkpoint", "read_extra", "FORMAT"]

FORMAT = "rollcomp.dem.checkpoint/2"
_WC = ("wc_start", "wc_w", "wc_key", "wc_hist", "wc_gap")   # the wall candidate list (engine's WC)
_ARRAYS = ("position", "velocity", "omega", "force", "torque", "radius", "mass", "inertia", "material", "ids",
           "xref")
_SCALARS = ("t", "step", "inserted", "removed", "inserted_mass", "removed_mass", "n_rebuilds", "t_build",
            "_next_id", "_checkpoint_next")


def write_checkpoint(sim, path, extra: dict | None = None) -> None:
    """Write ``sim`` (and the caller's ``extra`` {name: array}) to ``path`` atomically."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = {k: getattr(sim, k) for k in _ARRAYS}
    for k, a in zip(("nb_start", "nb_j", "nb_hist", "nb_chunks"), sim.NB):
        data[k] = a
    for k, a in zip(_WC, sim.WC):
        data[k] = a
    meta = {k: getattr(sim, k) for k in _SCALARS}
    meta.update(format=FORMAT, ins_done=sim._ins_done, ins_owed=sim._ins_owed, ins_last=sim._ins_last, rng=sim.rng.bit_generator.state, stats=sim.stats.tolist(),
                threads=sim.nch, n=sim.n)
    data["meta"] = np.array(json.dumps(meta, default=float))
    for k, a in (extra or {}).items():
        data["extra_" + k] = np.asarray(a)
    with atomic_path(path) as tmp:
        np.savez(tmp, **data)


def read_extra(path) -> dict:
    """The caller's ``extra`` arrays of the checkpoint at ``path`` ({} if none); DemInputError if unreadable."""
    try:
        with np.load(Path(path), allow_pickle=False) as z:
            return {k[6:]: z[k] for k in z.files if k.startswith("extra_")}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise DemInputError(f"checkpoint {path}: cannot be read ({exc})") from None


def read_checkpoint(cls, setup, path):
    path = Path(path)
    try:
        z = np.load(path, allow_pickle=False)
        meta = json.loads(str(z["meta"]))
    except (OSError, KeyError, ValueError) as exc:
        raise DemInputError(f"checkpoint {path}: cannot be read ({exc})") from None
    if meta.get("format") != FORMAT:
        raise DemInputError(f"checkpoint {path}: format {meta.get('format')!r}, expected {FORMAT!r}")
    if int(meta["threads"]) != setup.threads:
        raise DemInputError(f"checkpoint {path}: written with threads = {meta['threads']}, setup has "
                            f"threads = {setup.threads} (the force chunks would differ)")
    sim = cls(setup, _state=True)
    for k in _ARRAYS:
        setattr(sim, k, np.ascontiguousarray(z[k]))
    sim.NB = tuple(np.ascontiguousarray(z[k]) for k in ("nb_start", "nb_j", "nb_hist", "nb_chunks"))
    sim.WC = tuple(np.ascontiguousarray(z[k]) for k in _WC)
    for k in _SCALARS:
        setattr(sim, k, meta[k])
    sim.step = int(sim.step)
    sim._ins_done = list(meta["ins_done"])
    sim._ins_owed = list(meta["ins_owed"])
    sim._ins_last = list(meta["ins_last"])
    sim.rng.bit_generator.state = meta["rng"]
    sim.stats[:] = meta["stats"]
    sim._alloc_buffers()
    return sim
