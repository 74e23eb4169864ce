"""The B050H scene on LIGGGHTS: deck and schedule (always), refusals, and a short run through the contracts."""

import json

import numpy as np
import pytest

from dem.liggghts.deck import UnsupportedByLiggghts
from dem.liggghts.scene import run_scene, scene_deck
from pipeline.scene import load_scene

from liggghts_helpers import needs_liggghts

TINY = "scenes/tiny.yaml"


@pytest.fixture(scope="module")
def tiny():
    return load_scene(TINY)


@pytest.fixture(scope="module")
def dry(tiny, tmp_path_factory):
    """The full tiny schedule written once with --dry-run on 2 ranks: (metrics, deck directory)."""
    out = tmp_path_factory.mktemp("dry")
    return run_scene(tiny, out, dry_run=True, np=2), out / "liggghts"


def test_tiny_deck_geometry_motion_and_schedule(tiny, dry):
    plan, deck_dir = dry
    text = (deck_dir / "in.deck").read_text()
    assert "soft_particles yes" in text  # tiny: Y = 1e6 Pa
    assert text.count("mesh/surface file") == plan["meshes"] == 18  # every part but the gate (a primitive plane)
    assert "mesh n_meshes 18" in text and "primitive type 2 zplane 0.074" in text
    # screw turns clockwise (ω_z < 0: axis -z) at 1/4 speed while loading, then at ω_S; rolls only afterwards
    T = tiny.device.screw.period
    assert f"mesh flight rotate origin 0.0 0.0 0.0 axis -0.0 -0.0 -1.0 period {T / 0.25!r}" in text
    assert f"mesh flight rotate origin 0.0 0.0 0.0 axis -0.0 -0.0 -1.0 period {T!r}" in text
    assert text.index("mesh roll_upper rotate") > text.index("unfix wall1")
    # upper roll at y = R + gap/2 turns at -ω_R about +x: its surface at the gap moves along +z (and the lower one)
    y = tiny.device.rolls.diameter / 2 + tiny.device.rolls.gap_dem / 2
    T_R = 60.0 / tiny.device.rolls.omega_rpm
    assert f"mesh roll_upper rotate origin 0.0 {y!r} 0.074 axis -1.0 -0.0 -0.0 period {T_R!r}" in text
    assert f"mesh roll_lower rotate origin 0.0 {-y!r} 0.074 axis 1.0 0.0 0.0 period {T_R!r}" in text
    n_out = plan["steps_per_output"]
    assert n_out * plan["dt"] == pytest.approx(tiny.dem.output_interval)
    assert text.count(f"\nrun {n_out}\n") == round(plan["t_end"] / plan["output_interval"])
    assert text.count("delete_atoms region outlet compress no") == text.count(f"\nrun {n_out}\n")
    # the phase origin is the last time at or before the gathering start when the screw angle (loading at a quarter
    # speed) was a multiple of 2π
    w = 2 * np.pi / T
    t0 = plan["phase_origin"]
    theta = 0.25 * w * plan["t_transient"] + w * (t0 - plan["t_transient"])
    assert abs(theta / (2 * np.pi) - round(theta / (2 * np.pi))) < 1e-9
    assert plan["t_gathering"] - T < t0 <= plan["t_gathering"]
    assert json.loads((deck_dir / "schedule.json").read_text())["t_end"] == plan["t_end"]


def test_refusals(tiny, tmp_path):
    coh = tiny.model_copy(deep=True)
    coh.effects.dem.cohesion = "elastoplastic"
    with pytest.raises(UnsupportedByLiggghts, match="cohesion"):
        scene_deck(coh, tmp_path)
    per = tiny.model_copy(deep=True)
    per.effects.dem.periodic = True
    with pytest.raises(UnsupportedByLiggghts, match="periodic"):
        scene_deck(per, tmp_path)
    with pytest.raises(UnsupportedByLiggghts, match="device.kind = 'conveyor'"):
        scene_deck(load_scene("scenes/conveyor_ch2.yaml"), tmp_path)
    assert not any(tmp_path.iterdir())  # refused before anything is written


def test_stage_refuses_with_message(tiny, tmp_path):
    """Through the DEM stage (``rollcomp dem --engine liggghts``) the refusal reaches the user as a ValueError
    naming the key, not a silently dropped effect."""
    from dem import stage as dem_stage

    coh = tiny.model_copy(deep=True)
    coh.effects.dem.cohesion = "elastoplastic"
    with pytest.raises(ValueError, match="effects.dem.cohesion = 'elastoplastic'.*use engine 'numba'"):
        dem_stage.run(coh, tmp_path / "dem", engine="liggghts", dry_run=True)


def test_dry_run_writes_command_without_needing_liggghts(dry):
    m, deck_dir = dry
    assert m["status"] == "dry_run" and m["command"].endswith("mpirun -np 2 liggghts -in in.deck -log log.liggghts "
                                                              "-echo none -nocite")
    assert json.loads((deck_dir.parent / "metrics.json").read_text())["status"] == "dry_run"


@needs_liggghts
@pytest.mark.liggghts
def test_short_run_writes_contracts(tiny, tmp_path):
    from pipeline.contracts.particles import read_particles
    from pipeline.contracts.throughput import read_throughput

    m = run_scene(tiny, tmp_path, loading_time=0.01, transient_time=0.0, gathering_time=0.01,
                  align_gathering=False, resolution=0.006)
    assert m["status"] == "ok" and m["steps"] == 2 * m["steps_per_output"]
    tp = read_throughput(tmp_path / "throughput.h5")
    assert tp["volume_rate"].shape == (2, 5)
    with read_particles(tmp_path / "particles.h5") as pf:
        full = pf.groups["full"]
        snap = full.snapshot(0)
        assert len(snap["ids"]) == m["particles_initial"]
        assert np.all(snap["position"][:, 2] < m["z_out"])
        assert "plane" in pf.groups


def test_cli_refuses_cohesion_with_exit_2(tmp_path):
    """``rollcomp dem SCENE --engine liggghts`` on a cohesive scene: exit code 2 and the reason, nothing run."""
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-m", "pipeline.cli", "dem", "scenes/b050h_quick_cohesive.yaml", "--engine",
                        "liggghts", "--dry-run", "--results", str(tmp_path)], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2, p.stderr
    assert "effects.dem.cohesion = 'elastoplastic'" in p.stderr and "use engine 'numba'" in p.stderr
    assert not (tmp_path / "b050h_quick_cohesive" / "dem" / "liggghts" / "in.deck").exists()
