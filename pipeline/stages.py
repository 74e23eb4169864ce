"""The stages as the top floor runs them: which module each one is (``STAGES``), whether it is built, and
:func:`run_stage`, one stage of a scene into ``results/<scene>/<stage>/`` with its metrics.json (used by the
``rollcomp`` commands and the accuracy-cost study)."""
from __future__ import annotations

import importlib
import importlib.util
import json
import os
import sys
import time
from pathlib import Path

from .atomic import write_json
from .interrupt import Interrupted, check, pending
from .paraview import particles_to_paraview

__all__ = ["STAGES", "OUTPUTS", "UsageError", "module_exists", "stage_available", "results_dir", "run_stage", "log"]


#: stage name -> (module with ``run``, what it computes)
STAGES = {
    "dem": ("dem.stage", "Numba DEM of the screw feeder: particles.h5, throughput.h5"),
    "cg": ("coarse_grain.stage", "coarse graining at the inlet plane: inlet_fields.h5, profiles.h5"),
    "fem": ("fem.stage", "FEniCSx DPC nip model: nip.h5, fields"),
}


#: the contracts each stage writes (removed when a run of it fails or is interrupted: never a stale one downstream)
OUTPUTS = {"dem": ("particles.h5", "throughput.h5"), "cg": ("inlet_fields.h5", "profiles.h5"), "fem": ("nip.h5",)}


class UsageError(Exception):
    """Bad arguments or a stage that does not exist yet: exit code 2."""


def module_exists(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except ModuleNotFoundError:
        return False


def stage_available(stage: str) -> bool:
    return module_exists(STAGES[stage][0])


def results_dir(scene, root: str | os.PathLike = "results") -> Path:
    """``root/<scene name>``: the stages' outputs go to its ``<stage>/`` folders."""
    return Path(root) / scene.name


def log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def _stat_id(path: Path):
    """(inode, mtime_ns, size) of ``path``, or None if absent: a file replaced or rewritten gets another."""
    try:
        st = path.stat()
    except OSError:
        return None
    return st.st_ino, st.st_mtime_ns, st.st_size


def _stage_stopped(stage: str, out: Path, exc: BaseException, metrics_before):
    """A stage that failed or was interrupted leaves none of its contracts under their final names and a
    metrics.json saying why (unless it wrote its own in this run). Returns the exception to raise: an interruption
    that its stage did not place gets where and how to go on (the stage's checkpoint.npz, if it keeps one)."""
    interrupted = isinstance(exc, KeyboardInterrupt) or pending() is not None
    if not interrupted and isinstance(exc, (ValueError, UsageError, SystemExit)):
        return exc   # input refused (exit 2): the stage did no work, its earlier outputs stand
    for name in OUTPUTS.get(stage, ()):
        (out / name).unlink(missing_ok=True)
    status = "interrupted" if interrupted else "failed"
    if interrupted and not (isinstance(exc, Interrupted) and exc.where):   # raised (or wrapped) in the stage's code
        ck = out / "checkpoint.npz"
        signum = exc.signum if isinstance(exc, Interrupted) else (pending() or 2)   # 2: SIGINT, Python's default
        exc = Interrupted(signum, f"during the {stage} stage",
                          f"a rerun resumes from its checkpoint ({ck})" if ck.exists() else "a rerun starts it again")
    if _stat_id(out / "metrics.json") in (None, metrics_before):
        write_json(out / "metrics.json", {"status": status, "error": str(exc) or type(exc).__name__,
                                           "stage": stage})
    return exc


def run_stage(stage: str, scene, root: Path, **kw) -> dict:
    """Run ``stage`` of ``scene`` into ``root/<stage>/`` and leave this run's metrics.json there (a failed or
    interrupted run leaves none of its contracts, :func:`_stage_stopped`); returns the metrics."""
    check(f"before the {stage} stage")   # `rollcomp run`: no stage starts after a signal
    if not stage_available(stage):
        raise UsageError(f"stage {stage!r} is not built yet ({STAGES[stage][1]}); see the open issues")
    mod = importlib.import_module(STAGES[stage][0])
    out = root / stage
    out.mkdir(parents=True, exist_ok=True)
    before = _stat_id(out / "metrics.json")
    t0 = time.perf_counter()
    try:
        if stage == "dem":
            metrics = mod.run(scene, out, **kw)
        elif stage == "cg":
            metrics = mod.run(scene, out, dem_dir=root / "dem", **kw)
        else:
            inlet = root / "cg" / "inlet_fields.h5"
            metrics = mod.run(scene, out, inlet=inlet if scene.effects.fem.inlet == "cg" else None, **kw)
    except BaseException as exc:
        stopped = _stage_stopped(stage, out, exc, before)
        if stopped is exc:
            raise
        raise stopped from None
    metrics = dict(metrics or {})
    metrics.setdefault("wall_time_s", time.perf_counter() - t0)
    # every run leaves this run's metrics (the workflow and the report read them): what the stage wrote to
    # metrics.json in this run, if it did, with the returned metrics over it; a file of an earlier run is replaced
    written = {}
    if _stat_id(out / "metrics.json") not in (None, before):
        try:
            written = json.loads((out / "metrics.json").read_text())
        except (OSError, ValueError):
            written = {}
    write_json(out / "metrics.json", {**(written if isinstance(written, dict) else {}),
                                       **{k: v for k, v in metrics.items() if not k.startswith("_")}})
    if stage == "dem" and (out / "particles.h5").exists():   # the particles for ParaView: dem/paraview/particles.pvd
        particles_to_paraview(out / "particles.h5", out / "paraview")
    log(f"{stage}: done in {metrics['wall_time_s']:.1f} s -> {out}")
    return metrics
