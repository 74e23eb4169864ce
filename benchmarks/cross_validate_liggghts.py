"""Cross-validation of the Numba DEM engine against LIGGGHTS 3.8 on the same scene (issue 9).

    python benchmarks/cross_validate_liggghts.py [scenes/tiny.yaml ...] [--np 1] [--out results/xval]

For each scene: the DEM stage on both engines (same geometry, materials, particles and schedule), then the CG stage
on both outputs, and a table of
- steady throughput per plane (mean over the gathering window) and the relative difference (target 5 %);
- the CG inlet v_z field difference, L2 over the grid and phase snapshots, relative to the range of the Numba
  field (target 10 %);
- the dominant period and the amplitude of the mean v_x at z1 (from profiles.h5);
- the wall time per particle-step of each engine and their ratio.
Prints Markdown (for docs/performance.md) and writes <out>/<scene>/cross_validation.json.
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

import h5py
import numpy as np

from coarse_grain import stage as cg_stage
from dem import stage as dem_stage
from pipeline.contracts.inlet_fields import read_inlet_fields
from pipeline.contracts.throughput import read_throughput
from pipeline.scene import load_scene


def _gathering_mean(tp: dict) -> np.ndarray:
    rate = tp["volume_rate"]
    if "phase" in tp and np.any(tp["phase"] == 3):
        return rate[tp["phase"] == 3].mean(axis=0)
    return rate[len(rate) // 2:].mean(axis=0)


def _profiles(path: Path) -> dict:
    with h5py.File(path, "r") as f:
        z = f["planes/z"][()]
        v = f["planes/velocity"][()]
        period = f["planes/period"][()]
    k = int(np.argmin(np.abs(z - z[1]))) if len(z) > 1 else 0
    vx = v[:, k, 0]
    return {"z": float(z[k]), "period": float(period[k]), "vx_amplitude": float((vx.max() - vx.min()) / 2),
            "vx_mean": float(vx.mean())}


def run_engine(scene, engine: str, root: Path, np_ranks: int) -> dict:
    dem_dir, cg_dir = root / engine / "dem", root / engine / "cg"
    for d in (dem_dir, cg_dir):
        if d.exists():
            shutil.rmtree(d)
        d.mkdir(parents=True)
    t0 = time.perf_counter()
    m = dem_stage.run(scene, dem_dir, engine=engine, np=np_ranks if engine == "liggghts" else None)
    wall = time.perf_counter() - t0
    cg_stage.run(scene, cg_dir, dem_dir=dem_dir)
    rate = m.get("particle_steps_per_s") or float("nan")  # both engines report it over their own run loop
    return {"metrics": m, "wall_s": wall,
            "us_per_particle_step": 1e6 / rate if rate == rate and rate > 0 else float("nan"),
            "throughput": _gathering_mean(read_throughput(dem_dir / "throughput.h5")),
            "plane_z": read_throughput(dem_dir / "throughput.h5")["plane_z"],
            "inlet": read_inlet_fields(cg_dir / "inlet_fields.h5"),
            "profiles": _profiles(cg_dir / "profiles.h5")}


def compare(a: dict, b: dict) -> dict:
    """Numba (a) against LIGGGHTS (b)."""
    tp_rel = (a["throughput"] - b["throughput"]) / b["throughput"]
    va, vb = a["inlet"].velocity[..., 2], b["inlet"].velocity[..., 2]
    mask = a["inlet"].mask & b["inlet"].mask
    if va.shape != vb.shape:  # different phase-bin counts: compare the time means
        va, vb, mask = va.mean(0), vb.mean(0), mask.all(0)
    rng = float(va[mask].max() - va[mask].min()) if mask.any() else float("nan")
    l2 = float(np.sqrt(np.mean((va[mask] - vb[mask]) ** 2))) if mask.any() else float("nan")
    return {"plane_z": a["plane_z"].tolist(), "throughput_numba": a["throughput"].tolist(),
            "throughput_liggghts": b["throughput"].tolist(), "throughput_rel_diff": tp_rel.tolist(),
            "inlet_vz_l2": l2, "inlet_vz_range": rng, "inlet_vz_l2_over_range": l2 / rng if rng else float("nan"),
            "vx_period_numba": a["profiles"]["period"], "vx_period_liggghts": b["profiles"]["period"],
            "vx_amplitude_numba": a["profiles"]["vx_amplitude"],
            "vx_amplitude_liggghts": b["profiles"]["vx_amplitude"],
            "us_per_particle_step_numba": a["us_per_particle_step"],
            "us_per_particle_step_liggghts": b["us_per_particle_step"],
            "time_ratio_liggghts_over_numba": b["us_per_particle_step"] / a["us_per_particle_step"]}


def markdown(name: str, c: dict) -> str:
    lines = [f"### {name}", "", "| plane z [m] | Numba V̇ [m³/s] | LIGGGHTS V̇ [m³/s] | difference |", "|---|---|---|---|"]
    for z, x, y, d in zip(c["plane_z"], c["throughput_numba"], c["throughput_liggghts"], c["throughput_rel_diff"]):
        lines.append(f"| {z:.4f} | {x:.4g} | {y:.4g} | {100 * d:+.1f} % |")
    lines += ["", f"- inlet v_z field: L2 difference {c['inlet_vz_l2']:.3g} m/s = "
                  f"{100 * c['inlet_vz_l2_over_range']:.1f} % of its range ({c['inlet_vz_range']:.3g} m/s)",
              f"- v_x at z1: period {c['vx_period_numba']:.3g} s (Numba) vs {c['vx_period_liggghts']:.3g} s "
              f"(LIGGGHTS); amplitude {c['vx_amplitude_numba']:.3g} vs {c['vx_amplitude_liggghts']:.3g} m/s",
              f"- wall time per particle-step: {c['us_per_particle_step_numba']:.3g} µs (Numba) vs "
              f"{c['us_per_particle_step_liggghts']:.3g} µs (LIGGGHTS), ratio "
              f"{c['time_ratio_liggghts_over_numba']:.2f}", ""]
    return "\n".join(lines)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("scenes", nargs="*", default=["scenes/tiny.yaml"])
    ap.add_argument("--np", type=int, default=1, help="MPI ranks of LIGGGHTS")
    ap.add_argument("--out", default="results/xval")
    args = ap.parse_args(argv)
    if shutil.which("liggghts") is None:
        print("liggghts is not on PATH (apt-get install liggghts); nothing to compare", file=sys.stderr)
        return 2
    for path in args.scenes:
        scene = load_scene(path)
        root = Path(args.out) / scene.name
        a = run_engine(scene, "numba", root, args.np)
        b = run_engine(scene, "liggghts", root, args.np)
        c = compare(a, b)
        (root / "cross_validation.json").write_text(json.dumps(c, indent=1))
        print(markdown(scene.name, c))
    return 0


if __name__ == "__main__":
    sys.exit(main())
