"""Engine mechanics: neighbour lists vs brute force, history across rebuilds, thread independence, insertion and
removal, checkpoint/restart exactness, run-time watch, time-step guard, output."""
import math
import os

import numpy as np
import pytest

from dem import (Callback, ContactModel, DemInputError, DemSetup, Insertion, Material, MaterialTable, Particles,
                 Periodic, Removal, Simulation, SimulationError, TimeStepError, rayleigh_time)
from dem.neighbour import build_pairs
from dem.timestep import check_dt, time_scales


def _mats(mu_roll=0.0):
    mt = MaterialTable()
    mt.add(Material("p", 1e7, 0.3, 1500.0))
    mt.set_pair(0, 0, restitution=0.6, mu_slide=0.5, mu_roll=mu_roll)
    return mt


def _cloud(n_side=5, r0=1e-3, seed=1, gap=2.1):
    rng = np.random.default_rng(seed)
    g = np.arange(n_side) * gap * r0
    x = np.stack(np.meshgrid(g, g, g, indexing="ij"), -1).reshape(-1, 3) + rng.uniform(-0.05, 0.05, (n_side ** 3, 3)) * r0
    r = r0 * rng.uniform(0.9, 1.0, len(x))
    v = rng.normal(0, 0.2, x.shape)
    return x, r, v


def test_pair_list_matches_brute_force_polydisperse():
    rng = np.random.default_rng(3)
    n = 400
    x = rng.uniform(0, 0.02, (n, 3))
    r = 1e-3 * rng.uniform(0.9, 1.1, n)
    ids = rng.permutation(n).astype(np.int64) + 10
    skin = 2e-4
    H = 3
    start, nbj, _ = build_pairs(x, r, ids, skin, False, 1.0, 0.0, np.zeros(1, np.int64), np.zeros(0, np.int64),
                                np.zeros((0, H)), ids)
    got = {(min(ids[i], ids[j]), max(ids[i], ids[j])) for i in range(n) for j in nbj[start[i]:start[i + 1]]}
    d = np.linalg.norm(x[:, None] - x[None], axis=-1)
    ii, jj = np.nonzero(np.triu(d < r[:, None] + r[None] + skin, 1))
    want = {(min(ids[i], ids[j]), max(ids[i], ids[j])) for i, j in zip(ii, jj)}
    assert got == want
    # each pair stored once, under the smaller id
    for i in range(n):
        assert np.all(ids[nbj[start[i]:start[i + 1]]] > ids[i])


def test_history_follows_ids_after_reordering():
    rng = np.random.default_rng(4)
    n = 200
    x = rng.uniform(0, 0.01, (n, 3))
    r = np.full(n, 1e-3)
    ids = np.arange(n, dtype=np.int64)
    e = (np.zeros(1, np.int64), np.zeros(0, np.int64), np.zeros((0, 2)))
    s0, j0, _ = build_pairs(x, r, ids, 1e-4, False, 1.0, 0.0, *e, ids)
    h0 = rng.normal(size=(len(j0), 2))
    perm = rng.permutation(n)
    s1, j1, h1 = build_pairs(x[perm], r[perm], ids[perm], 1e-4, False, 1.0, 0.0, s0, j0, h0, ids)
    old = {(ids[i], ids[j]): h0[k] for i in range(n) for k in range(s0[i], s0[i + 1]) for j in [j0[k]]}
    ids1 = ids[perm]
    for i in range(n):
        for k in range(s1[i], s1[i + 1]):
            np.testing.assert_array_equal(h1[k], old[(ids1[i], ids1[j1[k]])])


def _periodic_sim(threads=1, **kw):
    x, r, v = _cloud()
    L = 5 * 2.1e-3
    v[:, 2] += 0.5
    return Simulation(DemSetup(materials=_mats(0.1), dt=2e-6, particles=Particles(x, r, 0, v), gravity=(0, 0, 0),
                               periodic=Periodic(-1.05e-3, L), contact=ContactModel(rolling="epsd2"), v_max=3.0,
                               threads=threads, progress=False, **kw))


def test_checkpoint_restart_reproduces_trajectory_exactly(tmp_path):
    ref = _periodic_sim()
    ref.run(400 * 2e-6)
    a = _periodic_sim()
    a.run(170 * 2e-6)
    a.checkpoint(tmp_path / "c.npz")
    b = Simulation.restart(a.setup, tmp_path / "c.npz")
    b.run(400 * 2e-6)
    assert b.step == ref.step == 400
    assert ref.n_rebuilds > 1
    for k in ("position", "velocity", "omega", "force", "torque"):
        np.testing.assert_array_equal(getattr(b, k), getattr(ref, k), err_msg=k)
    np.testing.assert_array_equal(b.NB[2], ref.NB[2])


def test_two_threads_match_one_thread():
    a = _periodic_sim(threads=1)
    b = _periodic_sim(threads=2)
    a.run(200 * 2e-6)
    b.run(200 * 2e-6)
    np.testing.assert_allclose(b.position, a.position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.velocity, a.velocity, rtol=0, atol=1e-9)


def test_insertion_reproducible_non_overlapping_and_removal_counters():
    def make():
        ins = Insertion(lo=(0, 0, 0), hi=(0.01, 0.01, 0.01), rate=2e5, r_mean=5e-4, r_spread=0.1)
        rem = Removal(lo=(-1, -1, -1), hi=(1, 0.002, 1))
        return Simulation(DemSetup(materials=_mats(), dt=2e-6, insertion=[ins], removal=[rem], exchange_every=50,
                                   gravity=(0, -9.81, 0), v_max=1.0, seed=11, progress=False))
    a = make()
    a.run(1e-3)
    b = make()
    b.run(1e-3)
    np.testing.assert_array_equal(a.position, b.position)
    assert a.inserted == b.inserted > 0
    assert a.inserted + 0 == a.n + a.removed
    m_in = a.mass.sum() + a.removed_mass
    assert math.isclose(m_in, a.inserted_mass, rel_tol=1e-12)
    # inserted particles (placed during the last exchange) do not overlap
    d = np.linalg.norm(a.position[:, None] - a.position[None], axis=-1) + np.eye(a.n)
    assert np.all(d >= (a.radius[:, None] + a.radius[None]) * (1 - 0.02))
    # removal: move everything into the outlet box and exchange
    a.position[:, 1] = 0.001
    a._exchange()
    assert a.n >= 0 and a.removed > 0
    assert a.inserted == a.n + a.removed


def test_watch_stops_on_excessive_overlap_with_particle_and_time():
    mt = _mats()
    p = Particles([[0, 0, 0], [2.5e-3, 0, 0]], [1e-3, 1e-3], 0, [[30.0, 0, 0], [-30.0, 0, 0]])
    sim = Simulation(DemSetup(materials=mt, dt=2e-6, particles=p, gravity=(0, 0, 0), v_max=1.0, dt_override=True,
                              max_overlap=0.05, progress=False))
    with pytest.raises(SimulationError, match=r"overlap .* particle id \d"):
        sim.run(1e-4)


def test_timestep_guard_refuses_thesis_dt_for_b050h_particles():
    tR = rayleigh_time(0.81e-3, 1560.0, 1e10, 0.3)
    assert abs(tR - 1.75e-6) / 1.75e-6 < 0.01
    mt = MaterialTable()
    mt.add(Material("mcc", 1e10, 0.3, 1560.0))
    mt.add(Material("steel", 1.8e11, 0.3, 7800.0))
    mt.set_pair(0, 0, restitution=0.83, mu_slide=0.53, mu_roll=0.25)
    mt.set_pair(0, 1, restitution=0.80, mu_slide=0.20, mu_roll=0.10)
    cm = mt.compile()
    tR2, tH = time_scales([0.81e-3, 0.99e-3], [0, 0], cm, [1], v_max=1.0)
    assert tR2 == pytest.approx(tR)
    with pytest.raises(TimeStepError) as err:
        check_dt(5e-6, tR2, tH)
    msg = str(err.value)
    assert "t_R" in msg and "t_H" in msg and "use dt <=" in msg
    ok = float(msg.split("use dt <= ")[1].split(" s")[0])
    assert check_dt(ok, tR2, tH) >= ok
    assert check_dt(5e-6, tR2, tH, override=True)
    p = Particles([[0, 0, 0]], [0.81e-3], 0)
    with pytest.raises(TimeStepError):
        Simulation(DemSetup(materials=mt, dt=5e-6, particles=p, progress=False))


def test_bad_input_names_parameter():
    with pytest.raises(DemInputError, match="restitution"):
        _mats().set_pair(0, 0, restitution=0.01, mu_slide=0.1)
    with pytest.raises(DemInputError, match="rolling"):
        ContactModel(rolling="magic")
    with pytest.raises(DemInputError, match="poisson"):
        Material("x", 1e7, 0.7, 1000.0)


def test_vtu_and_particles_output(tmp_path):
    from dem.output import ParticlesOutput, SnapshotCallback, write_vtu
    write_vtu(tmp_path / "a.vtu", np.zeros((2, 3)), [1e-3, 2e-3], [0, 1], np.ones((2, 3)), np.zeros((2, 3)), [0, 0],
              0.5)
    text = (tmp_path / "a.vtu").read_text()
    assert 'NumberOfPoints="2"' in text and 'Name="velocity"' in text
    import xml.etree.ElementTree as ET
    ET.fromstring(text)
    from pipeline.contracts.particles import read_particles
    x, r, v = _cloud(3)
    sim = Simulation(DemSetup(materials=_mats(), dt=2e-6, particles=Particles(x, r, 0, v), gravity=(0, 0, 0),
                              progress=False))
    with ParticlesOutput(tmp_path / "p.h5") as out:
        sim.run(20 * 2e-6, callbacks=[Callback(10, SnapshotCallback(out, vtu_dir=tmp_path / "vtu"))])
    f = read_particles(tmp_path / "p.h5")
    g = f.groups["full"]
    assert len(g) == 2
    snap = g.snapshot(1)
    np.testing.assert_allclose(snap["position"], sim.position, atol=1e-6)
    assert len(os.listdir(tmp_path / "vtu")) == 2


def test_progress_quiet_in_ci(monkeypatch):
    from dem.progress import progress_enabled
    monkeypatch.setenv("CI", "1")
    assert not progress_enabled()
    assert progress_enabled(True)
