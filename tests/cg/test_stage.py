"""End-to-end CG stage on synthetic DEM files with known answers (helical outlet flow, tests/cg/cg_synth.py)."""
import math

import numpy as np
import pytest

from coarse_grain.keys import InletInterpolator
from coarse_grain.profiles import read_profiles
from coarse_grain.settings import CGSettings, SettingsError, settings_from_scene
from coarse_grain.stage import run_files
from pipeline.contracts.inlet_fields import read_inlet_fields

from cg_synth import make_dem_outputs


@pytest.fixture(scope="module")
def stage_out(tmp_path_factory):
    d = tmp_path_factory.mktemp("cg")
    info = make_dem_outputs(d)
    s = CGSettings(n_periods=2)
    metrics = run_files(s, d / "out", d / "particles.h5", d / "throughput.h5")
    return d / "out", metrics, info


def test_inlet_fields_contract_and_phase_grid(stage_out):
    out, m, info = stage_out
    f = read_inlet_fields(out / "inlet_fields.h5")
    assert f.period == pytest.approx(info["period"])
    assert f.phase_times.size == 125 and m["phase_bins"] == 125  # round(T_S/Δt) = 125 for 1.25 s / 0.01 s
    assert f.n_periods == 2 and f.velocity.shape == (125, 25, 39, 3)
    assert np.all(np.isfinite(f.velocity)) and np.all(f.velocity[~f.mask] == 0)
    # inside the annulus the phase-averaged v_z lies within the particles' speed range
    vz = f.velocity[..., 2][f.mask]
    assert vz.size > 0 and vz.min() > 0.004 and vz.max() < 0.016
    it = InletInterpolator(f, outside="clamp")
    v = it.velocity(np.array([[0.0, 0.0], [0.014, 0.0]]), 0.3)
    assert v.shape == (2, 3)


def test_flux_consistency_against_crossings(stage_out):
    _, m, _ = stage_out
    assert m["flux_ratio"] == pytest.approx(1.0, abs=0.02)


def test_profiles_swirl_sign_period_and_phase(stage_out):
    out, m, info = stage_out
    p = read_profiles(out / "profiles.h5")
    cyl = p["cylindrical"]
    sel = cyl["valid"] & (cyl["z"] > 0.1) & (cyl["z"] < 0.16)
    # rigid rotation: mass-weighted mean v_φ = ω_S <r> > 0 (clockwise screw), v_r = 0
    assert np.all(cyl["v_phi"][sel] > 0.5 * info["omega"] * 0.0095)
    assert np.abs(cyl["v_r"][sel]).max() < 1e-6 * info["omega"] * 0.0195  # float32 positions
    pl = p["planes"]
    assert pl["valid"].all()
    assert np.allclose(pl["period"], info["period"], rtol=0.03)
    assert np.allclose(pl["phase_difference"], -math.pi / 2, atol=0.15)
    thr = p["throughput"]
    assert thr["deviation"].shape == thr["rate"].shape and np.all(thr["steady"] > 0)
    snap = p["snapshot"]
    assert snap["mass_density"].shape == (25, 39) and snap["particle_position"].shape[1] == 3


def test_settings_validation_names_the_setting():
    with pytest.raises(SettingsError, match="kernel='cubic'"):
        CGSettings(kernel="cubic").validate()
    with pytest.raises(ValueError, match="eq. 3.10"):
        CGSettings(width=1e-3).validate()


@pytest.mark.parametrize("name", ["b050h_paper", "b050h_quick", "tiny"])
def test_settings_from_shipped_scenes(name):
    from pathlib import Path

    from pipeline.scene import load_scene

    root = Path(__file__).resolve().parents[2]
    scene = load_scene(root / "scenes" / f"{name}.yaml")
    s = settings_from_scene(scene)
    assert s.width == pytest.approx(scene.cg.width_factor * scene.particles.radius)
    assert s.period == pytest.approx(60.0 / scene.device.screw.omega_rpm)
    assert s.plane_z == pytest.approx(scene.cg.plane_z or scene.device.planes.z1)
    assert s.mask_density == pytest.approx(scene.cg.mask_threshold * scene.particles.density)
    assert len(s.diagnostic_planes) == 3


def test_thesis_settings_are_the_paper_scene():
    from pathlib import Path

    from pipeline.scene import load_scene

    root = Path(__file__).resolve().parents[2]
    s = settings_from_scene(load_scene(root / "scenes" / "b050h_paper.yaml"))
    assert (s.n_x, s.n_y, s.grid_length, s.kernel) == (39, 25, 0.05, "lucy")
    assert s.width == pytest.approx(2.25e-3) and s.period == pytest.approx(1.25)


def test_rollcomp_cg_command_on_tiny_scene(tmp_path):
    """`rollcomp cg scenes/tiny.yaml` on synthetic DEM files in the tiny scene's geometry."""
    from pathlib import Path

    from pipeline.cli import main
    from pipeline.scene import load_scene

    root = Path(__file__).resolve().parents[2]
    scene = load_scene(root / "scenes" / "tiny.yaml")
    p = scene.device.planes
    dem = tmp_path / scene.name / "dem"
    make_dem_outputs(dem, n=600, n_periods=1, planes=(p.z0, p.z1, p.z2), r_in=0.0, r_out=0.0125,
                     radius=scene.particles.radius)
    assert main(["cg", str(root / "scenes" / "tiny.yaml"), "--results", str(tmp_path)]) == 0
    f = read_inlet_fields(tmp_path / scene.name / "cg" / "inlet_fields.h5")
    assert f.velocity.shape[1:3] == (scene.cg.grid.ny, scene.cg.grid.nx)
    assert f.mask.any() and f.z_plane == pytest.approx(p.z1)
    assert (tmp_path / scene.name / "cg" / "profiles.h5").exists()


def test_stage_run_refuses_a_misspelt_keyword(tmp_path):
    """`coarse_grain.stage.run` takes explicit keywords: a misspelt one is an error, not silently ignored."""
    from pathlib import Path

    from coarse_grain import stage
    from pipeline.scene import load_scene

    scene = load_scene(Path(__file__).resolve().parents[2] / "scenes" / "tiny.yaml")
    with pytest.raises(TypeError, match="dem_folder"):
        stage.run(scene, tmp_path / "cg", dem_folder=tmp_path / "dem")
    assert not (tmp_path / "cg").exists()


def test_scene_t_start_reaches_the_settings():
    """`cg.t_start` of the scene is the start of the phase-average window (it was dropped before)."""
    from pathlib import Path

    import yaml

    from pipeline.scene import parse_scene

    root = Path(__file__).resolve().parents[2]
    raw = yaml.safe_load((root / "scenes" / "tiny.yaml").read_text())
    assert settings_from_scene(parse_scene(raw)).t_start is None
    raw.setdefault("cg", {})["t_start"] = 0.75
    assert settings_from_scene(parse_scene(raw)).t_start == pytest.approx(0.75)


def test_screw_signal_at_the_known_frequency(stage_out):
    """The rotating sector: v_x and v_y resolved at ω_S with v_y leading by a quarter period (v_x peaks π/2 later);
    v_z and the throughput constant (v_z: a sampling artefact of the deterministic sector only)."""
    out, m, _ = stage_out
    s = m["screw_signal"]
    for k in range(3):
        assert s["v_x"][k]["resolved"] and s["v_y"][k]["resolved"]
        assert s["v_z"][k]["amplitude"] < 0.01 * s["v_x"][k]["amplitude"]   # sampling artefact only
        assert s["phase_lag_vx_minus_vy_rad"][k] == pytest.approx(math.pi / 2, abs=0.1)
        assert s["v_x"][k]["stable"]
        assert not s["throughput"][k]["resolved"]
    p = read_profiles(out / "profiles.h5")["screw_signal"]
    assert p["coef"].shape == (3, 3, 3) and p["p_value"].shape == (3, 3)
    h = m["inlet_harmonic"]
    assert h["order"] == 1 and 0 <= h["v_z_resolved_fraction"] <= 1
    assert h["cross_validation"]["orders"][0] == 0
