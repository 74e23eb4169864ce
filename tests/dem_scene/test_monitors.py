"""Crossing counter (exact signed volumes on synthetic trajectories) and the steady-state detector (eq. 3.9)."""
import math

import numpy as np
import pytest

from dem.scenes.monitors import CrossingCounter, SteadyStateDetector, period_mean, sigma_series

PLANES = [0.0, 1.0, 2.0]


def vol(r):
    return 4.0 / 3.0 * math.pi * r ** 3


def test_forward_backward_and_multi_plane_crossings_are_signed_and_exact():
    c = CrossingCounter(PLANES)
    ids = np.array([0, 1, 2])
    r = np.array([0.1, 0.2, 0.3])
    c.insert(ids, [-0.5, 0.5, 1.5], r)
    # particle 0 jumps over two planes forward, 1 goes back over plane 0, 2 stays between planes 1 and 2
    d = c.sample(ids, [1.5, -0.1, 1.9])
    assert d == pytest.approx([vol(0.1) - vol(0.2), vol(0.1), 0.0])
    # 0 goes back and forth between samples (net zero), 1 goes forward again
    d = c.sample(ids, [1.5, 0.1, 1.9])
    assert d == pytest.approx([vol(0.2), 0.0, 0.0])


def test_inserted_and_removed_particles_count_from_their_entry_and_exit_points():
    c = CrossingCounter(PLANES)
    c.insert([5], [0.5], [0.1])
    c.sample([5], [0.5])
    c.remove([5], [2.5])                     # leaves past the last plane: crosses planes 1 and 2
    c.insert([6], [1.5], [0.2])              # appears between planes 1 and 2: crosses nothing
    d = c.sample([6], [1.5])
    assert d == pytest.approx([0.0, vol(0.1), vol(0.1)])
    assert c.total == pytest.approx([0.0, vol(0.1), vol(0.1)])


def test_net_volume_equals_the_difference_of_volumes_on_either_side():
    """Conservation: the total signed volume through plane j equals the change of the volume beyond it."""
    rng = np.random.default_rng(3)
    n = 200
    ids = np.arange(n)
    r = rng.uniform(0.05, 0.1, n)
    z = rng.uniform(-1, 3, n)
    c = CrossingCounter(PLANES)
    c.insert(ids, z, r)
    z0 = z.copy()
    total = np.zeros(3)
    for _ in range(50):
        z = z + rng.normal(0.02, 0.3, n)
        total += c.sample(ids, z)
    v = vol(r)
    for j, p in enumerate(PLANES):
        assert total[j] == pytest.approx(v[z > p].sum() - v[z0 > p].sum(), abs=1e-12)


def test_unknown_particles_are_refused():
    c = CrossingCounter(PLANES)
    with pytest.raises(KeyError):
        c.sample([3], [0.0])
    with pytest.raises(ValueError):
        CrossingCounter([1.0, 0.5])


def test_period_mean_of_a_periodic_signal_is_its_mean():
    T = 0.5
    t = np.arange(1, 401) * 0.01
    v = 3.0 + np.sin(2 * np.pi * t / T)
    m = period_mean(t, v, T)
    assert np.allclose(m[60:], 3.0, atol=1e-9)


def _series(t, tau, rng, noise=0.02, mean=1e-6, T=0.5):
    return mean * (1 - np.exp(-t / tau))[:, None] * (1 + 0.3 * np.sin(2 * np.pi * t / T))[:, None] \
        * (1 + noise * rng.standard_normal((len(t), 4)))


def test_detector_finds_steady_state_of_a_relaxing_series_and_not_before():
    rng = np.random.default_rng(1)
    T, dt, tau = 0.5, 0.01, 0.4
    t = np.arange(1, 1001) * dt
    rates = _series(t, tau, rng)
    det = SteadyStateDetector(T, 2 * T, 0.05)
    t_hit = next((tt for tt, rr in zip(t, rates) if det.add(tt, rr)), None)
    assert t_hit is not None
    # exponential approach: the period mean is within 5 % of the plateau once exp(-t/τ) << 0.05; the window
    # (2 T) must fit after it. The criterion cannot hold before W + T and must hold by ~ τ ln(1/0.05) + W + T
    assert 3 * T - 1e-9 <= t_hit <= tau * math.log(1 / 0.05) + 3 * T + 0.2


def test_detector_refuses_a_drifting_series():
    rng = np.random.default_rng(2)
    t = np.arange(1, 1001) * 0.01
    rates = (1e-6 * (1 + 0.5 * t))[:, None] * np.ones((1, 4)) * (1 + 0.01 * rng.standard_normal((1000, 4)))
    det = SteadyStateDetector(0.5, 1.0, 0.05)
    assert not any(det.add(tt, rr) for tt, rr in zip(t, rates))
    assert det.last_sigma.max() > 0.05


def test_sigma_series_vanishes_for_a_steady_periodic_flow():
    t = np.arange(1, 501) * 0.01
    rate = (2e-6 * (1 + 0.5 * np.sin(2 * np.pi * t / 0.5)))[:, None] * np.ones((1, 3))
    s = sigma_series(t, rate, 0.5, 1.0)
    assert np.nanmax(s[100:]) < 1e-3
