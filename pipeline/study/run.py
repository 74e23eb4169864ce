"""Running the ladders: one results folder per rung (the upstream stages linked from the base run or a DEM rung),
read back when finished, its outputs and errors written to ``accuracy_cost.csv`` after every rung."""
from __future__ import annotations

import json
import os
import time
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from ..scene import SceneError, parse_scene
from ..stages import run_stage
from .errors import _rung_rows, extract_outputs
from .ladders import STAGES, Ladder, Rung, apply_overrides, ladders
from .noise import mark_noise, noise_floor
from .plots import plot_study
from .table import _write_rows
from .timing import _cpu_time, _timing_of, base_stage_timing

__all__ = ["run_study", "scene_diff"]

_CHAIN = {"dem": ["dem", "cg"], "cg": ["cg"], "fem": ["fem"], "pipeline": ["dem", "cg", "fem"]}



def _slug(s: str) -> str:
    """ASCII file-name part (scene names allow [A-Za-z0-9_.-] only)."""
    s = s.replace("Δ", "D").replace("α", "alpha").replace("ε", "eps")
    return "".join(c if (c.isascii() and c.isalnum()) or c in ".-" else "_" for c in s).strip("_")[:40]



def _rung_scene(base_data: dict, rung: Rung, name: str):
    data = apply_overrides(base_data, rung.overrides)
    data["name"] = name
    data.setdefault("fem", {})["noise_band"] = False   # a rung measures an error, not the DEM noise: no extra FEM runs
    text = yaml.safe_dump(data, sort_keys=False)
    return parse_scene(data, f"<study rung {name}>", text), text



def _flat(d: Any, pre: str = "") -> dict:
    if not isinstance(d, dict):
        return {pre: d}
    out = {}
    for k, v in d.items():
        out.update(_flat(v, f"{pre}.{k}" if pre else str(k)))
    return out



def scene_diff(ran_yaml: Path, now_text: str) -> str:
    """The scene keys (``key=value it ran with``) where a finished rung's ``scene.yaml`` differs from the rung as the
    current base scene defines it (name and description ignored): a rung read back from an older scene says so."""
    if not ran_yaml.exists():
        return ""

    def resolved(text, where):
        # with the defaults of the present schema filled in: a key added since the rung ran (with a default that
        # keeps the old behaviour, e.g. fem.max_periods) is not a difference; an unparsable scene is compared raw
        data = yaml.safe_load(text)
        try:
            return _flat(parse_scene(data, where, text).model_dump(mode="json"))
        except (SceneError, ValueError, TypeError):
            return _flat(data)

    a, b = resolved(ran_yaml.read_text(), str(ran_yaml)), resolved(now_text, "<rung>")
    keys = sorted(k for k in set(a) | set(b) if k not in ("name", "description") and a.get(k) != b.get(k))
    return "; ".join(f"{k}={a.get(k)}" for k in keys)



def _is_base(base_data: dict, rung: Rung) -> bool:
    """True when the rung's overrides leave the base scene unchanged (it is the base run)."""
    return apply_overrides(base_data, rung.overrides) == base_data



def _first_stage(overrides: dict) -> str:
    """The first stage a set of scene overrides changes ("fem" when none does)."""
    keys = list(overrides)
    if any(not k.startswith(("cg.", "fem.", "effects.fem.")) for k in keys):
        return "dem"
    return "cg" if any(k.startswith("cg.") for k in keys) else "fem"



def _plan(lad: Ladder, rung: Rung, root: Path, study: Path):
    """(stages to run, {upstream stage: folder to link}, (wall, CPU) of the reused upstream runs) of one rung, or
    None when a pipeline rung needs a DEM run that no DEM ladder rung in ``study`` holds (pipeline rungs never
    run the DEM themselves: the DEM ladders do)."""
    if lad.stage != "pipeline":
        up = {"dem": [], "cg": ["dem"], "fem": ["dem", "cg"]}[lad.stage]
        return _CHAIN[lad.stage], {u: root / u for u in up}, (0.0, 0.0)
    first = _first_stage(rung.overrides)
    if first == "fem":
        return ["fem"], {"dem": root / "dem", "cg": root / "cg"}, _timing_of(root, ["dem", "cg"])
    if first == "cg":
        return ["cg", "fem"], {"dem": root / "dem"}, _timing_of(root, ["dem"])
    dem_part = {k: v for k, v in rung.overrides.items() if not k.startswith(("cg.", "fem.", "effects.fem."))}
    want = json.loads(json.dumps(dem_part))
    for rec in sorted(study.glob("*__dem__*/rung.json")):
        r = json.loads(rec.read_text())
        if r.get("status") == "ok" and r.get("overrides") == want and (rec.parent / "dem" / "metrics.json").exists():
            cg_changed = any(k.startswith("cg.") for k in rung.overrides)
            chain = ["cg", "fem"] if cg_changed else ["fem"]
            src = {"dem": rec.parent / "dem"} | ({} if cg_changed else {"cg": rec.parent / "cg"})
            return chain, src, _timing_of(rec.parent, [])
    return None



def _base_done(root: Path, stage: str) -> bool:
    return all((root / st / "metrics.json").exists() for st in _CHAIN[stage])



def _reuse_base(root: Path, rroot: Path, stage: str, rung: Rung) -> dict:
    """Link the base run's outputs into the rung folder; timing from the stages' metrics.json (CPU time and load
    where the base run recorded them in ``root/study/base_timing.json``)."""
    rroot.mkdir(parents=True, exist_ok=True)
    for st in ("dem", "cg", "fem"):
        src, dst = root / st, rroot / st
        if src.exists() and not dst.exists():
            os.symlink(src.resolve(), dst, target_is_directory=True)
    t = [base_stage_timing(root, st) for st in _CHAIN[stage]]
    wall = sum(x["wall_time_s"] for x in t)
    cpu = sum(x["cpu_time_s"] for x in t)
    load = float(np.mean([x["load_avg"] for x in t]))
    return dict(overrides=rung.overrides, wall_time_s=wall, cpu_time_s=cpu, load_avg=load, status="ok",
                reused="base run")



def _screw_period(scene) -> float | None:
    """T_S = 60/ω_S (s) of the scene's screw (the CG phase-average period), None where the device has none."""
    try:
        from coarse_grain.settings import settings_from_scene  # coarse_grain compiles numba kernels on import

        return float(settings_from_scene(scene).period)
    except Exception:  # noqa: BLE001 - a device without a screw: the ribbon map falls back to a third of the run
        return None



def run_study(scene, root: Path, stages=STAGES, quick: bool = False,
              runner: Callable | None = None, log=print, only: tuple[str, ...] | None = None,
              resume: bool = True, noise: bool = True) -> Path:
    """Run every ladder of ``stages``; write ``accuracy_cost.csv`` and the plots; return the CSV path.

    ``runner(stage, scene, rung_root)`` runs one stage (default: :func:`pipeline.stages.run_stage`). CG and FEM
    ladders reuse the upstream outputs of the base run (``root``), which must exist or are produced first. ``only``:
    run only the ladders whose knob contains one of these strings (finished rungs of the others are still read back
    into the CSV). ``resume``: a rung whose folder holds a finished ``rung.json`` with the same overrides is read
    back, not rerun. ``noise``:
    add the period-split noise floor of the base run (:func:`noise_floor`) when the DEM stage is studied. The CSV
    is rewritten after every rung.
    """
    runner = runner or run_stage
    base_data = scene.model_dump(mode="json")
    period = _screw_period(scene)
    study = root / "study"
    study.mkdir(parents=True, exist_ok=True)
    csv_path = study / "accuracy_cost.csv"
    rows: list[dict] = []
    if "dem" in stages and noise:
        try:
            rows += noise_floor(scene, root, study / "noise")
        except Exception as exc:  # no base run, one gathering period, ...: the study runs on without it
            log(f"study: no period-split noise floor: {exc}")
    for lad in ladders(scene, quick):
        if lad.stage not in stages:
            continue
        selected = not only or any(o in lad.knob for o in only)   # others: only finished rungs are read back
        ref_out = None
        for i, rung in enumerate(lad.rungs):
            name = f"{scene.name}__{lad.stage}__{_slug(lad.knob)}__{_slug(rung.label)}"
            try:
                rscene, text = _rung_scene(base_data, rung, name)
            except ValueError as exc:
                log(f"study: rung {rung.label} of {lad.knob!r} is not a valid scene, skipped: {exc}")
                continue
            rroot = study / name
            done = rroot / "rung.json"
            prev = json.loads(done.read_text()) if resume and done.exists() else None
            if prev is not None and prev.get("overrides") != json.loads(json.dumps(rung.overrides)):
                prev = None
            if prev is None and not selected:
                continue
            if prev is None and _is_base(base_data, rung) and _base_done(root, lad.stage):
                prev = _reuse_base(root, rroot, lad.stage, rung)         # the base run is this rung: no rerun
                done.write_text(json.dumps(prev, indent=1, default=float) + "\n")
            if prev is None:
                plan = _plan(lad, rung, root, study)
                if plan is None:
                    log(f"study: rung {rung.label} of {lad.knob!r} skipped: no finished DEM ladder rung with its "
                        f"overrides {rung.overrides} in {study} (run the DEM ladders first)")
                    continue
                chain, sources, (up_wall, up_cpu) = plan
                rroot.mkdir(parents=True, exist_ok=True)
                (rroot / "scene.yaml").write_text(text)
                for up, src in sources.items():           # reuse the upstream outputs (base run or DEM rung)
                    dst = rroot / up
                    if not dst.exists() and src.exists():
                        os.symlink(src.resolve(), dst, target_is_directory=True)
                t0, c0, l0 = time.perf_counter(), _cpu_time(), os.getloadavg()[0]
                status = "ok"
                try:
                    for st in chain:
                        runner(st, rscene, rroot)
                except Exception as exc:  # a failing rung is a result too (e.g. the guard refused the dt)
                    log(f"study: rung {rung.label} of {lad.knob!r} failed: {exc}")
                    status = f"failed: {str(exc).splitlines()[0][:120]}"
                if status != "ok":       # a failed rung costs what it ran, not the pipeline it did not finish
                    up_wall = up_cpu = 0.0
                prev = dict(overrides=rung.overrides, wall_time_s=time.perf_counter() - t0 + up_wall,
                            cpu_time_s=_cpu_time() - c0 + up_cpu, load_avg=0.5 * (l0 + os.getloadavg()[0]),
                            status=status, ran=chain, reused={k: v.parent.name for k, v in sources.items()},
                            upstream_wall_time_s=up_wall, upstream_cpu_time_s=up_cpu)
                done.write_text(json.dumps(prev, indent=1, default=float) + "\n")
            timing = {k: prev[k] for k in ("wall_time_s", "cpu_time_s", "load_avg")}
            diff = scene_diff(rroot / "scene.yaml", text)
            if diff:
                log(f"study: rung {rung.label} of {lad.knob!r} ran with another scene: {diff}")
            if prev["status"] != "ok":
                rows.append(dict(stage=lad.stage, knob=lad.knob, rung=rung.label, preset=rung.preset or "",
                                 **timing, output="", value="", error="", noise_floor="", status=prev["status"],
                                 scene_diff=diff))
                _write_rows(csv_path, rows)
                continue
            outs = extract_outputs(rroot, period)
            missing = [r.label for r in lad.rungs[:i]] if ref_out is None else []
            if ref_out is None:
                ref_out, i = outs, 0
            new = _rung_rows(lad, rung, i, outs, ref_out, timing)
            for r in new:
                r["scene_diff"] = diff
            for r in new if missing else ():       # the finer rungs failed or were not run: say so
                r["status"] = f"reference ({', '.join(missing)} not available)"
            rows += new
            _write_rows(csv_path, mark_noise(rows))
            log(f"study: {lad.stage} {lad.knob} {rung.label}: {timing['wall_time_s']:.1f} s wall, "
                f"{timing['cpu_time_s']:.1f} s CPU, load {timing['load_avg']:.1f}")
    rows = mark_noise(rows)
    _write_rows(csv_path, rows)
    plot_study(csv_path, study, scene)
    return csv_path
