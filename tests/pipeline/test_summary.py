"""`rollcomp --version` and the end-of-run summary (pipeline.summary) read from the stages' metrics.json."""
import json
from importlib.metadata import version

from pipeline import cli
from pipeline.summary import run_summary


def test_version(capsys):
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"rollcomp {version('rollcomp')}"


def test_summary_has_the_key_numbers_and_the_report(tmp_path):
    for stage, m in {"dem": {"status": "ok", "wall_time_s": 120.4, "steady_reached": False, "particles_final": 812,
                             "continuity_rel_spread_z0_z3": 0.031},
                     "fem": {"wall_time_s": 65.2, "wall_time_march_s": 42.0, "peak_pressure_Pa": 2.5e7,
                             "ribbon_density_mean": 0.6531, "mass_balance_rel_error": 0.004}}.items():
        (tmp_path / stage).mkdir()
        (tmp_path / stage / "metrics.json").write_text(json.dumps(m))
    text = run_summary("tiny", tmp_path, tmp_path / "report.md", figures_made=9, not_built=["cg (no DEM output)"])
    lines = text.splitlines()
    assert lines[1] == "  dem  120 s, steady state False, particles 812, throughput spread z0..z3 3.1%"
    assert lines[2] == "  fem  65 s, peak pressure 25 MPa, ribbon density 0.653, mass balance 0.4%"
    assert f"report:  {tmp_path / 'report.md'} (and {tmp_path / 'report.html'})" in text
    assert "figures: 9" in text and "not built yet: cg (no DEM output)" in text
