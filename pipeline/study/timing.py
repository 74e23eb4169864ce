"""What a run costs: CPU seconds, wall seconds and the load average, of a rung or of the base run's stages."""
from __future__ import annotations

import csv
import json
import os
import resource
import time
from pathlib import Path
from typing import Callable

__all__ = ["base_stage_timing", "run_base_stage"]

def _cpu_time() -> float:
    """CPU seconds of this process and its finished children (user + system)."""
    me, ch = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime



def base_stage_timing(root: Path, stage: str) -> dict:
    """wall_time_s, cpu_time_s, load_avg of one stage of the base run in ``root``: from ``study/base_timing.json``
    (written when the study ran it), else Snakemake's ``benchmarks/<stage>.tsv`` (s, cpu_time, mean_load), else the
    stage's metrics.json wall time (CPU and load unknown: NaN)."""
    nan = float("nan")
    bt = root / "study" / "base_timing.json"
    rec = json.loads(bt.read_text()).get(stage) if bt.exists() else None
    if rec:
        return dict(wall_time_s=float(rec.get("wall_time_s", nan)), cpu_time_s=float(rec.get("cpu_time_s", nan)),
                    load_avg=float(rec.get("load_avg", nan)))
    tsv = root / "benchmarks" / f"{stage}.tsv"
    if tsv.exists():
        rows = list(csv.DictReader(open(tsv), delimiter="\t"))
        if rows:
            return dict(wall_time_s=float(rows[-1]["s"]), cpu_time_s=float(rows[-1].get("cpu_time", nan)),
                        load_avg=nan)
    met = root / stage / "metrics.json"
    wall = float(json.loads(met.read_text()).get("wall_time_s", nan)) if met.exists() else nan
    return dict(wall_time_s=wall, cpu_time_s=nan, load_avg=nan)



def _timing_of(root: Path, stages) -> tuple[float, float]:
    """(wall, CPU) seconds of the given stages of the base run in ``root``, or of a rung folder ``root`` (its
    ``rung.json`` covers its whole chain; ``stages`` ignored)."""
    if (root / "rung.json").exists():
        rec = json.loads((root / "rung.json").read_text())
        return float(rec["wall_time_s"]), float(rec["cpu_time_s"])
    t = [base_stage_timing(root, st) for st in stages]
    return sum(x["wall_time_s"] for x in t), sum(x["cpu_time_s"] for x in t)



def run_base_stage(stage: str, scene, root: Path, runner: Callable) -> None:
    """Run one stage of the base scene and record its CPU time and load in ``root/study/base_timing.json``."""
    t0, c0, l0 = time.perf_counter(), _cpu_time(), os.getloadavg()[0]
    runner(stage, scene, root)
    bt = root / "study" / "base_timing.json"
    bt.parent.mkdir(parents=True, exist_ok=True)
    rec = json.loads(bt.read_text()) if bt.exists() else {}
    rec[stage] = dict(wall_time_s=time.perf_counter() - t0, cpu_time_s=_cpu_time() - c0,
                      load_avg=0.5 * (l0 + os.getloadavg()[0]))
    bt.write_text(json.dumps(rec, indent=1) + "\n")
