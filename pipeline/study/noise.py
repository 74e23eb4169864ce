"""Noise floor of the DEM outputs: a DEM rung-to-rung difference below it says nothing about the knob.

- *period split*: the base run's N_g gathering periods averaged one at a time (``inlet_vz``: the phase-resolved
  field; ``inlet_vz_mean``: its time mean over the phases, the steady part). For independent periods with
  scatter σ, two N-period means differ by √2 σ/√N, and two single periods by √2 σ, so the floor of an N-period
  comparison is  floor = mean_{i<j} ‖f_i − f_j‖ / (√N ‖f_ref‖)  (fields, N = cg.n_periods), and
  floor = √2 s(q_k) / (√N_g |q̄|) for the throughput (s the sample standard deviation of the per-period means);
  with N_g = 2 this rests on one pair and is itself uncertain by a factor of order 2;
- *seed*: the base scene rerun with another seed (another packing, the same physics): the ladder
  "realisation (seed)", whose error is the floor of an independent realisation, transient included.

DEM rows whose error is below the larger available floor of their output get the status ``below noise``.
"""
from __future__ import annotations

import math
import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from ..contracts.inlet_fields import read_inlet_fields
from ..contracts.throughput import read_throughput
from .errors import extract_outputs
from .ladders import DEM_THROUGH_FEM_KNOB, SEED_KNOB
from .timing import _cpu_time

__all__ = ["noise_floor", "period_split_floor", "mark_noise"]

def _per_period_throughput(tp_path: Path, period: float) -> np.ndarray:
    """Mean throughput (planes z0..z3, as :func:`extract_outputs`) of each gathering period (m³/s)."""
    d = read_throughput(tp_path)
    if "phase" not in d or not np.any(d["phase"] == 3):
        raise ValueError(f"{tp_path}: no gathering phase labelled")
    t = d["times"][d["phase"] == 3]
    rate = d["volume_rate"][d["phase"] == 3][:, : min(4, d["volume_rate"].shape[1])].mean(1)
    k = np.floor((t - t[0]) / period + 1e-9).astype(int)
    n = int(round((t[-1] - t[0]) / period)) or 1
    return np.array([rate[k == j].mean() for j in range(n) if np.any(k == j)])



def period_split_floor(singles: list, ref, n: int, mask=None) -> float:
    """mean_{i<j} ‖f_i − f_j‖₂ / (√n ‖f_ref‖₂): the expected relative L2 difference of two independent n-period
    means, from single-period fields ``singles`` (at least 2) with independent scatter."""
    f = [np.asarray(a, float) for a in singles]
    g = np.asarray(ref, float)
    m = np.ones(g.shape, bool) if mask is None else np.asarray(mask, bool)
    den = float(np.sqrt(np.sum(g[m] ** 2)))
    pairs = [(i, j) for i in range(len(f)) for j in range(i + 1, len(f))]
    if not pairs or den == 0:
        return float("nan")
    return float(np.mean([np.sqrt(np.sum((f[i][m] - f[j][m]) ** 2)) for i, j in pairs]) / (math.sqrt(n) * den))



def noise_floor(scene, root: Path, workdir: Path) -> list[dict]:
    """Period-split noise floor of the DEM outputs of the base run in ``root`` (see the module docstring).

    The CG stage is rerun on each single gathering period (its ``t_start``, ``n_periods = 1``) into ``workdir``.
    Returns CSV rows (knob ``noise floor``, status ``noise floor``)."""
    from coarse_grain.settings import settings_from_scene  # coarse_grain compiles numba kernels on import
    from coarse_grain.stage import run_files  # coarse_grain

    dem = root / "dem"
    n_g = int(scene.dem.gathering_periods)
    if n_g < 2:
        raise ValueError(f"dem.gathering_periods = {n_g}: the period split needs at least 2 periods")
    base = settings_from_scene(scene)
    T = base.period
    d = read_throughput(dem / "throughput.h5")
    tg = d["times"][d["phase"] == 3]
    dtt = float(np.median(np.diff(d["times"])))
    t0 = float(tg[0] - dtt * (1 + 1e-6))
    c0, w0, l0 = _cpu_time(), time.perf_counter(), os.getloadavg()[0]
    fields = []
    for k in range(n_g):
        out = workdir / f"period_{k}"
        run_files(replace(base, n_periods=1, t_start=t0 + k * T), out, dem / "particles.h5", dem / "throughput.h5")
        fields.append(read_inlet_fields(out / "inlet_fields.h5"))
    timing = dict(wall_time_s=time.perf_counter() - w0, cpu_time_s=_cpu_time() - c0,
                  load_avg=0.5 * (l0 + os.getloadavg()[0]))
    ref = read_inlet_fields(root / "cg" / "inlet_fields.h5")
    n_cg = int(scene.cg.n_periods)
    mask = ref.mask.copy()
    for f in fields:
        mask &= f.mask
    floor_vz = period_split_floor([f.velocity[..., 2] for f in fields], ref.velocity[..., 2], n_cg, mask)
    mask_m = mask.all(0)
    floor_vzm = period_split_floor([f.velocity[..., 2].mean(0) for f in fields], ref.velocity[..., 2].mean(0), n_cg,
                                   mask_m)
    amp = []
    for f in fields:
        vx = np.array([np.mean(f.velocity[k, ..., 0][f.mask[k]]) if f.mask[k].any() else 0.0
                       for k in range(len(f.phase_times))])
        amp.append((vx.max() - vx.min()) / 2)
    ref_amp = extract_outputs(root).get("vx_amplitude", float("nan"))
    floor_amp = float(math.sqrt(2) * np.std(amp, ddof=1) / math.sqrt(n_cg) / abs(ref_amp))
    q = _per_period_throughput(dem / "throughput.h5", T)
    floor_q = float(math.sqrt(2) * np.std(q, ddof=1) / math.sqrt(len(q)) / abs(np.mean(q))) if len(q) > 1 \
        else float("nan")
    label = f"period split (N_g={n_g})"
    return [dict(stage="dem", knob="noise floor", rung=label, preset="", **timing, output=o, value=v, error=v,
                 noise_floor=v, status="noise floor")
            for o, v in (("throughput", floor_q), ("inlet_vz", floor_vz), ("inlet_vz_mean", floor_vzm),
                         ("vx_amplitude", floor_amp))]



def _is_floor_row(r: dict) -> bool:
    """A row that measures noise: the period split, the DEM seed rung, the seed rung carried through the FEM."""
    if r["status"].startswith("reference") or r["error"] in ("", None):
        return False
    return (r["stage"] == "dem" and r["knob"] in ("noise floor", SEED_KNOB)) or \
        (r["stage"] == "pipeline" and r["knob"] == DEM_THROUGH_FEM_KNOB and r["rung"].startswith("seed="))



def mark_noise(rows: list[dict]) -> list[dict]:
    """Set ``noise_floor`` on every DEM and pipeline rung row (the largest floor of its stage and output: period
    split, seed rung) and the status ``below noise`` where its error is below that floor."""
    floors: dict[tuple[str, str], float] = {}
    for r in rows:
        if _is_floor_row(r) and math.isfinite(float(r["error"])):
            key = (r["stage"], r["output"])
            floors[key] = max(floors.get(key, 0.0), float(r["error"]))
    out = []
    for r in rows:
        r = dict(r)
        key = (r["stage"], r["output"])
        if r["stage"] in ("dem", "pipeline") and r["knob"] != "noise floor" and key in floors:
            r["noise_floor"] = floors[key]
            if _is_floor_row(r):
                r["status"] = "noise floor"
            elif r["status"] in ("ok", "below noise") and r["error"] not in ("", None):
                r["status"] = "below noise" if float(r["error"]) < floors[key] else "ok"
        out.append(r)
    return out
