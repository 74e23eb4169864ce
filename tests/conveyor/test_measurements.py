"""Conveyor measurement functions on synthetic particle data with known answers (no DEM run)."""
import math

import numpy as np
import pytest

from dem.scenes import conveyor as C
from pipeline.cli import main

R_S, R_C, PITCH = 0.0095, 0.0195, 0.03


def test_fill_level_mapping():
    assert C.epsilon_from_fill(0.05) == pytest.approx(-0.9)       # thesis fig. 2.7: 5 % filling is ε = −0.9
    assert C.epsilon_from_fill(1.0) == 1.0
    assert C.fill_from_epsilon(C.epsilon_from_fill(0.35)) == pytest.approx(0.35)
    for bad in (0.0, 1.2, -0.1):
        with pytest.raises(C.ConveyorError, match="fill"):
            C.epsilon_from_fill(bad)


@pytest.mark.parametrize("eps", [-0.9, -0.2, 0.3, 0.49, 0.8])
def test_occupied_area_against_grid_count(eps):
    # independent reference: count cells of a fine grid in the annulus below y = ε R_C
    n = 3000
    h = 2 * R_C / n
    x = -R_C + (np.arange(n) + 0.5) * h                          # cell centres
    X, Y = np.meshgrid(x, x)
    rho = np.hypot(X, Y)
    cell = h * h
    ref = np.count_nonzero((rho > R_S) & (rho < R_C) & (Y < eps * R_C)) * cell
    assert C.occupied_area(eps, R_S, R_C) == pytest.approx(ref, rel=2e-3)


def test_occupied_area_limits():
    assert C.occupied_area(1.0, R_S, R_C) == pytest.approx(math.pi * (R_C ** 2 - R_S ** 2), rel=1e-12)
    assert C.occupied_area(0.0, R_S, R_C) == pytest.approx(0.5 * math.pi * (R_C ** 2 - R_S ** 2), rel=1e-12)
    assert C.occupied_area(-1.0, R_S, R_C) == pytest.approx(0.0, abs=1e-15)


def test_screw_velocities_eq_2_3():
    w = 48 * 2 * math.pi / 60
    vz, vr = C.screw_velocities(w, PITCH, R_S, R_C)
    assert vz == pytest.approx(w * PITCH / (2 * math.pi))      # one pitch per turn
    assert vz * 60 / 48 == pytest.approx(PITCH)                 # 48 turns per minute advance 48 pitches
    assert vr == pytest.approx(w * (R_C + R_S) / 2)


def test_unwrapper_and_crossings_single_particle():
    L = 0.15
    un = C.Unwrapper(L)
    meter = C.ThroughputMeter([0.015, 0.045, 0.075, 0.105, 0.135], L)
    r = np.array([0.001])
    v = 0.02                                                    # m/s along +z, wraps once per 7.5 s
    ts = np.arange(0, 16.0, 0.05)
    for t in ts:
        z = np.mod(0.01 + v * t, L)
        meter.sample(t, np.array([7]), np.array([z]), r)
    # the unwrapped position is the straight line
    assert meter.unwrap.z[0] == pytest.approx(0.01 + v * ts[-1], abs=1e-12)
    vol = 4 / 3 * math.pi * r[0] ** 3
    # every plane crossed floor((z_end - z_p)/L) - floor((z_start - z_p)/L) times
    z_end = 0.01 + v * ts[-1]
    want = [math.floor((z_end - zp) / L) - math.floor((0.01 - zp) / L) for zp in meter.plane_z]
    got = np.asarray(meter.rates) * np.asarray(meter.dts)[:, None] / vol
    assert np.allclose(got.sum(0), want)
    assert un.L == L


def test_back_and_forth_cancels():
    L = 0.03
    meter = C.ThroughputMeter([0.015], L)
    r = np.array([0.001])
    for t, z in enumerate([0.014, 0.016, 0.014, 0.016, 0.014]):
        meter.sample(float(t), np.array([0]), np.array([z]), r)
    assert np.sum(np.asarray(meter.rates)[:, 0] * np.asarray(meter.dts)) == pytest.approx(0.0, abs=1e-20)


def test_throughput_equals_volume_flux_periodic():
    # random particles drifting with random speeds (forward and backward), shuffled id order at each sample:
    # averaged over planes spanning the box, the crossed volume equals Σ V_i Δz_i / L
    rng = np.random.default_rng(1)
    L, n = 0.15, 400
    z0 = rng.random(n) * L
    vz = rng.normal(0.01, 0.02, n)
    r = 0.001 * (1 + 0.1 * (2 * rng.random(n) - 1))
    ids = rng.permutation(n) + 100
    planes = (np.arange(5) + 0.5) * L / 5
    meter = C.ThroughputMeter(planes, L)
    T, dt = 10.0, 0.05
    for t in np.arange(0, T + 1e-9, dt):
        perm = rng.permutation(n)
        meter.sample(t, ids[perm], np.mod(z0 + vz * t, L)[perm], r[perm])
    vol = 4 / 3 * math.pi * r ** 3
    exact = np.sum(vol * vz) / L
    # plane-crossing mean vs exact flux: differ by the partial crossings at the ends, <= n V / (5 T) bound
    assert abs(meter.mean() - exact) <= vol.sum() / (5 * T) + 1e-18
    assert np.average(meter.flux, weights=meter.dts) == pytest.approx(exact, rel=1e-9)


def test_unwrapper_rejects_changed_ids():
    un = C.Unwrapper(0.03)
    un.update([1, 2], [0.0, 0.01])
    with pytest.raises(C.ConveyorError, match="ids changed"):
        un.update([1, 3], [0.0, 0.01])


def test_slice_levels_known_bed():
    # slices with a known highest particle on either side; lift side x < 0
    L, n = 0.15, 75
    rng = np.random.default_rng(3)
    k = np.arange(n)
    zc = (k + 0.5) * L / n
    top_l = 0.005 + 0.002 * np.sin(k)
    top_r = -0.004 + 0.001 * np.cos(k)
    pts = []
    for i in range(n):
        for side, top in ((-1, top_l[i]), (1, top_r[i])):
            pts.append([side * 0.008, top, zc[i]])
            for _ in range(5):                                   # lower particles in the same slice
                pts.append([side * (0.002 + 0.01 * rng.random()), top - 0.01 * rng.random() - 1e-4,
                            zc[i] + (rng.random() - 0.5) * L / n * 0.9])
    yl, yr = C.slice_levels(np.array(pts), 0.0, L, n, lift_side=-1.0)
    assert np.allclose(yl, top_l) and np.allclose(yr, top_r)
    yl2, yr2 = C.slice_levels(np.array(pts), 0.0, L, n, lift_side=1.0)
    assert np.allclose(yl2, top_r) and np.allclose(yr2, top_l)


def test_slice_levels_empty_side_is_nan():
    yl, yr = C.slice_levels(np.array([[-0.005, 0.0, 0.001]]), 0.0, 0.03, 3, -1.0)
    assert yl[0] == 0.0 and np.isnan(yl[1:]).all() and np.isnan(yr).all()


def test_window_mean_thesis_windows():
    wm = C.WindowMean(0.5, 0.0)
    for t in np.arange(0.05, 2.0 + 1e-9, 0.05):                # 10 snapshots per 0.5 s window
        wm.add(t, 1.0 + (t <= 1.0 + 1e-9))                      # 2 for the first two windows, 1 after
    w = wm.windows()
    assert len(w) == 4 and np.allclose(w, [2, 2, 1, 1])
    m, s = wm.result()
    assert m == pytest.approx(1.5) and s == pytest.approx(np.std([2, 2, 1, 1], ddof=1))


def test_velocity_means_rigid_rotation_and_drift():
    rng = np.random.default_rng(5)
    n = 2000
    rho = R_S + (R_C - R_S) * rng.random(n)
    phi = 2 * math.pi * rng.random(n)
    w, u = 5.0, 0.013
    v = np.stack([-w * rho * np.sin(phi), w * rho * np.cos(phi), np.full(n, u)], 1)
    vz, vr = C.velocity_means(v)
    assert vz == pytest.approx(u) and vr == pytest.approx(w * rho.mean())


def test_efficiency_of_a_plug_flow_bed():
    # a bed filling S(ε) at packing φ that moves as a plug at v_z^screw: η = φ and η/φ = 1 (eqs. 2.4-2.5)
    eps, phi, L = 0.2, 0.63, 0.15
    w = 40 * 2 * math.pi / 60
    vz, _ = C.screw_velocities(w, PITCH, R_S, R_C)
    rng = np.random.default_rng(7)
    r = 0.001
    vol1 = 4 / 3 * math.pi * r ** 3
    n = int(round(phi * C.occupied_area(eps, R_S, R_C) * L / vol1))
    z0 = rng.random(n) * L
    meter = C.ThroughputMeter((np.arange(5) + 0.5) * L / 5, L)
    T = 60.0                                                   # long enough that the end effects are small
    for t in np.arange(0.0, T + 1e-9, 0.5):
        meter.sample(t, np.arange(n), np.mod(z0 + vz * t, L), np.full(n, r))
    eta, eta_phi = C.efficiency(meter.mean(), eps, w, PITCH, R_S, R_C, phi)
    tol = n * vol1 / (5 * T) / (C.occupied_area(eps, R_S, R_C) * vz)   # partial-crossing bound
    assert eta == pytest.approx(phi, abs=tol + 1e-3)
    assert eta_phi == pytest.approx(1.0, abs=(tol + 1e-3) / phi)


def test_level_meter_rescales_by_casing_radius():
    class G:  # minimal geometry stand-in
        z0, L, R_C, lift_side = 0.0, 0.03, R_C, -1.0
    lm = C.LevelMeter(G, 15, 0.5, 0.0)
    pts = np.array([[-0.005, 0.5 * R_C, z] for z in np.linspace(0.001, 0.029, 15)]
                   + [[0.005, -0.2 * R_C, z] for z in np.linspace(0.001, 0.029, 15)])
    for t in np.arange(0.05, 1.0 + 1e-9, 0.05):
        lm.sample(t, pts)
    res = lm.result()
    assert res["h_L"] == pytest.approx(0.5) and res["h_R"] == pytest.approx(-0.2)


def test_settings_validation():
    C.ConveyorSettings().validate()
    with pytest.raises(C.ConveyorError, match="level_window"):
        C.ConveyorSettings(level_window=0.01, snapshot_interval=0.05).validate()
    with pytest.raises(C.ConveyorError, match="n_pitches"):
        C.ConveyorSettings(n_pitches=0).validate()
    with pytest.raises(C.ConveyorError, match="packing_fraction"):
        C.ConveyorSettings(packing_fraction=1.5).validate()


def test_cli_rejects_bad_input_before_running(tmp_path, scenes_dir, capsys):
    scene = str(scenes_dir / "conveyor_ch2.yaml")
    assert main(["conveyor", scene, "--out", str(tmp_path), "--fill", "1.5"]) == 2
    assert "fill" in capsys.readouterr().err
    assert main(["conveyor", scene, "--out", str(tmp_path), "--fill", "0.5", "--shaft-radius", "0.02"]) == 2
    assert "shaft_radius" in capsys.readouterr().err
    assert main(["conveyor", scene, "--out", str(tmp_path), "--fill", "0.5", "--gather-time", "0.1"]) == 2
    assert "gather_time" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())                         # nothing was settled or written


def test_json_writer_is_atomic_and_maps_nan_to_null(tmp_path):
    import json
    p = C.write_json(tmp_path / "a" / "p.json", {"x": 1.0, "h_ratio": float("nan"), "l": [float("inf"), 2.0]})
    assert json.loads(p.read_text()) == {"x": 1.0, "h_ratio": None, "l": [None, 2.0]}
    assert [f.name for f in p.parent.iterdir()] == ["p.json"]
