"""Diagnostics against signals with known answers."""
import math

import numpy as np
import pytest

from coarse_grain.diagnostics import (DiagnosticsError, cylindrical_profiles, dominant_period, plane_time_series,
                                      throughput_deviation)


@pytest.mark.parametrize("sense,expected", [(-1.0, -math.pi / 2), (1.0, math.pi / 2)])
def test_fft_period_and_phase_of_a_swirl(sense, expected):
    # particle angle θ = θ0 + sense·ω t: sense −1 is clockwise seen from +z (flow towards the viewer)
    T, dt = 1.25, 0.01
    t = 23.75 + np.arange(625) * dt
    w = 2 * math.pi / T
    rng = np.random.default_rng(1)
    th = 0.4 + sense * w * t
    vx = -sense * w * np.sin(th) + 0.3 * rng.normal(size=t.size) + 0.01
    vy = sense * w * np.cos(th) + 0.3 * rng.normal(size=t.size)
    d = dominant_period(t, vx, vy)
    assert d["period"] == pytest.approx(T, rel=0.01)
    assert d["phase_difference"] == pytest.approx(expected, abs=0.1)


def test_fft_needs_uniform_sampling():
    t = np.r_[np.arange(10) * 0.01, 0.5]
    with pytest.raises(DiagnosticsError, match="uniformly"):
        dominant_period(t, np.sin(t))


def test_throughput_deviation_eq_3_9():
    t = np.arange(100) * 0.1
    q = np.c_[np.full(100, 2e-6), 1e-6 * (1 + 0.5 * (t < 3))]
    d = throughput_deviation(t, q, window=(5.0, 9.9))
    assert np.allclose(d["steady"], [2e-6, 1e-6])
    assert np.allclose(d["deviation"][:, 0], 0) and np.allclose(d["deviation"][t < 3, 1], 0.5)
    assert np.allclose(throughput_deviation(t, -q, window=(5.0, 9.9))["deviation"], d["deviation"])
    with pytest.raises(DiagnosticsError, match="non-zero mean flow"):
        throughput_deviation(t, 0 * q, window=(5.0, 9.9), plane_z=[0.12, 0.15])
    with pytest.raises(DiagnosticsError, match="no throughput sample"):
        throughput_deviation(t, q, window=(50.0, 60.0))


@pytest.mark.parametrize("rotation,sign", [("clockwise", 1.0), ("counterclockwise", -1.0)])
def test_cylindrical_components_sign_convention(rotation, sign):
    # rigid clockwise rotation seen from +z: v = (ω y, −ω x), so v_x y − v_y x = ω r² > 0 (eq. 3.12)
    rng = np.random.default_rng(0)
    n, om = 500, 3.0
    r = rng.uniform(0.01, 0.02, n); th = rng.uniform(0, 2 * math.pi, n)
    pos = np.c_[r * np.cos(th), r * np.sin(th), rng.uniform(0, 0.1, n)]
    vel = np.c_[om * pos[:, 1] + 0.1 * pos[:, 0] / r, -om * pos[:, 0] + 0.1 * pos[:, 1] / r, np.full(n, 0.02)]
    m = np.ones(n)
    p = cylindrical_profiles([(0.0, {"position": pos, "velocity": vel, "mass": m})], np.linspace(0, 0.1, 5),
                             rotation=rotation)
    for b in range(4):
        sel = (pos[:, 2] >= p["z_edges"][b]) & (pos[:, 2] < p["z_edges"][b + 1])
        assert p["v_phi"][b] == pytest.approx(sign * om * r[sel].mean(), rel=1e-12)
        assert p["v_r"][b] == pytest.approx(0.1, rel=1e-12)
        assert p["v_z"][b] == pytest.approx(0.02, rel=1e-12)
    with pytest.raises(DiagnosticsError, match="rotation"):
        cylindrical_profiles([], [0, 1], rotation="left")


def test_plane_time_series_mass_weighted():
    pos = np.array([[0, 0, 0.15], [0, 0, 0.1505], [0, 0, 0.2]])
    vel = np.array([[1.0, 0, 0], [4.0, 0, 0], [100.0, 0, 0]])
    m = np.array([1.0, 3.0, 1.0])
    ts = plane_time_series([(0.0, {"position": pos, "velocity": vel, "mass": m})], [0.15, 0.3], 0.001)
    assert ts["velocity"][0, 0, 0] == pytest.approx((1 + 12) / 4)
    assert ts["count"][0].tolist() == [2, 0] and ts["velocity"][0, 1].tolist() == [0, 0, 0]
