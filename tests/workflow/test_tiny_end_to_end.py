"""The whole workflow on the tiny scene: every output exists, every contract validates, key metrics are physical;
then a changed FEM value reruns exactly the FEM and what depends on it."""
import json
import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from pipeline.contracts.inlet_fields import read_inlet_fields
from pipeline.contracts.nip import read_nip
from pipeline.contracts.particles import read_particles
from pipeline.contracts.throughput import read_throughput
from pipeline.figures import FIGURES

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def _snakemake(workdir: Path, scene: Path, *extra, timeout=900):
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    return subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "--directory", str(workdir), "-c2",
                           "--config", f"scene={scene}", *extra], env=env, capture_output=True, text=True,
                          timeout=timeout)


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    if shutil.which("mpiexec") is None and not SNAKEMAKE.exists():
        pytest.skip("snakemake not installed")
    wd = tmp_path_factory.mktemp("e2e")
    scene = wd / "tiny_copy.yaml"
    shutil.copy(ROOT / "scenes" / "tiny.yaml", scene)
    r = _snakemake(wd, scene)
    assert r.returncode == 0, r.stdout[-4000:] + r.stderr[-4000:]
    return wd, scene, wd / "results" / "tiny"


def test_every_output_exists_and_validates(tiny_run):
    _, _, res = tiny_run
    with read_particles(res / "dem" / "particles.h5") as pf:
        assert len(pf.groups["full"]) > 0 and len(pf.groups["plane"]) > 0
    tp = read_throughput(res / "dem" / "throughput.h5")
    fields = read_inlet_fields(res / "cg" / "inlet_fields.h5")
    nip = read_nip(res / "fem" / "nip.h5")
    for name in FIGURES:
        assert (res / "figures" / f"{name}.png").stat().st_size > 1000, name
    report = (res / "report.md").read_text()
    assert all(f"figures/{n}.png" in report for n in FIGURES) and (res / "report.html").exists()
    for stage in ("dem", "cg", "fem"):
        assert (res / "logs" / f"{stage}.log").exists() and (res / "benchmarks" / f"{stage}.tsv").exists()
    assert np.isfinite(tp["volume_rate"]).all() and fields.mask.any()
    assert np.isfinite(nip.pressure_upper).all()


def test_key_metrics_are_physical(tiny_run):
    _, _, res = tiny_run
    dem = json.loads((res / "dem" / "metrics.json").read_text())
    fem = json.loads((res / "fem" / "metrics.json").read_text())
    cg = json.loads((res / "cg" / "metrics.json").read_text())
    assert dem["status"] == "ok" and dem["bookkeeping_mismatches"] == 0 and dem["lost"] == 0
    assert dem["inserted"] == dem["removed"] + dem["particles_final"]                  # exact mass bookkeeping
    assert all(q > 0 for q in dem["mean_volume_rate_gathering"])                       # the screw conveys
    assert 0 < dem["max_overlap_pp_frac"] < 0.3                                        # below the watch
    assert 0 < dem["mean_vz_inlet_gathering"] < 1.0                                    # m/s, flow towards rolls
    assert 0 < cg["flux_ratio"] < 1.5
    assert math.isfinite(fem["peak_pressure_Pa"]) and 0 < fem["peak_pressure_Pa"] < 1e9   # below ~full density
    assert 0.05 <= fem["ribbon_density_mean"] < 1.0


def _jobs(out: str) -> dict:
    jobs = {}
    for m in re.finditer(r"^\s*(?:local)?rule (\w+):\n(?:.*\n)*?\s*output: (.*)$", out, re.M):
        jobs.setdefault(m.group(1), []).append(m.group(2))
    return jobs


def test_changing_a_fem_value_reruns_only_fem_and_later(tiny_run):
    wd, scene, _ = tiny_run
    data = yaml.safe_load(scene.read_text())
    data["fem"]["roll_friction"] = 0.3
    scene.write_text(yaml.safe_dump(data, sort_keys=False))
    r = _snakemake(wd, scene, "-n", timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    jobs = _jobs(r.stdout + r.stderr)
    assert "fem" in jobs and "report" in jobs
    assert "dem" not in jobs and "cg" not in jobs
    figs = {Path(o.split(",")[0].strip()).stem for o in jobs.get("figure", [])}
    needs_fem = {n for n, f in FIGURES.items() if any(x.startswith("fem/") for x in f.needs)}
    assert figs == needs_fem
