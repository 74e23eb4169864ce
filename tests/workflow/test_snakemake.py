"""The Snakemake workflow: a dry run on a fresh clone builds the whole DAG."""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")


def _env():
    env = dict(os.environ)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    return env


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs git and a git checkout to make a fresh clone")
    d = tmp_path_factory.mktemp("clone") / "rollcomp"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(d)], check=True)
    return d


@pytest.mark.parametrize("scene", ["scenes/tiny.yaml", "scenes/b050h_quick.yaml", "scenes/b050h_paper.yaml"])
def test_dry_run_on_fresh_clone(clone, scene):
    r = subprocess.run([str(SNAKEMAKE), "-n", "-c2", "--config", f"scene={scene}"], cwd=clone, env=_env(),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    out = r.stdout + r.stderr
    for rule in ("dem", "cg", "fem", "figure", "report"):
        assert f"rule {rule}:" in out or f"localrule {rule}:" in out, rule


def test_bad_scene_stops_the_workflow_with_its_message(clone):
    bad = ROOT / "tests" / "data" / "bad_scenes" / "negative_radius.yaml"
    r = subprocess.run([str(SNAKEMAKE), "-n", "-c1", "--config", f"scene={bad}"], cwd=clone, env=_env(),
                       capture_output=True, text=True, timeout=300)
    assert r.returncode != 0 and "particles.radius" in (r.stdout + r.stderr)
