"""Dump -> particles.h5 / throughput.h5 conversion: crossing math on arrays, files, and a LIGGGHTS free fall."""

import math

import numpy as np
import pytest

from dem.liggghts.convert import convert_dumps, plane_crossings, throughput_from_frames
from dem.liggghts.deck import Deck
from dem.liggghts.runner import run_liggghts
from pipeline.contracts.liggghts_dump import ContractError, DumpFrame

from liggghts_helpers import needs_liggghts

V = lambda r: 4.0 / 3.0 * math.pi * np.asarray(r) ** 3  # noqa: E731


def test_crossings_sign_ids_and_unmatched():
    r = np.array([1e-3, 2e-3, 1e-3, 1e-3])
    ids_a = np.array([1, 2, 3, 4])
    za = np.array([0.0, 0.0, 0.2, 0.05])
    ids_b = np.array([4, 3, 2, 9])  # 1 removed, 9 inserted, order shuffled
    zb = np.array([0.05, 0.0, 0.15, 0.5])
    rb = np.array([r[3], r[2], r[1], 1e-3])
    got = plane_crossings(ids_a, za, ids_b, zb, rb, [0.1, 0.3])
    np.testing.assert_allclose(got, [V(2e-3) - V(1e-3), 0.0])  # id 2 up through 0.1, id 3 down through 0.1


def test_periodic_crossing_counts_images():
    L = 1.0
    # moves +0.2 across the periodic boundary at 1.0 -> 0.1 (crossing the plane at 0.05) and one moving -0.2
    got = plane_crossings([1, 2], [0.95, 0.1], [1, 2], [0.15, 0.9], [1e-3, 1e-3], [0.05], period_z=L)
    np.testing.assert_allclose(got, [V(1e-3) - V(1e-3)])
    got = plane_crossings([1], [0.95], [1], [0.15], [1e-3], [0.05, 0.5], period_z=L)
    np.testing.assert_allclose(got, [V(1e-3), 0.0])
    with pytest.raises(ValueError, match="period_z"):
        plane_crossings([1], [0], [1], [0], [1], [0], period_z=0.0)


def _frame(step, z, ids, r=1e-3):
    n = len(z)
    cols = {"id": np.asarray(ids, np.int64), "radius": np.full(n, r), "mass": np.full(n, 1e-5),
            "x": np.zeros(n), "y": np.zeros(n), "z": np.asarray(z, float), "vx": np.zeros(n), "vy": np.zeros(n),
            "vz": np.full(n, 0.5), "omegax": np.zeros(n), "omegay": np.zeros(n), "omegaz": np.zeros(n)}
    return DumpFrame(step, np.array([[0, 1], [0, 1], [0, 1]], float), cols)


def test_uniform_lattice_flow_rate_is_exact():
    # columns of particles 1 mm apart moving 1 mm per dump interval: one layer (n_col particles) crosses per interval
    s, n_col, dt, every = 1e-3, 7, 1e-6, 2000
    z0 = np.arange(40) * s + 0.3 * s
    ids = np.arange(40 * n_col)
    frames = [_frame(k * every, np.repeat(z0 + k * s, n_col), ids) for k in range(6)]
    times, rate, count, ke = throughput_from_frames(frames, [0.010, 0.0201], dt)
    np.testing.assert_allclose(times, np.arange(1, 6) * every * dt)
    np.testing.assert_allclose(rate, n_col * V(1e-3) / (every * dt), rtol=1e-12)
    np.testing.assert_allclose(ke, 0.5 * 1e-5 * 0.25 * len(ids))
    with pytest.raises(ContractError, match="increase"):
        throughput_from_frames([frames[1], frames[0]], [0.01], dt)
    with pytest.raises(ContractError, match="lacks columns"):
        bad = DumpFrame(0, frames[0].box, {k: v for k, v in frames[0].columns.items() if k != "omegaz"})
        throughput_from_frames([bad, frames[1]], [0.01], dt)


@needs_liggghts
@pytest.mark.liggghts
def test_liggghts_free_fall_to_contracts(tmp_path):
    from pipeline.contracts.particles import read_particles
    from pipeline.contracts.throughput import read_throughput

    # 27 spheres fall freely from rest (no contacts, no walls reached); crossings follow z(t) = z0 - g t^2 / 2
    g, dt, every, steps = 9.81, 1e-5, 500, 5000
    R = 1e-3
    grid = np.arange(3) * 4e-3
    X, Y, Z = np.meshgrid(grid, grid, 0.05 + grid, indexing="ij")
    x0 = np.stack([X.ravel(), Y.ravel(), Z.ravel()], 1)
    d = Deck(box_lo=(-0.01, -0.01, -0.01), box_hi=(0.02, 0.02, 0.07), youngs=(1e7,), poisson=(0.3,),
             restitution=0.5, friction=0.5, rolling="none", dt=dt, gravity=(0, 0, -g), skin=2e-4)
    d.add_particles(x0, np.full(27, R), 2500.0)
    d.add_dump(every)
    d.run(steps)
    d.write(tmp_path)
    run_liggghts(tmp_path)
    planes = [0.045, 0.05, 0.055]
    n = convert_dumps(tmp_path / "post" / "dump.*.txt", tmp_path / "particles.h5", dt=dt, plane_z=planes,
                      throughput_path=tmp_path / "throughput.h5", plane_band=2e-3)
    assert n == steps // every + 1
    tp = read_throughput(tmp_path / "throughput.h5")
    interval = every * dt
    total = tp["volume_rate"].sum(axis=0) * interval  # m^3 crossed in +z over the run
    t_end = steps * dt
    z_end = x0[:, 2] - 0.5 * g * t_end ** 2
    expected = [-V(R) * np.sum((x0[:, 2] >= zk) & (z_end < zk)) for zk in planes]
    np.testing.assert_allclose(total, expected, rtol=1e-9)
    assert expected[0] < 0
    pf = read_particles(tmp_path / "particles.h5")
    full = pf.groups["full"]
    assert len(full) == n
    last = full.snapshot(len(full) - 1)
    np.testing.assert_allclose(last["position"][:, 2], z_end, rtol=1e-5)
    assert "plane" in pf.groups
