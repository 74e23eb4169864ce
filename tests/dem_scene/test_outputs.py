"""STL export of the press, geometry pictures and the DEM figures (fig. 3.3, 3.6) on synthetic stage outputs."""
import json
import math

import meshio
import numpy as np
import pytest

from dem.scenes.b050h import b050h_geometry
from dem.scenes.b050h_stl import export_stl
from pipeline.contracts.particles import ParticlesWriter
from pipeline.contracts.throughput import write_throughput
from pipeline.figures.dem import fig3_3, fig3_6, geometry_sections
from pipeline.scene import load_scene

from tests.conftest import ROOT


@pytest.fixture(scope="module")
def tiny():
    return load_scene(ROOT / "scenes" / "tiny.yaml")


def test_stl_export_writes_every_part_on_the_exact_surfaces(tiny, tmp_path):
    paths = export_stl(tiny, tmp_path, resolution=0.004)
    g = b050h_geometry(tiny)
    assert set(paths) == {p.name for p in g.parts}
    casing = meshio.read(paths["casing"]).points
    assert np.allclose(np.hypot(casing[:, 0], casing[:, 1]), g.R_C, rtol=1e-6)
    roll = meshio.read(paths["roll_upper"]).points
    rho = np.hypot(roll[:, 1] - g.y_roll, roll[:, 2] - g.z4)
    assert rho.max() == pytest.approx(g.R, rel=1e-6)
    meta = json.loads((tmp_path / "parts.json").read_text())
    assert meta["parts"]["flight"]["omega_rad_s"] == pytest.approx(g.omega_screw)


def test_committed_stl_files_are_small():
    d = ROOT / "meshes" / "b050h"
    files = list(d.glob("*.stl"))
    assert files and all(f.stat().st_size < 1_000_000 for f in files)


def test_geometry_pictures(tiny, tmp_path):
    made = geometry_sections(tiny, tmp_path)
    assert len(made) == 3 and all(p.stat().st_size > 5000 for p in made)


def _fake_outputs(scene, root):
    g = b050h_geometry(scene)
    T = scene.device.screw.period
    dem = root / "dem"
    dem.mkdir(parents=True)
    rng = np.random.default_rng(0)
    n = 300
    x = np.stack([rng.uniform(-0.003, 0.003, n), rng.uniform(-g.R_C, g.R_C, n), rng.uniform(0, g.z4, n)], 1)
    v = np.zeros((n, 3))
    v[:, 2] = 0.01 * (1 + x[:, 2] / g.z4)
    with ParticlesWriter(dem / "particles.h5") as w:
        for t in (0.5, 1.0):
            w.add_snapshot(t, ids=np.arange(n), position=x, velocity=v, omega=np.zeros((n, 3)),
                           radius=np.full(n, scene.particles.radius), mass=np.full(n, 1e-5))
    t = np.arange(1, 201) * 0.01
    rate = (1e-6 * (1 - np.exp(-t / 0.3)) * (1 + 0.2 * np.sin(2 * math.pi * t / T)))[:, None] * np.ones((1, 5))
    phase = np.where(t < 0.1, 0, np.where(t < 1.2, 1, 3)).astype(np.int8)
    write_throughput(dem / "throughput.h5", plane_z=g.planes, times=t, volume_rate=rate, phase=phase,
                     plane_names=["z0", "z1", "z2", "z3", "z4"])


def test_fig3_3_and_fig3_6_draw_from_stage_files(tiny, tmp_path):
    _fake_outputs(tiny, tmp_path)
    for f in (fig3_3, fig3_6):
        out = tmp_path / f"{f.__name__}.png"
        f(tiny, tmp_path, out)
        assert out.stat().st_size > 5000
