"""The harmonic phase average (coarse_grain/harmonic.py) against known signals in correlated noise."""
import math

import numpy as np
import pytest

from coarse_grain.harmonic import (HarmonicError, benjamini_hochberg, cross_validate_order, harmonic_fit,
                                   linearised_velocity, nyquist_order)

T_S = 1.25
OMEGA = 2 * math.pi / T_S
DT = 0.01


def ar1(rng, n, phi, size=()):
    """AR(1) noise of unit marginal variance, correlation time ~ 1/(1 − φ) samples."""
    w = rng.normal(size=(n,) + size) * math.sqrt(1 - phi ** 2)
    e = np.empty_like(w)
    e[0] = rng.normal(size=size)
    for i in range(1, n):
        e[i] = phi * e[i - 1] + w[i]
    return e


def test_noiseless_signal_is_recovered_exactly_and_evaluates_at_any_time():
    t = 3.0 + np.arange(250) * DT
    y = 2.0 + 0.5 * np.cos(OMEGA * (t - 3.0) - 0.7) + 0.1 * np.sin(2 * OMEGA * (t - 3.0))
    f = harmonic_fit(t, y, omega=OMEGA, order=2, t_ref=3.0)
    assert f.coef[0] == pytest.approx(2.0, abs=1e-12)
    assert f.amplitude(1) == pytest.approx(0.5, abs=1e-12)
    assert f.phase(1) == pytest.approx(0.7, abs=1e-12)
    assert f.amplitude(2) == pytest.approx(0.1, abs=1e-12)
    tt = np.array([3.0037, 4.5, 9.123])  # off the snapshot grid, outside the window
    truth = 2.0 + 0.5 * np.cos(OMEGA * (tt - 3.0) - 0.7) + 0.1 * np.sin(2 * OMEGA * (tt - 3.0))
    np.testing.assert_allclose(f.evaluate(tt), truth, atol=1e-12)


@pytest.mark.parametrize("n_periods,phi", [(2, 0.8), (6, 0.6)])
def test_95_percent_intervals_cover_the_truth_in_90_to_99_percent_of_draws(n_periods, phi):
    rng = np.random.default_rng(20261224 + n_periods)
    n = int(round(n_periods * T_S / DT))
    t = np.arange(n) * DT
    a1, b1 = 0.3, -0.2
    draws = 300
    hits_a = hits_amp = hits_phase = 0
    for _ in range(draws):
        y = 1.0 + a1 * np.cos(OMEGA * t) + b1 * np.sin(OMEGA * t) + 0.4 * ar1(rng, n, phi)
        f = harmonic_fit(t, y, omega=OMEGA, order=2)
        hw = f.interval(0.95)
        hits_a += abs(f.coef[1] - a1) <= hw[1]
        hits_amp += abs(f.amplitude(1) - math.hypot(a1, b1)) <= f.amplitude_interval(1)
        dphi = (f.phase(1) - math.atan2(b1, a1) + math.pi) % (2 * math.pi) - math.pi
        hits_phase += abs(dphi) <= f.phase_interval(1)
    for name, hits in (("a_1", hits_a), ("amplitude", hits_amp), ("phase", hits_phase)):
        assert 0.90 <= hits / draws <= 0.99, f"{name}: coverage {hits / draws:.3f}"


def test_without_signal_the_test_reports_not_resolved_at_the_stated_rate():
    rng = np.random.default_rng(7)
    n = 250
    t = np.arange(n) * DT
    y = 1.0 + 0.4 * ar1(rng, n, 0.8, size=(400,))   # 400 independent noise series, no screw signal
    f = harmonic_fit(t, y, omega=OMEGA, order=1)
    rate = float(np.mean(f.p_value(1) < 0.05))
    assert 0.02 <= rate <= 0.10, rate
    # and a clear signal in the same noise is resolved
    y2 = y + 1.0 * np.cos(OMEGA * t)[:, None]
    assert np.mean(harmonic_fit(t, y2, omega=OMEGA, order=1).p_value(1) < 0.05) > 0.95


def test_naive_bins_are_noisier_than_the_fit_for_the_same_data():
    """Two periods: a 125-bin average holds 2 snapshots a bin; the fit uses all 250."""
    rng = np.random.default_rng(3)
    n = 250
    t = np.arange(n) * DT
    truth = 1.0 + 0.3 * np.cos(OMEGA * t)
    y = truth[:, None] + 0.4 * ar1(rng, n, 0.7, size=(200,))
    fit = harmonic_fit(t, y, omega=OMEGA, order=1).evaluate(t[:125])
    bins = 0.5 * (y[:125] + y[125:])
    err_fit = np.sqrt(np.mean((fit - truth[:125, None]) ** 2))
    err_bin = np.sqrt(np.mean((bins - truth[:125, None]) ** 2))
    assert err_fit < 0.5 * err_bin


def test_trend_is_absorbed_and_the_periodic_part_is_evaluated_at_mid_window():
    t = np.arange(500) * DT
    y = 1.0 + 0.2 * (t - t.mean()) + 0.3 * np.sin(OMEGA * t)
    f = harmonic_fit(t, y, omega=OMEGA, order=1, trend=True)
    assert f.coef[-1] == pytest.approx(0.2, abs=1e-10)
    assert f.coef[0] == pytest.approx(1.0, abs=1e-10)
    assert f.evaluate(0.25) == pytest.approx(1.0 + 0.3 * np.sin(OMEGA * 0.25), abs=1e-10)


def test_refusals_short_window_and_nyquist():
    t = np.arange(200) * DT   # 1.6 periods
    with pytest.raises(HarmonicError, match="at least 2 periods"):
        harmonic_fit(t, np.zeros(200), omega=OMEGA, order=1)
    t = np.arange(20) * 0.25   # 5 s at 0.25 s spacing: T_S/(2 dt) = 2.5
    assert nyquist_order(T_S, 0.25) == 2
    with pytest.raises(HarmonicError, match="Nyquist"):
        harmonic_fit(t, np.zeros(20), omega=OMEGA, order=3)
    with pytest.raises(HarmonicError, match="order"):
        harmonic_fit(np.arange(250) * DT, np.zeros(250), omega=OMEGA, order=0)


def test_cross_validation_picks_the_order_of_the_signal():
    rng = np.random.default_rng(11)
    t = np.arange(750) * DT
    y = (1 + 0.5 * np.cos(OMEGA * t) + 0.3 * np.sin(2 * OMEGA * t))[:, None] + 0.2 * rng.normal(size=(750, 20))
    cv = cross_validate_order(t, y, omega=OMEGA, orders=(1, 2, 3, 4, 5))
    assert cv["orders"][0] == 0 and cv["best"] == 2
    flat = cross_validate_order(t, 0.2 * rng.normal(size=(750, 20)), omega=OMEGA, orders=(1, 2, 3))
    assert flat["best"] in (0, 1)


def test_linearised_velocity_has_the_harmonic_of_p_over_rho_to_first_order():
    t = np.arange(250) * DT
    rho = 800.0 * (1 + 0.05 * np.cos(OMEGA * t))
    v = 0.01 * (1 + 0.2 * np.sin(OMEGA * t))
    p = np.zeros((250, 1, 1, 3))
    p[:, 0, 0, 2] = rho * v
    R = rho.reshape(250, 1, 1)
    fr = harmonic_fit(t, R, omega=OMEGA, order=1)
    fp = harmonic_fit(t, p, omega=OMEGA, order=1)
    g, valid = linearised_velocity(t, R, p, fr.coef[0], fp.coef[0], threshold=78.0)
    fv = harmonic_fit(t, g, omega=OMEGA, order=1)
    assert valid.all()
    assert fv.coef[2, 0, 0, 2] == pytest.approx(0.002, rel=0.01)   # b_1 of v_z
    assert fv.coef[1, 0, 0, 2] == pytest.approx(0.0, abs=2e-5)     # no cosine part in v to first order


def test_benjamini_hochberg_controls_the_false_share():
    rng = np.random.default_rng(5)
    p = np.concatenate([rng.uniform(size=900), rng.uniform(0, 1e-4, size=100)])
    sig = benjamini_hochberg(p, 0.05)
    false = sig[:900].sum()
    assert sig[900:].all() and false / max(sig.sum(), 1) <= 0.1


def test_group_jackknife_of_a_mean_covers_like_the_classic_interval():
    """The delete-a-group replicates give the jackknife SE of the mean: 95 % t_{G−1} intervals cover the truth."""
    from scipy import stats

    from coarse_grain.harmonic import group_replicates
    rng = np.random.default_rng(9)
    n, G = 250, 4
    t = np.arange(n) * DT
    draws = 400
    y = 1.0 + 0.3 * np.cos(OMEGA * t)[:, None] + 0.4 * ar1(rng, n, 0.7, size=(draws,))
    full = harmonic_fit(t, y, omega=OMEGA, order=1).coef[0]
    reps = group_replicates(t, y, omega=OMEGA, order=1, groups=G)[:, 0]       # (G, draws) replicate means
    assert reps.shape == (G, draws)
    d = reps - reps.mean(axis=0)
    se = np.sqrt((G - 1) / G * np.sum(d * d, axis=0))
    cover = np.mean(np.abs(full - 1.0) <= stats.t.ppf(0.975, G - 1) * se)
    assert 0.90 <= cover <= 0.99, cover
    with pytest.raises(HarmonicError, match="groups"):
        group_replicates(t, y, omega=OMEGA, order=1, groups=1)
