"""Packaged DPC tables and the parameter record: values at breakpoints equal the CSV rows, interpolation is linear and
clamped (Pb softens below the first row), the Pa identity and the semi-axes of the flow surface."""

import numpy as np
import pytest

from fem.dpc import MaterialInputError, cap_surface_Fc, dpc_parameters, hardening_Pb, load_table

T = load_table()


def test_breakpoints_reproduce_rows_in_si():
    # First/last DPC rows of the source table, converted by hand: MPa -> Pa, deg -> rad.
    assert T.d[0] == pytest.approx(0.026759e6) and T.beta[0] == pytest.approx(np.deg2rad(54.35458518))
    assert T.R[-1] == 48.0 and T.Pb[-1] == pytest.approx(13000e6) and T.eps_pl[0] == 0.0
    assert T.E[0] == pytest.approx(45e6) and T.rho_el[-1] == pytest.approx(0.9999)
    np.testing.assert_allclose(dpc_parameters(T.rho_dpc).d, T.d, rtol=1e-15)
    np.testing.assert_allclose(hardening_Pb(T.eps_pl, T.eps_pl, T.Pb), T.Pb, rtol=1e-15)
    # hardening strain base: the ln(RD/0.3) column reproduces the DPC table's round densities
    np.testing.assert_allclose(T.rho0 * np.exp(T.eps_pl[:8]), [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.93], rtol=2e-7)
    assert T.alpha == 0.01 and load_table(0.03).alpha == 0.03


def test_linear_between_rows_and_clamped_outside():
    r = 0.65  # midway between the 0.6 and 0.7 rows
    assert dpc_parameters(r).R == pytest.approx(0.5 * (0.64 + 0.69))
    eps = 0.5 * (T.eps_pl[3] + T.eps_pl[4])
    assert dpc_parameters(T.rho0 * np.exp(eps)).Pb == pytest.approx(0.5 * (T.Pb[3] + T.Pb[4]))
    assert dpc_parameters(0.2).d == T.d[0] and hardening_Pb(T.eps_pl[-1] + 1.0, T.eps_pl, T.Pb) == T.Pb[-1]
    assert dpc_parameters(1.0).Pb == T.Pb[-1] and dpc_parameters(0.1).E == T.E[0]


def test_Pb_softens_log_linearly_below_the_first_row():
    """A powder dilated below rho0 = 0.30: ln Pb continues the first segment's slope (continuous, monotone), so the
    cap moves down as the powder dilates."""
    k = np.log(T.Pb[1] / T.Pb[0]) / (T.eps_pl[1] - T.eps_pl[0])
    eps = np.array([-0.6, -0.3, -0.1, -1e-9])
    np.testing.assert_allclose(hardening_Pb(eps, T.eps_pl, T.Pb), T.Pb[0] * np.exp(k * eps), rtol=1e-14)
    e = np.linspace(-1.0, 0.5, 301)
    Pb = hardening_Pb(e, T.eps_pl, T.Pb)
    assert np.all(np.diff(Pb) > 0) and np.all(Pb > 0)
    assert hardening_Pb(-1e-12, T.eps_pl, T.Pb) == pytest.approx(T.Pb[0], rel=1e-10)
    p = dpc_parameters(np.array([0.12, 0.2, 0.26, 0.3, 0.45]))
    np.testing.assert_allclose(p.Pb[:3], T.Pb[0] * np.exp(k * np.log(p.rho[:3] / T.rho0)), rtol=1e-14)
    # far below rho0 (Pb < R d) the cap top is floored at p = 0
    assert p.Pa[0] == 0.0 and p.Pb[0] < p.R[0] * p.d[0] and np.all(p.Pa[1:] > 0)


def test_Pa_puts_cap_foot_at_Pb_and_the_semi_axes_fit_eq_3_4():
    rho = np.linspace(0.3, 0.999, 57)
    p = dpc_parameters(rho)
    # cap meets q = 0 at p = Pa + R (d + Pa tan beta), which must be Pb (definition of Pa)
    np.testing.assert_allclose(p.Pa + p.R * p.X, p.Pb, rtol=1e-13)
    assert np.all(p.Pa > 0) and np.all(np.diff(p.Pb) >= 0)
    # A and B are the cap's semi-axes: (Pa + A, 0) and (Pa, B) lie on Fc = 0 (eq. 3.4)
    np.testing.assert_allclose(cap_surface_Fc(p.Pa + p.A, 0.0, p) / p.X, 0.0, atol=1e-13)
    np.testing.assert_allclose(cap_surface_Fc(p.Pa, p.B, p) / p.X, 0.0, atol=1e-13)
    # A_t reaches the shear line's apex q = 0 of eq. 3.1: d + (Pa - A_t) tan beta = 0
    np.testing.assert_allclose((p.d + (p.Pa - p.A_t) * np.tan(p.beta)) / p.X, 0.0, atol=1e-13)


@pytest.mark.parametrize("bad", [0.0, -0.1, 1.2, np.nan, np.inf])
def test_bad_density_names_parameter(bad):
    with pytest.raises(MaterialInputError, match="rho"):
        dpc_parameters(np.array([0.5, bad]))


@pytest.mark.parametrize("bad", [-0.01, 0.25, np.nan])
def test_bad_alpha_names_parameter(bad):
    with pytest.raises(MaterialInputError, match="alpha"):
        load_table(bad)
    with pytest.raises(MaterialInputError, match="table"):
        dpc_parameters(0.5, table={"alpha": 0.01})
