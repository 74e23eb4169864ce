"""The tiny scene end to end through the DEM stage (one run per session, ~1 min on two cores): phases, exact
particle bookkeeping, no centre through a wall, overlaps reported, contracts readable, plane data in the CG support,
continuity of the throughput in steady state."""
import json

import numpy as np
import pytest

from dem.scenes.b050h import b050h_geometry, inside_device
from dem.stage import StageError, run
from pipeline.contracts.particles import read_particles
from pipeline.contracts.throughput import read_throughput
from pipeline.scene import load_scene

from tests.conftest import ROOT


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    out = tmp_path_factory.mktemp("tiny_dem")
    metrics = run(scene, out, progress=False)
    return scene, out, metrics


def test_phases_are_logged_in_order(tiny_run):
    scene, out, m = tiny_run
    assert m["status"] == "ok"
    names = [e["event"] for e in m["phases"]]
    assert names[0] == "loading" and names[1] == "transient" and names[-2] == "gathering" and names[-1] == "end"
    assert ("steady" in names) != ("steady_not_reached" in names)
    ts = [e["t"] for e in m["phases"] if e["event"] != "leak"]
    assert ts == sorted(ts)
    T = scene.device.screw.period
    assert m["t_gathering_end"] - m["t_gathering"] == pytest.approx(scene.dem.gathering_periods * T,
                                                                      abs=1.01 * scene.dem.output_interval)
    assert json.loads((out / "metrics.json").read_text())["steps"] == m["steps"]
    # gathering starts when the steady state is declared; the phase origin is the last screw alignment before it:
    # θ(t0) = ω_S f t_transient + ω_S (t0 − t_transient) ≡ 0 mod 2π (loading at the reduced screw speed f ω_S)
    t0 = m["phase_origin"]
    assert m["t_gathering"] - T < t0 <= m["t_gathering"]
    w, f = scene.device.screw.omega, scene.dem.loading.screw_speed_fraction
    turns = (w * f * m["t_transient"] + w * (t0 - m["t_transient"])) / (2 * np.pi)
    assert abs(turns - round(turns)) < 1e-9
    assert read_throughput(out / "throughput.h5")["attrs"]["phase_origin"] == pytest.approx(t0)


def test_particle_bookkeeping_is_exact_at_every_output(tiny_run):
    scene, out, m = tiny_run
    d = read_throughput(out / "throughput.h5")
    count, ins, rem = d["particle_count"], d["inserted"], d["removed"]
    assert np.array_equal(count, ins - rem)
    assert np.allclose(d["mass_present"], d["mass_inserted"] - d["mass_removed"], rtol=1e-9, atol=0)
    assert m["bookkeeping_mismatches"] == 0
    assert m["inserted"] == m["particles_final"] + m["removed"]
    assert m["removed"] > 0                                # particles left through the gap


def test_no_particle_centre_crossed_a_wall(tiny_run):
    scene, out, m = tiny_run
    assert m["lost"] == 0
    g = b050h_geometry(scene)
    with read_particles(out / "particles.h5") as pf:
        for t, s in pf.groups["full"]:
            x = s["position"].astype(float)
            assert np.all(inside_device(g, x) | (x[:, 2] > g.z_out)), f"centre outside the device at t = {t}"


def test_largest_overlaps_are_reported_and_below_the_guard(tiny_run):
    scene, out, m = tiny_run
    for k in ("max_overlap_pp_frac", "max_overlap_pw_frac"):
        assert 0 < m[k] < scene.dem.max_overlap
    d = read_throughput(out / "throughput.h5")
    assert np.max(d["max_overlap_pp"]) == pytest.approx(m["max_overlap_pp_frac"])
    print(f"tiny: largest overlaps pp {m['max_overlap_pp_frac']:.3f} r, pw {m['max_overlap_pw_frac']:.3f} r")


def test_plane_snapshots_hold_the_cg_support_of_z0_z1_z2(tiny_run):
    scene, out, m = tiny_run
    z_cg = np.array(scene.device.planes.as_list()[:3])
    half = scene.cg_width + scene.particles.r_max
    with read_particles(out / "particles.h5") as pf:
        g = pf.groups["plane"]
        assert len(g) == m["plane_snapshots"] > 0
        d = read_throughput(out / "throughput.h5")
        t_g = d["times"][d["phase"] == 3]
        assert np.allclose(g.times, t_g)
        for i in (0, len(g) - 1):
            z = g.snapshot(i)["position"][:, 2]
            assert np.all(np.min(np.abs(z[:, None] - z_cg[None, :]), axis=1) < half + 1e-6)
    assert 0 < m["plane_snapshot_fraction"] < 1


def test_crossings_balance_the_volume_stored_between_planes(tiny_run):
    """Exact continuity: the volume through z_j minus the volume through z_j+1 between two full snapshots equals
    the change of the particle volume (by centres) stored between the two planes."""
    scene, out, m = tiny_run
    d = read_throughput(out / "throughput.h5")
    t, rate, z = d["times"], d["volume_rate"], d["plane_z"]
    dt = np.diff(np.concatenate([[0.0], t]))
    with read_particles(out / "particles.h5") as pf:
        snaps = [(tt, s) for tt, s in pf.groups["full"]]
    v_p = 4 / 3 * np.pi * scene.particles.radius ** 3
    checked = 0
    for (ta, sa), (tb, sb) in zip(snaps, snaps[1:]):
        sel = (t > ta + 1e-9) & (t <= tb + 1e-9)
        vol = (rate[sel] * dt[sel, None]).sum(0)
        for j in range(len(z) - 1):
            def stored(s):
                zz = s["position"][:, 2].astype(float)
                return np.sum(4 / 3 * np.pi * s["radius"][(zz > z[j]) & (zz <= z[j + 1])] ** 3)
            assert vol[j] - vol[j + 1] == pytest.approx(stored(sb) - stored(sa), abs=2 * v_p)
            checked += 1
    assert checked >= 4 * 5


def test_mean_throughput_across_z0_z3_in_the_gathering_window(tiny_run):
    """Continuity in steady state: the mean volume rate at z0..z3. tiny gathers over a single period after a
    0.5 s transient and the chamber is still filling; the spread is reported and bounded loosely (b050h_quick is
    the scene for the 5 % criterion)."""
    scene, out, m = tiny_run
    rates = np.array(m["mean_volume_rate_gathering"])
    assert np.all(rates[:4] > 0)
    print(f"tiny: mean volume rates z0..z4 {rates} m^3/s, spread {m['continuity_rel_spread_z0_z3']:.3f}")
    assert m["continuity_rel_spread_z0_z3"] < 0.5


def test_liggghts_engine_is_delegated_or_refused(tmp_path):
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    import dem.liggghts as L
    if not hasattr(L, "run_scene"):
        with pytest.raises(StageError, match="not built yet"):
            run(scene, tmp_path, engine="liggghts")
        return
    m = run(scene, tmp_path, engine="liggghts", dry_run=True)      # writes the deck only
    assert m["engine"] == "liggghts" and m["status"] == "dry_run" and (tmp_path / "liggghts" / "in.deck").exists()


def test_dry_run_needs_liggghts(tmp_path):
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    with pytest.raises(StageError, match="liggghts"):
        run(scene, tmp_path, engine="numba", dry_run=True)


def test_a_run_without_steady_state_says_so_and_still_writes_everything(tmp_path):
    scene = load_scene(ROOT / "scenes" / "tiny.yaml")
    scene.device.screw.omega_rpm = 300.0          # T_S = 0.2 s: a short run
    scene.dem.loading.max_time = 0.02
    scene.dem.steady.max_transient_time = 0.03
    scene.dem.max_overlap = 0.5
    m = run(scene, tmp_path, progress=False)
    names = [e["event"] for e in m["phases"]]
    assert "steady_not_reached" in names and "steady" not in names and names[-1] == "end"
    assert m["steady_reached"] is False and m["status"] == "ok"
    d = read_throughput(tmp_path / "throughput.h5")
    assert set(np.unique(d["phase"])) >= {0, 1, 3}
    with read_particles(tmp_path / "particles.h5") as pf:
        assert len(pf.groups["plane"]) == m["plane_snapshots"] > 0
