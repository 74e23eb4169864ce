"""A failing rule shows its cause on the terminal (the last lines of its log), not only "Error in rule";
a rule that succeeds keeps its output in the log. Uses the workflow's own ``logged`` wrapper."""
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).with_name("snakemake")

SNAKEFILE = """
include: {logged!r}

rule all:
    input: "ok.txt"

rule ok:
    output: "ok.txt"
    log: "logs/ok.log"
    shell: logged("echo quiet-on-success; touch {{output}}")

rule boom:
    output: "never.txt"
    log: "logs/boom.log"
    shell: logged("echo first line; echo 'rollcomp dem: error: dem.dt = 1: the cause' >&2; exit 3")
"""


def _snakemake(d, *args):
    (d / "Snakefile").write_text(SNAKEFILE.format(logged=str(ROOT / "workflow" / "rules" / "logged.smk")))
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    return subprocess.run([str(SNAKEMAKE), "-c1", *args], cwd=d, env=env, capture_output=True, text=True,
                          timeout=120)


def test_failing_rule_prints_the_tail_of_its_log(tmp_path):
    r = _snakemake(tmp_path, "never.txt")
    assert r.returncode != 0
    err = r.stderr
    i = err.index("--- the last lines of logs/boom.log (exit status 3):")
    assert "rollcomp dem: error: dem.dt = 1: the cause" in err[i:]
    assert "first line" in (tmp_path / "logs" / "boom.log").read_text()


def test_succeeding_rule_keeps_its_output_in_the_log(tmp_path):
    r = _snakemake(tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    assert "quiet-on-success" not in r.stdout + r.stderr
    assert (tmp_path / "logs" / "ok.log").read_text().strip() == "quiet-on-success"
