"""File contracts: round trips, provenance, atomic writing, refusal of wrong or damaged files."""
import h5py
import numpy as np
import pytest

from pipeline.contracts import ContractError
from pipeline.contracts.inlet_fields import InletFields, read_inlet_fields, write_inlet_fields
from pipeline.contracts.nip import NipData, read_nip, write_nip
from pipeline.contracts.particles import ParticlesWriter, read_particles
from pipeline.contracts.throughput import read_throughput, write_throughput

rng = np.random.default_rng(0)


def _snap(n):
    return dict(ids=np.arange(n) + 100, position=rng.random((n, 3)), velocity=rng.normal(size=(n, 3)),
                omega=rng.normal(size=(n, 3)), radius=rng.uniform(8e-4, 1e-3, n), mass=rng.uniform(1, 2, n))


def test_particles_round_trip_varying_count(tmp_path):
    path = tmp_path / "particles.h5"
    snaps = [(0.01 * k, _snap(5 + 3 * k)) for k in range(4)]
    with ParticlesWriter(path, scene_text="name: t\n") as w:
        for t, s in snaps:
            w.add_snapshot(t, **s)
        w.add_snapshot(0.5, **_snap(2), group="plane")
    with read_particles(path) as pf:
        g = pf.groups["full"]
        assert len(g) == 4 and len(pf.groups["plane"]) == 1
        for i, (t, s) in enumerate(snaps):
            got = g.snapshot(i)
            assert g.times[i] == t
            np.testing.assert_array_equal(got["ids"], s["ids"])
            np.testing.assert_allclose(got["position"], s["position"], rtol=1e-7)   # float32 kinematics
            np.testing.assert_array_equal(got["radius"], s["radius"])               # float64 exactly
        assert pf.provenance["format"] == "rollcomp.particles" and pf.provenance["scene_text"] == "name: t\n"
        assert {"package_version", "git_commit", "start_time", "end_time"} <= set(pf.provenance)


def test_particles_writer_is_atomic(tmp_path):
    path = tmp_path / "particles.h5"
    with pytest.raises(RuntimeError):
        with ParticlesWriter(path) as w:
            w.add_snapshot(0.0, **_snap(3))
            assert not path.exists()          # nothing visible under the final name while writing
            raise RuntimeError("stage crashed")
    assert not path.exists() and list(tmp_path.iterdir()) == []


def test_particles_rejects_nan(tmp_path):
    s = _snap(3)
    s["velocity"][1, 0] = np.nan
    with ParticlesWriter(tmp_path / "p.h5") as w:
        with pytest.raises(ValueError, match="velocity"):
            w.add_snapshot(0.0, **s)


def test_throughput_round_trip(tmp_path):
    rate = rng.random((6, 5))
    write_throughput(tmp_path / "t.h5", plane_z=[0.12, 0.15, 0.165, 0.1875, 0.21], times=np.arange(6) * 0.01,
                     volume_rate=rate, extra={"particle_count": np.arange(6)}, phase=[0, 0, 1, 1, 2, 3])
    d = read_throughput(tmp_path / "t.h5")
    np.testing.assert_array_equal(d["volume_rate"], rate)
    np.testing.assert_array_equal(d["particle_count"], np.arange(6))
    np.testing.assert_array_equal(d["phase"], [0, 0, 1, 1, 2, 3])


def _fields(nt=4, ny=3, nx=5):
    rho = rng.uniform(500, 900, (nt, ny, nx))
    v = rng.normal(size=(nt, ny, nx, 3))
    return InletFields(x=np.linspace(-1, 1, nx), y=np.linspace(-1, 1, ny), z_plane=0.15, period=1.25,
                       phase_times=np.arange(nt) * 1.25 / nt, mass_density=rho, momentum_density=rho[..., None] * v,
                       velocity=v, mask=rho > 600, volume_fraction=rho / 1560, count=rho / 1e3, kernel="lucy",
                       width=2.25e-3, n_periods=5)


def test_inlet_fields_round_trip(tmp_path):
    f = _fields()
    write_inlet_fields(tmp_path / "i.h5", f, "name: t")
    g = read_inlet_fields(tmp_path / "i.h5")
    np.testing.assert_array_equal(g.velocity, f.velocity)
    np.testing.assert_array_equal(g.mask, f.mask)
    assert (g.kernel, g.width, g.n_periods, g.period) == ("lucy", 2.25e-3, 5, 1.25)


def test_inlet_fields_shape_checked():
    f = _fields()
    f.velocity = f.velocity[:, :, :, :2]
    with pytest.raises(ValueError, match="velocity"):
        f.validate()


def test_nip_round_trip(tmp_path):
    nt, na, nx = 3, 4, 5
    d = NipData(x=np.linspace(-0.019, 0.019, nx), roll_angle=np.linspace(0, 0.2, na), times=np.arange(nt) * 0.1,
                pressure_upper=rng.random((nt, na, nx)), pressure_lower=rng.random((nt, na, nx)),
                density_gap=rng.random((nt, nx)), x_A=-0.014, x_B=0.014, pressure_A=rng.random(nt),
                pressure_B=rng.random(nt), density_A=rng.random(nt), density_B=rng.random(nt),
                extra={"roll_force_upper": rng.random(nt)})
    write_nip(tmp_path / "n.h5", d, units={"roll_force_upper": "N"})
    e = read_nip(tmp_path / "n.h5")
    np.testing.assert_array_equal(e.pressure_upper, d.pressure_upper)
    np.testing.assert_array_equal(e.extra["roll_force_upper"], d.extra["roll_force_upper"])
    assert e.x_A == -0.014


def test_truncated_file_is_refused(tmp_path):
    path = tmp_path / "t.h5"
    write_throughput(path, plane_z=[0.1], times=np.arange(20000) * 1e-3, volume_rate=rng.random((20000, 1)))
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ContractError):
        read_throughput(path)


def test_wrong_format_is_refused(tmp_path):
    write_throughput(tmp_path / "t.h5", plane_z=[0.1], times=[0.0], volume_rate=[[1.0]])
    with pytest.raises(ContractError, match="format"):
        read_particles(tmp_path / "t.h5")
    with pytest.raises(ContractError, match="format"):
        read_inlet_fields(tmp_path / "t.h5")


def test_wrong_version_and_unfinished_are_refused(tmp_path):
    path = tmp_path / "t.h5"
    write_throughput(path, plane_z=[0.1], times=[0.0], volume_rate=[[1.0]])
    with h5py.File(path, "a") as f:
        f.attrs["version"] = 99
    with pytest.raises(ContractError, match="version"):
        read_throughput(path)
    with h5py.File(path, "a") as f:
        f.attrs["version"] = 1
        f.attrs["complete"] = False
    with pytest.raises(ContractError, match="finish"):
        read_throughput(path)


def test_not_hdf5_is_refused(tmp_path):
    (tmp_path / "x.h5").write_text("hello")
    with pytest.raises(ContractError, match="HDF5"):
        read_nip(tmp_path / "x.h5")


def test_malformed_particles_offsets_refused(tmp_path):
    path = tmp_path / "p.h5"
    with ParticlesWriter(path) as w:
        w.add_snapshot(0.0, **_snap(4))
    with h5py.File(path, "a") as f:
        f["full/offsets"][1] = 7
    with pytest.raises(ContractError, match="offsets"):
        read_particles(path)


def test_particles_block_read_equals_snapshots(tmp_path):
    path = tmp_path / "p.h5"
    snaps = [_snap(3 + k) for k in range(5)]
    with ParticlesWriter(path) as w:
        for k, s in enumerate(snaps):
            w.add_snapshot(0.1 * k, **s)
    with read_particles(path) as pf:
        g = pf.groups["full"]
        off, cols = g.block(1, 4, ["ids", "position"])
        assert set(cols) == {"ids", "position"} and len(off) == 4
        for j, i in enumerate(range(1, 4)):
            np.testing.assert_array_equal(cols["ids"][off[j]:off[j + 1]], snaps[i]["ids"])
        with pytest.raises(ValueError):
            g.block(0, 1, ["colour"])
