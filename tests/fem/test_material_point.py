"""DPC surfaces, the flow-stress map and the die reference: the verification cases plus properties of the theory."""

import math

import numpy as np
import pytest

from fem.dpc import (CAP, SHEAR, TRANSITION, MaterialInputError, apex_pressure, cap_surface_Fc, dpc_parameters,
                     flow_direction, load_table, region, stress_from_rate, stress_invariants, surface_point, surface_q,
                     transition_tangent_point, yield_function)
from fem.material import compare_die_curve
from fem.material.die import density_at_axial_stress, die_compaction_curve
from fem.verify_material import run_cases

T = load_table()
CASES = run_cases(quick=True)


@pytest.mark.parametrize("case", CASES, ids=[c["name"] for c in CASES])
def test_verification_case(case):
    assert set(case) == {"name", "quantity", "unit", "expected", "measured", "rel_error", "tolerance", "passed",
                         "parameters"}
    assert case["passed"], case


def test_required_case_names_present():
    names = {c["name"] for c in CASES}
    assert {"dpc_hydrostatic_yield", "dpc_shear_yield", "dpc_cap_transition_continuity",
            "flow_stress_surface_residual", "die_reference_self_consistency"} <= names


def test_invariants_of_uniaxial_and_hydrostatic_stress():
    s = np.diag([0.0, 0.0, -9.0e6])
    p, q = stress_invariants(s)
    assert p == pytest.approx(3.0e6) and q == pytest.approx(9.0e6)
    p, q = stress_invariants(-2.0e6 * np.eye(3))
    assert p == pytest.approx(2.0e6) and q == pytest.approx(0.0, abs=1e-9)


def test_regions_and_composite_surface_shape():
    par = dpc_parameters(0.7)
    p_t, q_t = transition_tangent_point(par)
    assert p_t < par.Pa
    assert region(np.array([0.0, 0.5 * (p_t + par.Pa), par.Pa, par.Pb]), par).tolist() == [SHEAR, TRANSITION, CAP,
                                                                                           CAP]
    p = np.linspace(float(apex_pressure(par)), float(par.Pb), 5001)
    q = surface_q(p, par)
    np.testing.assert_allclose(yield_function(p, q, par) / par.X, 0.0, atol=1e-12)
    assert q[0] == pytest.approx(0.0, abs=1e-6) and q[-1] == pytest.approx(0.0, abs=1e-3)
    top = float(surface_q(par.Pa, par))
    assert top == pytest.approx(float(par.B), rel=1e-12) and np.max(q) <= top  # maximum at (Pa, B)
    # the composite surface is concave in p (convex yield region): second differences <= 0
    assert np.max(np.diff(q, 2)) <= 1e-9 * float(par.X)
    with pytest.raises(MaterialInputError, match="p ="):
        surface_q(2.0 * par.Pb, par)


def test_flow_map_homogeneous_regularised_and_safe_at_rest():
    rng = np.random.default_rng(3)
    D = rng.normal(size=(50, 3, 3)) * 1e-2
    s1 = stress_from_rate(D, 0.6)
    np.testing.assert_allclose(stress_from_rate(7.3 * D, 0.6), s1, rtol=1e-12, atol=1e-6)  # degree 0
    # eps0 -> 0 recovers the rate-independent stress, at rest it is -Pa I (inside the yield surface)
    scale = float(dpc_parameters(0.6).Pb)
    errs = [np.max(np.abs(stress_from_rate(D, 0.6, eps0=e) - s1)) / scale for e in (1e-4, 1e-5)]
    assert errs[1] < 1e-3 and errs[1] < 0.2 * errs[0]
    np.testing.assert_allclose(stress_from_rate(np.zeros((3, 3)), 0.6, eps0=2e-3),
                               -float(dpc_parameters(0.6).Pa) * np.eye(3), rtol=1e-14)
    with pytest.raises(MaterialInputError, match="eps0"):
        stress_from_rate(np.zeros((3, 3)), 0.6)
    with pytest.raises(MaterialInputError, match="eps0"):
        stress_from_rate(D, 0.6, eps0=-1.0)
    with pytest.raises(MaterialInputError, match="rho"):
        stress_from_rate(D, 1.5)
    # Perzyna-like term adds c_v B D
    B = float(dpc_parameters(0.6).B)
    np.testing.assert_allclose(stress_from_rate(D, 0.6, c_v=0.1) - s1,
                               0.1 * B * 0.5 * (D + D.transpose(0, 2, 1)), rtol=1e-9, atol=1e-6)


def test_flow_map_monotone_and_dissipative():
    rng = np.random.default_rng(11)
    D1, D2 = rng.normal(size=(2, 2000, 3, 3))
    D1 = D1 + D1.transpose(0, 2, 1)
    D2 = D2 + D2.transpose(0, 2, 1)
    rho = 0.55
    s1, s2 = stress_from_rate(D1, rho), stress_from_rate(D2, rho)
    scale = float(dpc_parameters(rho).Pb)
    mono = np.einsum("kij,kij->k", s1 - s2, D1 - D2) / scale
    assert np.min(mono) >= -1e-12
    assert np.min(np.einsum("kij,kij->k", s1, D1)) > 0.0  # positive plastic dissipation


def test_surface_point_inverse_and_branch_geometry():
    par = dpc_parameters(np.array([0.3, 0.5, 0.8, 0.95]))
    for phi in np.linspace(0.0, math.pi, 181):
        ev, eq = -math.cos(phi), math.sin(phi)
        p, q = surface_point(ev, eq, par)
        n_p, n_q = flow_direction(p, q, par)
        np.testing.assert_allclose(n_p, -ev, atol=1e-12)
        np.testing.assert_allclose(n_q, eq, atol=1e-12)
    p, q = surface_point(0.0, 1.0, par)  # isochoric: cap top, shared with DPC eqs. 3.4/3.5
    np.testing.assert_allclose(p, par.Pa, rtol=1e-14)
    np.testing.assert_allclose(cap_surface_Fc(p, q, par) / par.X, 0.0, atol=1e-14)  # on the cap of eq. 3.4
    p, q = surface_point(1.0, 0.0, par)  # pure dilation: the DPC apex
    np.testing.assert_allclose(p, apex_pressure(par), rtol=1e-12, atol=1e-9 * float(np.max(par.Pa)))
    p, q = surface_point(-1.0, 0.0, par)  # pure compaction: cap foot Pb
    np.testing.assert_allclose(p, par.Pb, rtol=1e-14)


def test_die_curve_increasing_and_hydrostatic_limit():
    rho = np.linspace(0.3, 0.99, 300)
    c = die_compaction_curve(rho)
    assert np.all(np.diff(c.axial_stress) > 0) and np.all(c.lateral_stress < c.axial_stress)
    np.testing.assert_allclose(c.axial_strain, -np.log(rho / 0.3))
    h = die_compaction_curve(rho, rate_ratio=0.0)
    np.testing.assert_allclose(h.p, np.interp(np.log(rho / 0.3), T.eps_pl, T.Pb), rtol=1e-13)  # table rows
    r = density_at_axial_stress(c.axial_stress[[10, 150, 290]])
    np.testing.assert_allclose(r, rho[[10, 150, 290]], rtol=1e-12)
    with pytest.raises(MaterialInputError, match="axial_stress"):
        density_at_axial_stress(1e12)


def test_regularised_die_curve_matches_the_regularised_stress_map():
    rho = np.linspace(0.3, 0.95, 40)
    rate, eps0, c_v = -0.05, 0.01, 0.02
    c = die_compaction_curve(rho, axial_rate=rate, eps0=eps0, c_v=c_v)
    D = np.broadcast_to(np.diag([0.0, 0.0, rate]), (len(rho), 3, 3))
    s = stress_from_rate(D, rho, eps0=eps0, c_v=c_v)
    np.testing.assert_allclose(c.axial_stress, -s[:, 2, 2], rtol=1e-12)
    np.testing.assert_allclose(c.lateral_stress, -s[:, 0, 0], rtol=1e-12)
    with pytest.raises(MaterialInputError, match="axial_rate"):
        die_compaction_curve(rho, axial_rate=0.1)


def test_support_regularisation_is_a_smooth_potential_gradient():
    rng = np.random.default_rng(5)
    D = rng.normal(size=(200, 3, 3)) * 0.05
    D = 0.5 * (D + D.transpose(0, 2, 1))
    rho, eps0 = 0.62, 0.01
    sig = stress_from_rate(D, rho, eps0=eps0)
    par = dpc_parameters(rho)
    Pa, A_c, A_s, B = (float(v) for v in (par.Pa, par.A, par.A_t, par.B))

    def phi(Dk):  # -Pa eps_v + sqrt((A eps_v)^2 + (B eps_q)^2 + (B eps0)^2)
        ev = np.trace(Dk)
        e = Dk - ev / 3 * np.eye(3)
        A = A_c if ev <= 0 else A_s
        return -Pa * ev + math.sqrt((A * ev) ** 2 + B**2 * (2 / 3 * np.sum(e * e) + eps0**2))

    h = 1e-7
    for k in range(0, 200, 23):  # sigma = d phi / d D by central differences (symmetric perturbations)
        for i, j in ((0, 0), (1, 2), (2, 2)):
            E = np.zeros((3, 3))
            E[i, j] = E[j, i] = 1.0
            dphi = (phi(D[k] + h * E) - phi(D[k] - h * E)) / (2 * h)
            assert dphi == pytest.approx(float(np.sum(sig[k] * E)), rel=1e-5, abs=1e-6 * B)
    c = die_compaction_curve(np.array([rho]), axial_rate=-0.02, eps0=eps0)
    s = stress_from_rate(np.diag([0.0, 0.0, -0.02]), rho, eps0=eps0)
    assert c.axial_stress[0] == pytest.approx(-s[2, 2], rel=1e-12)
    assert c.lateral_stress[0] == pytest.approx(-s[0, 0], rel=1e-12)


def test_compare_die_curve_detects_a_one_percent_offset():
    rho = np.linspace(0.35, 0.9, 12)
    exact = die_compaction_curve(rho).axial_stress
    assert compare_die_curve(rho, exact)["max_rel_stress_error"] < 1e-12
    r = compare_die_curve(rho, 1.01 * exact)
    assert r["max_rel_stress_error"] == pytest.approx(0.01, rel=1e-9)
    # a 1 % stress offset is a density offset of about 1/K_local (K ~ 3-6)
    assert 0.001 < r["max_rel_density_error"] < 0.005


def test_yield_function_sign_inside_every_band():
    """Points strictly inside the DPC region are negative in every pressure band, also below the small transition
    circle (p_t <= p < Pa, q small), and points outside are positive."""
    for rho in (0.3, 0.6, 0.9):
        par = dpc_parameters(rho)
        p = np.linspace(float(apex_pressure(par)) * 0.999, float(par.Pb) * 0.999, 4001)
        qs = surface_q(p, par)
        assert np.all(yield_function(p, 0.5 * qs, par) < 0)
        assert np.all(yield_function(p, 0.999 * qs, par) < 0)
        assert np.all(yield_function(p, 1.001 * qs + 1e-6 * float(par.X), par) > 0)
        p_t, _ = transition_tangent_point(par)
        band = np.linspace(float(p_t), float(par.Pa), 50, endpoint=False)
        assert np.all(yield_function(band, 0.0 * band, par) < 0)
