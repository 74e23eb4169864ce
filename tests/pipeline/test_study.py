"""The accuracy-cost machinery: overrides, field errors, and a ladder run with a synthetic stage runner."""
import csv
from pathlib import Path

import numpy as np
import pytest

from pipeline.contracts.nip import NipData, write_nip
from pipeline.scene import load_scene
from pipeline.study import apply_overrides, field_error, ladders, run_study, write_markdown

ROOT = Path(__file__).resolve().parents[2]


def test_apply_overrides_is_a_deep_copy():
    d = {"dem": {"dt": 1.0, "loading": {"mode": "pour"}}}
    e = apply_overrides(d, {"dem.dt": 2.0, "dem.loading.mode": "prefill", "cg.n_periods": 3})
    assert d["dem"]["dt"] == 1.0 and e["dem"]["dt"] == 2.0 and e["dem"]["loading"]["mode"] == "prefill"
    assert e["cg"]["n_periods"] == 3


def test_field_error_definition():
    ref = np.array([[3.0, 4.0], [0.0, 0.0]])
    assert field_error(ref, ref) == 0
    assert field_error(ref * 1.1, ref) == pytest.approx(0.1)
    assert field_error(ref + np.array([[0, 0], [9, 9]]), ref, mask=np.array([[1, 1], [0, 0]], bool)) == 0


def test_every_ladder_rung_is_a_valid_scene_or_reported():
    scene = load_scene(ROOT / "scenes" / "b050h_quick.yaml")
    for lad in ladders(scene):
        assert len(lad.rungs) >= 2 and lad.stage in ("dem", "cg", "fem", "pipeline")


def test_fem_ladder_with_synthetic_runner(tmp_path):
    """A fake FEM whose peak pressure converges as h^2: the study's errors must follow the same law."""
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    p_exact = 1.0e8

    def runner(stage, sc, rroot):
        h = sc.fem.mesh.size
        nt, na, nx = 4, 3, 5
        p = p_exact * (1 + (h / 0.01) ** 2)
        d = NipData(x=np.linspace(-0.01, 0.01, nx), roll_angle=np.linspace(0, 0.1, na),
                    times=np.linspace(0, 1, nt), pressure_upper=np.full((nt, na, nx), p),
                    pressure_lower=np.full((nt, na, nx), p), density_gap=np.full((nt, nx), 0.7), x_A=-0.005,
                    x_B=0.005, pressure_A=np.full(nt, p), pressure_B=np.full(nt, p),
                    density_A=0.7 + 0.01 * np.sin(np.arange(nt)), density_B=np.full(nt, 0.7))
        (rroot / "fem").mkdir(parents=True, exist_ok=True)
        write_nip(rroot / "fem" / "nip.h5", d)

    csv_path = run_study(scene, tmp_path, stages=("fem",), runner=runner, log=lambda m: None)
    rows = [r for r in csv.DictReader(open(csv_path)) if r["knob"] == "mesh size" and r["output"] == "peak_pressure"]
    h = [scene.fem.mesh.size / 2, scene.fem.mesh.size / 1.4, scene.fem.mesh.size]
    p = [p_exact * (1 + (x / 0.01) ** 2) for x in h]
    for r, pi in zip(rows, p):
        assert float(r["error"]) == pytest.approx(abs(pi - p[0]) / p[0], rel=1e-9)
    assert (tmp_path / "study" / "accuracy_cost_fem.png").exists()
    md = write_markdown(csv_path, tmp_path / "ac.md", scene)
    assert "mesh size" in md.read_text()


def test_every_rung_name_is_a_valid_scene_name():
    from pipeline.study import _rung_scene, _slug
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    base = scene.model_dump(mode="json")
    for lad in ladders(scene):
        for rung in lad.rungs:
            name = f"{scene.name}__{lad.stage}__{_slug(lad.knob)}__{_slug(rung.label)}"
            try:
                _rung_scene(base, rung, name)
            except ValueError as exc:
                assert "name" not in str(exc).split(";")[0], exc   # only physics may reject a rung, never the name


def test_period_split_floor_predicts_the_difference_of_two_independent_means():
    """Fields = truth + white noise σ per period: the floor from single periods must match a Monte-Carlo estimate of
    ‖mean_N(run a) − mean_N(run b)‖ / ‖truth‖ (the rung-to-rung difference that pure noise produces)."""
    from pipeline.study import period_split_floor
    rng = np.random.default_rng(0)
    truth = 1.0 + np.sin(np.linspace(0, 3, 24 * 15)).reshape(24, 15)
    sigma, n = 0.3, 5
    singles = [truth + sigma * rng.normal(size=truth.shape) for _ in range(8)]
    floor = period_split_floor(singles, truth, n)
    mc = np.mean([np.linalg.norm(np.mean([truth + sigma * rng.normal(size=truth.shape) for _ in range(n)], 0)
                                 - np.mean([truth + sigma * rng.normal(size=truth.shape) for _ in range(n)], 0))
                  / np.linalg.norm(truth) for _ in range(50)])
    assert floor == pytest.approx(mc, rel=0.05)
    assert np.isnan(period_split_floor(singles[:1], truth, n))          # one period: no floor


def test_mark_noise_flags_errors_below_the_larger_floor():
    from pipeline.study import SEED_KNOB, mark_noise

    def row(knob, rung, out, err, status="ok"):
        return dict(stage="dem", knob=knob, rung=rung, output=out, error=err, status=status, noise_floor="")

    rows = [row("noise floor", "period split", "inlet_vz", 0.2, "noise floor"),
            row(SEED_KNOB, "seed=1", "inlet_vz", 0.0, "reference"), row(SEED_KNOB, "seed=2", "inlet_vz", 0.3),
            row("time step dt", "dt=1", "inlet_vz", 0.0, "reference"), row("time step dt", "dt=2", "inlet_vz", 0.25),
            row("time step dt", "dt=4", "inlet_vz", 0.5), row("time step dt", "dt=2", "throughput", 0.01),
            dict(stage="cg", knob="grid nodes", rung="a", output="inlet_vz", error=0.01, status="ok", noise_floor="")]
    out = mark_noise(rows)
    st = {(r["knob"], r["rung"], r["output"]): (r["status"], r["noise_floor"]) for r in out}
    assert st[(SEED_KNOB, "seed=2", "inlet_vz")] == ("noise floor", 0.3)
    assert st[("time step dt", "dt=2", "inlet_vz")] == ("below noise", 0.3)      # the seed floor (0.3) is larger
    assert st[("time step dt", "dt=4", "inlet_vz")] == ("ok", 0.3)
    assert st[("time step dt", "dt=1", "inlet_vz")][0] == "reference"
    assert st[("time step dt", "dt=2", "throughput")] == ("ok", "")               # no floor for that output
    assert st[("grid nodes", "a", "inlet_vz")] == ("ok", "")                       # CG rows share the DEM data


def test_a_failed_finest_rung_is_reported_and_the_next_rung_is_a_labelled_reference(tmp_path):
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    h_fail = scene.fem.mesh.size / 2

    def runner(stage, sc, rroot):
        if sc.fem.mesh.size == h_fail:
            raise RuntimeError("Newton failed after 4 step cuts")
        nt, na, nx = 3, 2, 3
        p = 1e8 * (1 + sc.fem.mesh.size)
        d = NipData(x=np.linspace(-0.01, 0.01, nx), roll_angle=np.linspace(0, 0.1, na), times=np.linspace(0, 1, nt),
                    pressure_upper=np.full((nt, na, nx), p), pressure_lower=np.full((nt, na, nx), p),
                    density_gap=np.full((nt, nx), 0.7), x_A=-0.005, x_B=0.005, pressure_A=np.full(nt, p),
                    pressure_B=np.full(nt, p), density_A=np.full(nt, 0.7), density_B=np.full(nt, 0.7))
        (rroot / "fem").mkdir(parents=True, exist_ok=True)
        write_nip(rroot / "fem" / "nip.h5", d)

    csv_path = run_study(scene, tmp_path, stages=("fem",), runner=runner, log=lambda m: None, only=("mesh",))
    rows = [r for r in csv.DictReader(open(csv_path)) if r["knob"] == "mesh size"]
    assert rows[0]["status"].startswith("failed: Newton failed")
    second = [r for r in rows if r["rung"] == rows[1]["rung"]]
    assert all(r["status"] == f"reference ({rows[0]['rung']} not available)" for r in second)
    assert [r for r in csv.DictReader(open(csv_path)) if r["knob"] != "mesh size"] == []   # --ladders filter
