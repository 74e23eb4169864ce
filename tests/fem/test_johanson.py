"""Johanson (1965) rolling theory: gradients, profiles, limits and the DPC-derived inputs."""

import math

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp

from fem.dpc import load_table
from fem.johanson import (JohansonInputError, K_from_die_curve, delta_from_beta, johanson_inputs_from_dpc,
                          johanson_nu, johanson_rolling, nip_angle, nip_gradient, nip_pressure, roll_force_torque,
                          slip_gradient, slip_pressure)
from fem.material.die import die_compaction_curve

D, S, W = 0.10, 0.002, 0.038  # Komarek B050H rolls (thesis 3.2.4)
K, DELTA, PHI_W = 4.0, math.radians(50.0), math.atan(0.4)


def test_nip_profile_integrates_back_to_gradient_equation():
    alpha = nip_angle(K, DELTA, PHI_W, D, S)
    th = np.linspace(0.05 * alpha, 0.95 * alpha, 25)
    h = 1e-6
    s_p, s_m = nip_pressure(th + h, alpha, 1e5, K, D, S), nip_pressure(th - h, alpha, 1e5, K, D, S)
    dsig_dtheta = (s_p - s_m) / (2 * h)
    dsig_dx = -dsig_dtheta / (0.5 * D * np.cos(th))  # x points down to the gap: dx = -(D/2) cos(theta) dtheta
    np.testing.assert_allclose(dsig_dx / nip_pressure(th, alpha, 1e5, K, D, S), nip_gradient(th, K, D, S),
                               rtol=1e-7)


def test_slip_profile_matches_numerical_ode_solution():
    nu = johanson_nu(DELTA, PHI_W)
    th_f = 0.5 * math.pi - nu
    rhs = lambda t, y: [-0.5 * D * math.cos(t) * float(slip_gradient(t, DELTA, PHI_W, D, S)) * y[0]]  # noqa: E731
    th = np.linspace(th_f, 0.02, 30)
    sol = solve_ivp(rhs, (th_f, th[-1]), [2.0e4], t_eval=th, rtol=1e-11, atol=1e-6, method="DOP853")
    np.testing.assert_allclose(slip_pressure(th, th_f, 2.0e4, DELTA, PHI_W, D, S), sol.y[0], rtol=1e-8)


def test_nip_angle_balances_gradients_and_orders_regions():
    alpha = nip_angle(K, DELTA, PHI_W, D, S)
    assert 0.0 < alpha < 0.5 * math.pi - johanson_nu(DELTA, PHI_W)
    assert nip_gradient(alpha, K, D, S) == pytest.approx(float(slip_gradient(alpha, DELTA, PHI_W, D, S)), rel=1e-9)
    below = np.linspace(0.01, 0.99, 50) * alpha  # nip region: compressibility gradient below the slip gradient
    assert np.all(nip_gradient(below, K, D, S) < slip_gradient(below, DELTA, PHI_W, D, S))


def test_incompressible_limit_K_to_infinity():
    """Small-theta expansion: K (2 cos t - 1 - S/D) tan t / cos t ~ K (1 - S/D) t, slip numerator -> its t = 0 value,
    so K alpha -> 4 (pi/2 - nu) tan(delta) / ((1 - S/D) (cot(A0 - mu) - cot(A0 + mu))), A0 = (nu + pi/2)/2; and the
    peak-to-nip pressure ratio -> 1 (exponent K alpha^2 (D/S - 1)/2 -> 0)."""
    nu = johanson_nu(DELTA, PHI_W)
    mu = math.pi / 4 - DELTA / 2
    A0 = (nu + math.pi / 2) / 2
    cot = lambda z: 1 / math.tan(z)  # noqa: E731
    c = 4 * (math.pi / 2 - nu) * math.tan(DELTA) / ((1 - S / D) * (cot(A0 - mu) - cot(A0 + mu)))
    Ks = [1e3, 1e4, 1e5]
    errs = [abs(k * nip_angle(k, DELTA, PHI_W, D, S) / c - 1) for k in Ks]
    assert errs[-1] < 1e-3 and errs[0] > errs[1] > errs[2]
    for k in (1e5, 1e7):
        r = johanson_rolling(k, DELTA, PHI_W, D, S, W, 1e5)
        expo = k * r.nip_angle**2 * (D / S - 1) / 2
        assert math.log(r.peak_pressure / r.sigma_alpha) == pytest.approx(expo, rel=1e-2)
    assert expo < 1e-4


def test_nip_angle_trends_reported_by_johanson():
    a = lambda k, d, w: nip_angle(k, math.radians(d), math.radians(w), D, S)  # noqa: E731
    assert a(3, 50, 20) > a(6, 50, 20) > a(12, 50, 20)  # decreases with K
    assert a(6, 40, 20) < a(6, 50, 20) < a(6, 60, 20)  # increases with delta
    assert a(6, 50, 10) < a(6, 50, 20) < a(6, 50, 30)  # increases with phi_w


def test_force_torque_closed_forms_and_factors():
    alpha, sig = 0.3, 2.0e5
    F, T = roll_force_torque(alpha, sig, 0.0, D, S, W)  # K = 0: uniform pressure sigma_alpha
    assert F == pytest.approx(W * D / 2 * sig * math.sin(alpha), rel=1e-13)
    assert T == pytest.approx(W * (D / 2) ** 2 * sig * (1 - math.cos(alpha)), rel=1e-13)
    r = johanson_rolling(K, DELTA, PHI_W, D, S, W, 1e5)
    g = lambda t: (S / D / ((1 + S / D - math.cos(t)) * math.cos(t))) ** K  # noqa: E731
    Ff = quad(lambda t: g(t) * math.cos(t), 0, r.nip_angle, epsabs=0, epsrel=1e-12)[0]
    Tf = quad(lambda t: g(t) * math.sin(t), 0, r.nip_angle, epsabs=0, epsrel=1e-12)[0]
    assert r.roll_force == pytest.approx(r.peak_pressure * W * D * Ff / 2, rel=1e-10)
    assert r.roll_torque == pytest.approx(r.peak_pressure * W * D**2 * Tf / 4, rel=1e-10)
    s_max = r.sigma_alpha * ((1 + S / D - math.cos(r.nip_angle)) * math.cos(r.nip_angle) / (S / D)) ** K
    assert r.peak_pressure == pytest.approx(s_max, rel=1e-13)


def test_feed_angle_option_continuous_at_nip():
    nu = johanson_nu(DELTA, PHI_W)
    r = johanson_rolling(K, DELTA, PHI_W, D, S, W, 3e4, feed_angle=0.5 * math.pi - nu)
    assert np.all(np.diff(r.theta) < 0) and np.all(np.diff(r.pressure) > 0)
    assert r.sigma_alpha > 3e4
    i = np.argmin(np.abs(r.theta - r.nip_angle))
    assert r.pressure[i] == pytest.approx(r.sigma_alpha, rel=1e-12)


def test_delta_from_beta_is_the_mohr_coulomb_tangent():
    beta = math.radians(60.0)
    p = 1.0e6
    q = p * math.tan(beta)  # on the cohesionless shear line, triaxial compression: s1 = p + 2q/3, s3 = p - q/3
    s1, s3 = p + 2 * q / 3, p - q / 3
    assert float(delta_from_beta(beta)) == pytest.approx(math.asin((s1 - s3) / (s1 + s3)), rel=1e-14)
    assert float(delta_from_beta(beta, d=1e5, p=p)) > float(delta_from_beta(beta))
    with pytest.raises(JohansonInputError, match="shear-line slope"):
        delta_from_beta(math.radians(75.0))


def test_K_from_die_curve_is_the_log_slope():
    rho = np.array([0.60, 0.60 * 1.001])
    c = die_compaction_curve(rho)
    local = math.log(c.axial_stress[1] / c.axial_stress[0]) / math.log(rho[1] / rho[0])
    assert K_from_die_curve(0.60, 0.60 * 1.001, n=50) == pytest.approx(local, rel=1e-3)
    inp = johanson_inputs_from_dpc()
    assert 2.0 < inp["K"] < 8.0 and 0 < inp["phi_w"] < inp["delta"]


def test_bad_inputs_name_the_parameter():
    with pytest.raises(JohansonInputError, match="phi_w"):
        johanson_nu(math.radians(30), math.radians(40))
    with pytest.raises(JohansonInputError, match="S ="):
        nip_angle(K, DELTA, PHI_W, D, -1.0)
    with pytest.raises(JohansonInputError, match="feed_angle"):
        johanson_rolling(K, DELTA, PHI_W, D, S, W, 1e5, feed_angle=0.01)
    with pytest.raises(JohansonInputError, match="no nip angle"):
        nip_angle(1e-3, DELTA, PHI_W, D, S)


def test_nip_density_is_mass_conservation_without_slip():
    from fem.johanson import nip_density

    alpha, th = 0.3, np.linspace(0.0, 0.3, 7)
    rho = nip_density(th, alpha, 0.3, D, S)
    # mass flux per unit width through the roll-angle slab: rho * gap(theta) * cos(theta) = const
    flux = rho * (S + D * (1 - np.cos(th))) * np.cos(th)
    np.testing.assert_allclose(flux, flux[-1], rtol=1e-14)
    # J2 is this density ratio to the power K
    np.testing.assert_allclose(nip_pressure(th, alpha, 1.0, K, D, S), (rho / 0.3) ** K, rtol=1e-13)


def test_johanson_for_dpc_is_self_consistent():
    from fem.johanson import johanson_for_dpc, nip_density

    res, info = johanson_for_dpc(D, S, W, 1.0e5, K_method="secant", anchor="die")
    assert not info["gap_density_clamped"]
    assert info["rho_alpha"] == 0.3  # feed pressure below the die curve's first point
    assert float(nip_density(0.0, res.nip_angle, 0.3, D, S)) == pytest.approx(info["rho_gap"], abs=1e-8)
    # the secant power law passes through the die curve at both ends: peak pressure = DPC die stress at rho_gap
    assert res.peak_pressure == pytest.approx(info["sigma_die_gap"], rel=1e-6)
    assert res.sigma_alpha == pytest.approx(float(die_compaction_curve(0.3).axial_stress), rel=1e-12)


def test_johanson_feed_of_a_domain_reaching_above_the_slip_region_top_angle():
    """The full verification domain starts at 36.9°, above Johanson's top angle π/2 − ν (24.3° for MCC, μ = 0.4),
    where johanson_rolling refuses a feed: the feed moves down to π/2 − ν, at the FEM pressure interpolated there;
    a domain below it is fed at its own top angle."""
    from fem.johanson import johanson_nu, johanson_rolling
    from fem.verify import johanson_feed
    delta, phi_w = math.radians(55.4), math.atan(0.4)
    top = 0.5 * math.pi - johanson_nu(delta, phi_w)
    th = np.linspace(0.0, math.radians(36.9), 50)
    p = 1e6 * (1.0 + th)                                   # linear in θ: interpolation is exact
    th_f, p_f = johanson_feed(th, p, delta, phi_w)
    assert th_f < top and th_f == pytest.approx(top, abs=1e-8) and p_f == pytest.approx(1e6 * (1.0 + th_f), rel=1e-12)
    johanson_rolling(3.9, delta, phi_w, 0.1, 0.002, 0.038, p_f, feed_angle=th_f)      # accepted
    with pytest.raises(JohansonInputError, match="theta_feed"):
        johanson_rolling(3.9, delta, phi_w, 0.1, 0.002, 0.038, p_f, feed_angle=float(th[-1]))
    th_q = np.linspace(0.0, math.radians(23.6), 40)         # the quick domain: its own top angle
    assert johanson_feed(th_q, 1e6 * (1.0 + th_q), delta, phi_w) == (pytest.approx(th_q[-1]),
                                                                     pytest.approx(1e6 * (1.0 + th_q[-1])))


def test_delta_is_taken_in_the_slip_region_by_default():
    """δ acts only in Johanson's slip region (J1 and ν), where his powder stays at ρ_α: by default δ comes from
    β(ρ_α), not from the mean of β over the nip region's densities; "mean" keeps the older choice."""
    from fem.johanson import johanson_for_dpc

    tables = load_table()
    assert tables.rho_dpc[0] == pytest.approx(0.30)
    beta_lo = float(tables.beta[0])
    slip = johanson_inputs_from_dpc(0.30, 0.80)
    mean = johanson_inputs_from_dpc(0.30, 0.80, delta_at="mean")
    assert slip["delta"] == pytest.approx(float(delta_from_beta(beta_lo)), rel=1e-14)
    rho = np.exp(np.linspace(math.log(0.30), math.log(0.80), 200))
    beta_mean = float(np.mean(np.interp(rho, tables.rho_dpc, tables.beta)))
    assert mean["delta"] == pytest.approx(float(delta_from_beta(beta_mean)), rel=1e-14)
    assert slip["K"] == mean["K"] and slip["beta_mean"] == mean["beta_mean"]
    res, info = johanson_for_dpc(D, S, W, 1.0, rho_feed=0.30)
    assert info["delta"] == pytest.approx(slip["delta"], rel=1e-14) and info["delta_at"] == "slip"
    # a smaller δ flattens the slip gradient (J1): the nip angle moves towards the gap
    res_mean, _ = johanson_for_dpc(D, S, W, 1.0, rho_feed=0.30, delta_at="mean")
    assert res.nip_angle < res_mean.nip_angle
    with pytest.raises(JohansonInputError, match="delta_at"):
        johanson_inputs_from_dpc(delta_at="gap")
