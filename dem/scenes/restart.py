"""Checkpoint and resume of the B050H run (:class:`dem.scenes.phases.B050HRun`).

One file, ``checkpoint.npz`` in the stage's output folder, written atomically (temporary file, then rename) at the
first output time at or after every multiple of ``dem.checkpoint_interval`` s of simulated time: the engine state
(:mod:`dem.checkpoint`) and, in the same file, the run's own state: phase and phase times, the steady-state detector,
the crossing counter, the recorded series, counters and events, the scene's random generator, and the lengths of
the partial ``particles.h5`` (``.particles.h5.partial``, cut back to them on resume; flushed before the checkpoint
is renamed, so it is never shorter than a checkpoint says).

A rerun resumes from it when the DEM-relevant scene values (those the workflow's DEM rule depends on, less
``dem.checkpoint_interval``) have the stored SHA-256; otherwise, or when the checkpoint or the partial file cannot be
used, it says why and starts again at t = 0. With the same thread count the resumed run repeats the uninterrupted
one bit for bit: a checkpoint changes nothing in the run (the list rebuild it forces happens at the same state
the next chunk would rebuild at).
"""
from __future__ import annotations

import copy
import hashlib
import json
from pathlib import Path

import numpy as np

from dem.checkpoint import read_extra

from .monitors import Series, SteadyStateDetector

__all__ = ["FORMAT", "CHECKPOINT", "LOCALS", "dem_values", "fingerprint", "save", "load", "restore",
           "ResumeRefused"]

FORMAT = "rollcomp.dem.stage-checkpoint/1"
CHECKPOINT = "checkpoint.npz"
#: the scene values the DEM depends on (workflow/rules/common.smk DEM_VALUES) and the ones that do not change it
_PATHS = ("seed", "gravity", "device", "particles", "walls", "contacts", "effects.dem", "dem", "cg.width_factor",
          "cg.plane_z")
_EXCLUDE = ("device.rolls.gap_fem", "dem.checkpoint_interval")
#: the run's scalar attributes and the run() locals a checkpoint carries
_RUN_ATTRS = ("n_inserted", "n_removed", "n_lost", "n_spilled", "m_inserted", "m_removed", "mass_mismatch")
LOCALS = ("phase", "t_transient", "t_steady", "t_gather", "t_end", "phase_origin", "steady_reached", "next_full",
          "n_plane_sum", "n_all_sum", "n_plane_snaps")


class ResumeRefused(Exception):
    """The checkpoint cannot be resumed from; ``str()`` says why."""


def dem_values(scene) -> dict:
    """{dotted path: value} of the resolved scene values the DEM depends on."""
    dump = copy.deepcopy(scene.model_dump(mode="json"))
    for path in _EXCLUDE:
        node, parts = dump, path.split(".")
        for part in parts[:-1]:
            node = node.get(part, {}) if isinstance(node, dict) else {}
        if isinstance(node, dict):
            node.pop(parts[-1], None)
    out = {}
    for path in _PATHS:
        node = dump
        for part in path.split("."):
            node = node.get(part) if isinstance(node, dict) else None
        out[path] = node
    return out


def fingerprint(values: dict) -> str:
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()


def _flat(d, prefix=""):
    if isinstance(d, dict):
        out = {}
        for k, v in d.items():
            out.update(_flat(v, f"{prefix}.{k}" if prefix else str(k)))
        return out
    return {prefix: d}


def _changed(old: dict, new: dict) -> str:
    a, b = _flat(old), _flat(new)
    diff = [k for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
    shown = ", ".join(f"{k}: {a.get(k)!r} -> {b.get(k)!r}" for k in diff[:3])
    return shown + (f" and {len(diff) - 3} more" if len(diff) > 3 else "")


def save(path, run, sim, writer, state: dict, wall_elapsed: float) -> None:
    """Checkpoint ``sim`` and ``run`` (B050HRun) with the run() locals ``state`` (:data:`LOCALS`, ``detector``)."""
    S, c, det = run.series, run.counter, state.get("detector")
    meta = {"format": FORMAT, "values": run.restart_values, "fingerprint": fingerprint(run.restart_values),
            "t": float(sim.t), "step": int(sim.step), "locals": {k: state[k] for k in LOCALS},
            "run": {k: getattr(run, k) for k in _RUN_ATTRS}, "events": run.events,
            "rng": run.rng.bit_generator.state, "particles": writer.lengths(), "extra_keys": list(S.extra),
            "detector": None if det is None else {"t_start": det.t_start, "times": det.times,
                                                  "has_sigma": det.last_sigma is not None},
            "wall_elapsed": float(wall_elapsed)}
    P = len(run.planes)
    arrays = {"meta": np.array(json.dumps(meta, default=float)), "max_ov": run.max_ov,
              "counter_slab": c._slab, "counter_vol": c._vol, "counter_pending": c.pending,
              "counter_total": c.total, "series_times": np.asarray(S.times, float),
              "series_rate": np.asarray(S.rate, float).reshape(len(S.times), P),
              "series_phase": np.asarray(S.phase, np.int64)}
    for i, k in enumerate(S.extra):
        arrays[f"series_x{i}"] = np.asarray(S.extra[k], float)
    if det is not None:
        arrays["detector_rates"] = np.asarray(det.rates, float).reshape(len(det.times), P)
        arrays["detector_sigma"] = np.zeros(0) if det.last_sigma is None else np.asarray(det.last_sigma, float)
    sim.checkpoint(path, extra=arrays)


def load(path, run) -> dict:
    """The checkpoint's run state (arrays and the decoded ``meta``); :class:`ResumeRefused` says why it cannot be
    resumed (another scene, another format, unreadable)."""
    path = Path(path)
    try:
        extra = read_extra(path)
        meta = json.loads(str(extra["meta"]))
    except (ValueError, KeyError) as exc:
        raise ResumeRefused(f"{path.name} cannot be read ({exc})") from None
    if meta.get("format") != FORMAT:
        raise ResumeRefused(f"{path.name} has format {meta.get('format')!r}, expected {FORMAT!r}")
    if meta.get("fingerprint") != fingerprint(run.restart_values):
        raise ResumeRefused(f"{path.name} was written for other DEM scene values "
                            f"({_changed(meta.get('values') or {}, run.restart_values)})")
    extra["meta"] = meta
    return extra


def restore(run, extra: dict) -> dict:
    """Put the checkpoint's run state into ``run``; returns the run() locals (with ``detector``)."""
    meta = extra["meta"]
    for k, v in meta["run"].items():
        setattr(run, k, v)
    run.events = list(meta["events"])
    run.rng.bit_generator.state = meta["rng"]
    run.max_ov = np.array(extra["max_ov"], float)
    c = run.counter
    c._slab = np.array(extra["counter_slab"], np.int64)
    c._vol = np.array(extra["counter_vol"], float)
    c.pending = np.array(extra["counter_pending"], float)
    c.total = np.array(extra["counter_total"], float)
    S = Series()
    S.times = [float(t) for t in extra["series_times"]]
    S.rate = [np.array(r) for r in extra["series_rate"]]
    S.phase = [int(p) for p in extra["series_phase"]]
    S.extra = {k: [float(v) for v in extra[f"series_x{i}"]] for i, k in enumerate(meta["extra_keys"])}
    run.series = S
    state = dict(meta["locals"])
    d = run.scene.dem
    state["detector"] = None
    if meta["detector"] is not None:
        det = SteadyStateDetector(run.T_S, d.steady.window_periods * run.T_S, d.steady.threshold,
                                  meta["detector"]["t_start"])
        det.times = [float(t) for t in meta["detector"]["times"]]
        det.rates = [np.array(r) for r in extra["detector_rates"]]
        det.last_sigma = np.array(extra["detector_sigma"]) if meta["detector"].get("has_sigma") else None
        state["detector"] = det
    return state
