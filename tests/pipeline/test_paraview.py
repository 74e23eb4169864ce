"""The particles' ParaView files (pipeline/paraview.py): one VTU per full snapshot of particles.h5 and a .pvd time
series, read back by an independent reader (meshio)."""
import xml.etree.ElementTree as ET

import numpy as np

from pipeline.contracts.particles import ParticlesWriter
from pipeline.paraview import particles_to_paraview


def _snap(rng, n):
    return dict(ids=np.arange(n), position=rng.random((n, 3)), velocity=rng.random((n, 3)), omega=rng.random((n, 3)),
                radius=np.full(n, 1e-3), mass=np.full(n, 2e-6))


def test_full_snapshots_become_a_pvd_series(tmp_path):
    import meshio
    rng = np.random.default_rng(0)
    snaps = [_snap(rng, 5), _snap(rng, 7)]
    with ParticlesWriter(tmp_path / "particles.h5", attrs={"scene": "t"}) as w:
        w.add_snapshot(0.0, **snaps[0], group="full")
        w.add_snapshot(0.1, **_snap(rng, 3), group="plane")
        w.add_snapshot(0.25, **snaps[1], group="full")
    pvd = particles_to_paraview(tmp_path / "particles.h5", tmp_path / "paraview")
    sets = ET.parse(pvd).getroot().findall("./Collection/DataSet")
    assert [(float(s.get("timestep")), s.get("file")) for s in sets] == [(0.0, "particles_00000.vtu"),
                                                                          (0.25, "particles_00001.vtu")]
    m = meshio.read(tmp_path / "paraview" / "particles_00001.vtu")
    f32 = lambda a: np.asarray(a, np.float32).astype(np.float64)   # noqa: E731  -- particles.h5 keeps float32
    np.testing.assert_array_equal(m.points, f32(snaps[1]["position"]))
    np.testing.assert_array_equal(m.point_data["velocity"], f32(snaps[1]["velocity"]))
    np.testing.assert_array_equal(m.point_data["id"].ravel(), np.arange(7))
    assert m.cells[0].type == "vertex" and len(m.cells[0].data) == 7
