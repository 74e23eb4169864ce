"""LIGGGHTS dump input: the same synthetic flow through particles.h5 and through dump files gives the same fields."""
import numpy as np
import pytest

from cg_synth import make_dem_outputs
from coarse_grain.inputs import InputError, liggghts_series
from coarse_grain.settings import CGSettings
from coarse_grain.stage import run_dumps, run_files
from pipeline.contracts.inlet_fields import read_inlet_fields
from pipeline.contracts.particles import read_particles

DT = 1e-5  # DEM time step of the fake deck: t = timestep * DT


def _write_dumps(pfile, path, density=False):
    g = pfile.groups["plane"]
    with open(path, "w") as fh:
        for t, s in g:
            n = len(s["ids"])
            fh.write(f"ITEM: TIMESTEP\n{int(round(t / DT))}\nITEM: NUMBER OF ATOMS\n{n}\n")
            fh.write("ITEM: BOX BOUNDS ff ff ff\n-0.03 0.03\n-0.03 0.03\n0.0 0.3\n")
            q = "density" if density else "mass"
            fh.write(f"ITEM: ATOMS id radius {q} x y z vx vy vz\n")
            val = s["mass"] / (4 / 3 * np.pi * s["radius"] ** 3) if density else s["mass"]
            cols = np.column_stack([s["ids"], s["radius"], val, np.asarray(s["position"], float),
                                    np.asarray(s["velocity"], float)])
            np.savetxt(fh, cols, fmt=["%d"] + ["%.17g"] * 8)


def test_dumps_and_particles_h5_agree(tmp_path):
    make_dem_outputs(tmp_path / "dem", n=1200, n_periods=2, rpm=240.0)
    s = CGSettings(n_periods=2, omega=240 * 2 * np.pi / 60, t_start=20.0)
    m_h5 = run_files(s, tmp_path / "h5", tmp_path / "dem" / "particles.h5", tmp_path / "dem" / "throughput.h5")
    with read_particles(tmp_path / "dem" / "particles.h5") as pf:
        _write_dumps(pf, tmp_path / "dump.liggghts", density=True)
    m_d = run_dumps(s, tmp_path / "dump", tmp_path / "dump.liggghts", timestep_size=DT)
    a = read_inlet_fields(tmp_path / "h5" / "inlet_fields.h5")
    b = read_inlet_fields(tmp_path / "dump" / "inlet_fields.h5")
    assert m_h5["n_snapshots"] == m_d["n_snapshots"] == 50
    assert np.allclose(a.mass_density, b.mass_density, rtol=1e-6, atol=1e-9)
    assert np.allclose(a.velocity, b.velocity, rtol=1e-6, atol=1e-12)
    # throughput counted from the dump frames by particle id matches the DEM crossing count
    assert m_d["flux_crossings_kg_s"] == pytest.approx(m_h5["flux_crossings_kg_s"], rel=1e-6)


def test_dump_missing_columns(tmp_path):
    p = tmp_path / "bad.dump"
    p.write_text("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff ff\n0 1\n0 1\n0 1\n"
                 "ITEM: ATOMS id x y z\n1 0.1 0.2 0.3\n")
    with pytest.raises(InputError, match="radius"):
        list(liggghts_series(p, 1e-5))
