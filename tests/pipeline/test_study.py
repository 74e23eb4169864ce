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


def test_simulated_periods_ladder_reaches_the_standard_presets_fem_and_the_periodic_state():
    """The transient ladder's reference marches from 8 n periods on to the periodic state (at most 16 n), then 8 n,
    the standard preset's 4 n (the end-to-end standard rung), 2 n and n; the quick ladders keep 2 n and n."""
    scene = load_scene(ROOT / "scenes" / "b050h_quick.yaml")
    n = scene.fem.n_periods

    def rungs(quick):
        lad = next(lad for lad in ladders(scene, quick) if lad.knob == "simulated periods")
        return [(r.overrides["fem.n_periods"], r.overrides.get("fem.max_periods")) for r in lad.rungs]

    standard = next(lad for lad in ladders(scene) if lad.stage == "pipeline" and lad.rungs[-2].label == "standard")
    assert rungs(False) == [(8 * n, 16 * n), (8 * n, None), (4 * n, None), (2 * n, None), (n, None)]
    assert (standard.rungs[-2].overrides["fem.n_periods"], None) in rungs(False)
    assert rungs(True) == [(2 * n, None), (n, None)]
    from pipeline.scene import parse_scene
    data = scene.model_dump(mode="json")
    for lad in ladders(scene):       # every rung is a valid scene (max_periods >= n_periods)
        for r in lad.rungs:
            parse_scene(apply_overrides(data, r.overrides), "<rung>", "")


def test_youngs_modulus_ladder_climbs_by_decades_to_the_thesis_value():
    """Full ladder: the scene's Y and every decade above it up to Table 3.2's 1e10 Pa (the reference), dt at the
    base dt's fraction of the guard; quick: 10 Y and Y."""
    from pipeline.study import guard_limit
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    Y0 = scene.particles.youngs_modulus

    def ys(quick):
        lad = next(lad for lad in ladders(scene, quick) if lad.knob.startswith("Young"))
        return lad, [r.overrides["particles.youngs_modulus"] for r in lad.rungs]

    lad, full = ys(False)
    assert full[0] == pytest.approx(1e10) and full[-1] == Y0
    assert np.allclose(np.diff(np.log10(full)), -1.0)
    for r, Y in zip(lad.rungs, full):
        frac = r.overrides["dem.dt"] / guard_limit(scene, Y)
        assert frac == pytest.approx(scene.dem.dt / guard_limit(scene), rel=5e-3)   # 3 significant digits
    assert ys(True)[1] == [10 * Y0, Y0]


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
    from pipeline.study.run import _rung_scene, _slug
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


def test_ribbon_map_error_aligns_the_screw_phase_and_the_x_nodes():
    """Two runs of different length and x resolution of the same periodic map ρ(x, t) = a + b sin(2πt/T) x: error 0;
    a map shifted by a quarter period has the analytic L2 error."""
    from pipeline.study import ribbon_map_error
    T, a, b = 1.25, 0.5, 0.2

    def rib(n_periods, nx, steps, lag=0.0):
        x = np.linspace(-0.02, 0.02, nx)
        t = np.arange(1, int(n_periods * steps) + 1) * T / steps
        return x, t, a + b * np.sin(2 * np.pi * (t - lag) / T)[:, None] * (x[None, :] / 0.02)

    ref = rib(12, 21, 48)
    assert ribbon_map_error(rib(3, 41, 96), ref, T) == pytest.approx(0.0, abs=2e-3)   # linear interpolation only
    assert ribbon_map_error(ref, ref, T) == 0.0
    # lag T/4: Δρ = b (x/x_max)(sin φ − cos φ) → ‖Δ‖² = b² Σx̂² · 1 ; ‖ρ‖² = Σ(a² + b² x̂²/2)
    x, t, d = ref
    xh = x / 0.02
    want = np.sqrt(b ** 2 * np.mean(xh ** 2) / (a ** 2 + b ** 2 * np.mean(xh ** 2) / 2))
    assert ribbon_map_error(rib(3, 21, 48, lag=T / 4), ref, T) == pytest.approx(want, rel=1e-6)


def test_pipeline_rungs_reuse_the_dem_ladder_runs_and_never_run_the_dem(tmp_path):
    """The end-to-end ladder links a finished DEM ladder rung's output, runs only the FEM, adds the reused runs'
    times; a rung without its DEM run is skipped; the seed rung is the floor of the end-to-end outputs."""
    import json
    from pipeline.study import DEM_THROUGH_FEM_KNOB, PRESET_KNOB
    from pipeline.study.run import _first_stage

    assert _first_stage({"fem.mesh.size": 1}) == "fem" and _first_stage({"cg.n_periods": 1}) == "cg"
    assert _first_stage({"seed": 3, "fem.n_periods": 2}) == "dem"
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    study = tmp_path / "study"
    for st in ("dem", "cg"):
        (tmp_path / st).mkdir(parents=True)
        (tmp_path / st / "metrics.json").write_text("{}")
    study.mkdir()
    (study / "base_timing.json").write_text(json.dumps({"dem": {"wall_time_s": 10, "cpu_time_s": 8, "load_avg": 1},
                                                        "cg": {"wall_time_s": 1, "cpu_time_s": 1, "load_avg": 1}}))
    seed_dir = study / f"{scene.name}__dem__realisation__seed__seed_{scene.seed + 1}"   # a finished DEM rung
    for st in ("dem", "cg"):
        (seed_dir / st).mkdir(parents=True)
        (seed_dir / st / "metrics.json").write_text("{}")
    (seed_dir / "rung.json").write_text(json.dumps({"overrides": {"seed": scene.seed + 1}, "wall_time_s": 30,
                                                    "cpu_time_s": 20, "load_avg": 1, "status": "ok"}))
    ran = []

    def runner(stage, sc, rroot):
        ran.append((stage, sc.seed, sc.fem.mesh.size))
        assert stage == "fem"
        nt, nx = 48, 5
        t = np.arange(1, nt + 1) * 1.25 / 16
        dens = 0.5 + 0.1 * (sc.seed - scene.seed) + 0.01 * sc.fem.mesh.size / scene.fem.mesh.size * np.ones((nt, nx))
        p = np.full((nt, 2, nx), 1e7)
        d = NipData(x=np.linspace(-0.01, 0.01, nx), roll_angle=np.linspace(0, 0.1, 2), times=t, pressure_upper=p,
                    pressure_lower=p, density_gap=dens, x_A=-0.005, x_B=0.005, pressure_A=p[:, 0, 0],
                    pressure_B=p[:, 0, 0], density_A=dens[:, 0], density_B=dens[:, -1])
        (rroot / "fem").mkdir(parents=True, exist_ok=True)
        write_nip(rroot / "fem" / "nip.h5", d)

    csv_path = run_study(scene, tmp_path, stages=("pipeline",), runner=runner, log=lambda m: None)
    rows = list(csv.DictReader(open(csv_path)))
    seed_rows = {r["output"]: r for r in rows if r["knob"] == DEM_THROUGH_FEM_KNOB and r["rung"].startswith("seed")}
    assert seed_rows["ribbon_map"]["status"] == "noise floor"
    assert float(seed_rows["density_mean"]["error"]) == pytest.approx(0.1 / 0.51, rel=1e-6)
    assert float(seed_rows["ribbon_map"]["cpu_time_s"]) >= 20                 # the reused DEM rung's time included
    assert {r["rung"] for r in rows if r["knob"] == DEM_THROUGH_FEM_KNOB} == {"scene", f"seed={scene.seed + 1}"}
    assert all(st == "fem" for st, *_ in ran)                                  # the DEM never ran
    pre = {r["rung"]: r for r in rows if r["knob"] == PRESET_KNOB and r["output"] == "density_mean"}
    assert pre["reference"]["status"] == "reference" and float(pre["quick"]["cpu_time_s"]) >= 9   # base DEM + CG
    assert (study / "accuracy_cost_pipeline.png").exists()


def test_splice_docs_keeps_the_hand_written_text_and_is_idempotent(tmp_path):
    from pipeline.study import splice_docs
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    csv_path = tmp_path / "ac.csv"
    with open(csv_path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=["stage", "knob", "rung", "preset", "wall_time_s", "cpu_time_s", "load_avg",
                                           "output", "value", "error", "noise_floor", "status"])
        w.writeheader()
        for h, e in ((2, 0.0), (4, 0.2)):
            w.writerow(dict(stage="fem", knob="mesh size", rung=f"h={h}", preset="", wall_time_s=10 / h,
                            cpu_time_s=8 / h, load_avg=1, output="peak_pressure", value=1e7, error=e, noise_floor="",
                            status="reference" if e == 0 else "ok"))
    doc = tmp_path / "docs" / "ac.md"
    doc.parent.mkdir()
    doc.write_text("# Title\n\nHand-written reading.\n")
    splice_docs(csv_path, doc, scene)
    once = doc.read_text()
    assert once.startswith("# Title\n\nHand-written reading.\n") and "| fem | mesh size | h=4 |" in once
    assert (tmp_path / "docs" / "img" / "accuracy_cost_tiny.csv").exists()
    assert (tmp_path / "docs" / "img" / "accuracy_cost_tiny_fem.png").exists()
    doc.write_text(once + "\nAfter the table, hand-written.\n")
    splice_docs(csv_path, doc, scene)
    twice = doc.read_text()
    assert twice == once + "\nAfter the table, hand-written.\n"       # replaced in place, nothing duplicated


def test_scene_diff_names_the_keys_a_rung_ran_with(tmp_path):
    from pipeline.study import scene_diff
    ran = tmp_path / "scene.yaml"
    ran.write_text("name: a\ndescription: x\ndevice: {rolls: {gap_fem: 0.002, omega_rpm: 6.0}}\n")
    assert scene_diff(ran, "name: b\ndescription: y\ndevice: {rolls: {gap_fem: 0.002, omega_rpm: 6.0}}\n") == ""
    assert scene_diff(ran, "name: b\ndevice: {rolls: {gap_fem: 0.0032, omega_rpm: 6.0}}\n") == \
        "device.rolls.gap_fem=0.002"
    assert scene_diff(tmp_path / "missing.yaml", "name: b\n") == ""


def test_merge_ladders_replaces_one_ladder_in_place_and_keeps_every_other_row(tmp_path):
    from pipeline.study import FIELDS, merge_ladders

    def row(stage, knob, rung, output, error, status, **kw):
        return dict(stage=stage, knob=knob, rung=rung, preset="", wall_time_s=1, cpu_time_s=1, load_avg=1,
                    output=output, value=1.0, error=error, noise_floor=kw.get("floor", ""), status=status,
                    scene_diff=kw.get("diff", ""))

    def write(path, rows):
        with open(path, "w", newline="") as fh:
            w = csv.DictWriter(fh, fieldnames=FIELDS)
            w.writeheader()
            w.writerows(rows)

    dst_rows = [row("dem", "noise floor", "split", "throughput", 0.01, "noise floor", floor=0.01),
                row("dem", "realisation (seed)", "seed=2", "throughput", 0.02, "noise floor", floor=0.02),
                row("dem", "wall representation", "analytic", "throughput", 0.0, "reference", floor=0.02),
                row("cg", "grid nodes", "29x19", "inlet_vz", 0.3, "ok", diff="device.rolls.gap_fem=0.002"),
                row("fem", "mesh size", "h=4.0mm", "peak_pressure", 0.23, "ok")]
    src_rows = [row("dem", "noise floor", "split", "throughput", 0.5, "noise floor", floor=0.5),   # not merged
                row("dem", "wall representation", "analytic", "throughput", 0.0, "reference"),
                row("dem", "wall representation", "mesh", "throughput", 0.015, "ok"),             # 0.01 < e < 0.02
                row("dem", "time step dt", "dt=1", "throughput", 0.9, "ok")]                       # not merged
    dst, src = tmp_path / "dst.csv", tmp_path / "src.csv"
    write(dst, dst_rows)
    write(src, src_rows)
    before = dst.read_text().splitlines()
    out = merge_ladders(dst, src, ("wall",), out_csv=tmp_path / "out.csv")
    after = out.read_text().splitlines()
    rows = list(csv.DictReader(open(out)))
    assert [(r["knob"], r["rung"]) for r in rows] == [("noise floor", "split"), ("realisation (seed)", "seed=2"),
                                                      ("wall representation", "analytic"),
                                                      ("wall representation", "mesh"), ("grid nodes", "29x19"),
                                                      ("mesh size", "h=4.0mm")]
    keep = [ln for ln in before if "wall representation" not in ln]
    assert [ln for ln in after if "wall representation" not in ln] == keep      # other rows byte for byte
    mesh = rows[3]
    assert float(mesh["noise_floor"]) == 0.02 and mesh["status"] == "below noise"   # dst's seed floor, not src's
    with pytest.raises(ValueError, match="no rows"):
        merge_ladders(dst, src, ("no such knob",))


def test_phase_lag_of_a_delayed_sinusoid_and_the_circular_difference():
    """A response that is the inlet delayed by 0.3 T (plus a mean and noise-free harmonic of 2/T) lags by 0.3."""
    from pipeline.study import phase_difference, phase_lag
    T = 1.25
    t = np.linspace(10.0, 10.0 + 3 * T, 300, endpoint=False)
    inlet = 2.0 + 0.5 * np.sin(2 * np.pi * t / T + 0.4)
    resp = 0.6 + 0.01 * np.sin(2 * np.pi * (t - 0.3 * T) / T + 0.4) + 0.002 * np.sin(4 * np.pi * t / T)
    assert phase_lag(t, inlet, resp, T) == pytest.approx(0.3, abs=1e-9)
    assert phase_lag(t, resp, inlet, T) == pytest.approx(0.7, abs=1e-9)
    assert phase_difference(0.95, 0.05) == pytest.approx(0.1) and phase_difference(0.3, 0.8) == pytest.approx(0.5)
