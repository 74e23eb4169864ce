"""Side-to-side difference of the ribbon: the first harmonic of A − B and its verdict against the noise band."""
import math

import numpy as np
import pytest

from fem.side_to_side import first_harmonic, lag, side_to_side, verdict

T = 1.25
t = np.arange(1, 25) * T / 24 + 5 * T


def test_first_harmonic_recovers_a_known_sinusoid():
    y = 0.6 + 0.02 * np.sin(2 * np.pi * t / T + 0.7)
    m, a, p = first_harmonic(t, y, T)
    assert (m, a, p) == pytest.approx((0.6, 0.02, 0.7), abs=1e-12)


def replicates(base, noise, G=4, seed=1):
    rng = np.random.default_rng(seed)
    return [base + noise * rng.standard_normal() * np.sin(2 * np.pi * t / T + rng.uniform(0, 2 * np.pi))
            for _ in range(G)]


def test_a_side_to_side_pattern_above_the_noise_is_resolved():
    a = 0.62 + 0.03 * np.sin(2 * np.pi * t / T)
    b = 0.60 - 0.03 * np.sin(2 * np.pi * t / T)
    rec = side_to_side(t, a, b, T, replicates(a, 1e-3), replicates(b, 1e-3, seed=2))
    assert rec["amplitude"] == pytest.approx(0.06) and rec["mean_difference"] == pytest.approx(0.02)
    assert rec["amplitude_resolved"] and rec["mean_resolved"] and verdict(rec) == "resolved"


def test_a_uniform_ribbon_is_not_resolved():
    a = 0.60 + 1e-4 * np.sin(2 * np.pi * t / T)
    rec = side_to_side(t, a, a.copy(), T, replicates(a, 2e-3), replicates(a, 2e-3, seed=3))
    assert not rec["amplitude_resolved"] and verdict(rec) == "not resolved"


def test_without_a_noise_band_nothing_is_claimed():
    rec = side_to_side(t, t * 0 + 1, t * 0, T)
    assert rec["amplitude_resolved"] is None and verdict(rec) == "no noise band"


def test_lag_of_a_delayed_copy():
    tau = 0.3
    _, _, p_in = first_harmonic(t, np.sin(2 * np.pi * t / T + 0.4), T)
    _, _, p_gap = first_harmonic(t, np.sin(2 * np.pi * (t - tau) / T + 0.4), T)
    assert lag(p_in, p_gap, T) == pytest.approx(tau)
    assert 0 <= lag(p_in, p_gap + 2 * math.pi, T) < T


def test_noise_alone_is_not_a_pattern():
    """Replicates that scatter around the estimate by as much as its harmonic: the amplitude is positive (a
    modulus always is) but not resolved — the test is on the components, not on A₁."""
    rng = np.random.default_rng(7)
    false = 0
    for k in range(200):
        reps = [0.6 + 0.01 * rng.standard_normal() * np.sin(2 * np.pi * t / T + rng.uniform(0, 2 * np.pi))
                for _ in range(4)]
        a = np.mean(reps, axis=0) + 0.005 * rng.standard_normal() * np.sin(2 * np.pi * t / T + 1.0)
        rec = side_to_side(t, a, 0 * a, T, reps, [0 * a] * 4)
        false += rec["amplitude_resolved"]
    assert rec["amplitude"] > 0 and false / 200 < 0.2
