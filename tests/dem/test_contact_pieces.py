"""Contact pieces as pure kernels: each against its defining equation (dem-contact.md)."""
import math

import numpy as np
import pytest

from dem import Material, MaterialTable
from dem.contact import ContactModel, normal_hertz, rolling_cdt, rolling_epsd2, tangential_history
from dem.materials import damping_beta


def _mats(e=0.5, mu=0.3, mur=0.2):
    mt = MaterialTable()
    mt.add(Material("a", 1e9, 0.25, 2000.0))
    mt.add(Material("b", 2e11, 0.3, 7800.0))
    mt.set_pair(0, 0, restitution=e, mu_slide=mu, mu_roll=mur)
    mt.set_pair(0, 1, restitution=e, mu_slide=mu, mu_roll=mur)
    return mt.compile()


def test_effective_properties_liggghts_definitions():
    m = _mats()
    Y1, n1, Y2, n2 = 1e9, 0.25, 2e11, 0.3
    assert m.Ystar[0, 1] == pytest.approx(1 / ((1 - n1 ** 2) / Y1 + (1 - n2 ** 2) / Y2), rel=1e-14)
    assert m.Gstar[0, 1] == pytest.approx(1 / (2 * (2 - n1) * (1 + n1) / Y1 + 2 * (2 - n2) * (1 + n2) / Y2),
                                          rel=1e-14)
    le = math.log(0.5)
    assert m.beta[0, 0] == pytest.approx(le / math.sqrt(le * le + math.pi ** 2), rel=1e-14)
    assert damping_beta(1.0) == 0.0


def test_hertz_normal_force():
    m = _mats()
    P = normal_hertz.params(m)
    d, vn, R, ms = 1e-6, -0.3, 1e-3, 1e-5
    Fn, Fel = normal_hertz.force(P, 0, 1, d, vn, R, ms, np.zeros((1, 1)), 0, 0)
    Ys = m.Ystar[0, 1]
    kn = 4 / 3 * Ys * math.sqrt(R * d)
    gn = -2 * math.sqrt(5 / 6) * m.beta[0, 1] * math.sqrt(2 * Ys * math.sqrt(R * d) * ms)
    assert Fel == pytest.approx(kn * d, rel=1e-14)
    assert Fn == pytest.approx(kn * d - gn * vn, rel=1e-14)


def test_tangential_spring_coulomb_limit_and_reset():
    m = _mats(mu=0.3)
    P = tangential_history.params(m)
    h = np.zeros((1, 3))
    d, R, ms, Fn, dt = 1e-6, 1e-3, 1e-5, 1.0, 1e-6
    n = (0.0, 0.0, 1.0)
    kt = 8 * m.Gstar[0, 0] * math.sqrt(R * d)
    # small slip: elastic spring + damping
    F = tangential_history.force(P, 0, 0, d, R, ms, Fn, *n, 1e-3, 0.0, 0.0, h, 0, 0, dt)
    gt = -2 * math.sqrt(5 / 6) * m.beta[0, 0] * math.sqrt(kt * ms)
    assert F[0] == pytest.approx(-kt * 1e-9 - gt * 1e-3, rel=1e-12)
    assert h[0, 0] == pytest.approx(1e-9)
    # large slip: |F| = μ Fn, spring reset to -F/kt, no damping
    F = tangential_history.force(P, 0, 0, d, R, ms, Fn, *n, 100.0, 0.0, 0.0, h, 0, 0, dt)
    assert math.hypot(F[0], F[1]) == pytest.approx(0.3 * Fn, rel=1e-12)
    assert h[0, 0] == pytest.approx(-F[0] / kt, rel=1e-12)
    # spring component along n is removed
    h[0] = (1e-9, 0.0, 5e-9)
    tangential_history.force(P, 0, 0, d, R, ms, Fn, *n, 0.0, 0.0, 0.0, h, 0, 0, dt)
    assert h[0, 2] == 0.0


def test_cdt_torque_and_epsd2_cap():
    m = _mats(mur=0.2)
    Pc = rolling_cdt.params(m)
    Fel, R = 2.0, 1e-3
    M = rolling_cdt.torque(Pc, 0, 0, 1e-6, R, Fel, Fel, 0.0, 0.0, 1.0, 3.0, 4.0, 7.0, np.zeros((1, 1)), 0, 0, 1e-6)
    # −μr F_el R* ω/|ω|, then the torsion part (along n) removed: |M| = μr F_el R* |ω_t|/|ω|
    assert M[2] == 0.0
    assert math.hypot(M[0], M[1]) == pytest.approx(0.2 * Fel * R * 5.0 / math.sqrt(74.0), rel=1e-14)
    assert M[0] / M[1] == pytest.approx(3.0 / 4.0) and M[0] < 0
    Pe = rolling_epsd2.params(m)
    h = np.zeros((1, 3))
    d = 1e-6
    kr = 8 * m.Gstar[0, 0] * math.sqrt(R * d) * R * R
    M = rolling_epsd2.torque(Pe, 0, 0, d, R, Fel, Fel, 0.0, 0.0, 1.0, 1e-3, 0.0, 0.0, h, 0, 0, 1e-6)
    assert M[0] == pytest.approx(-kr * 1e-9, rel=1e-12)
    for _ in range(100):
        M = rolling_epsd2.torque(Pe, 0, 0, d, R, Fel, Fel, 0.0, 0.0, 1.0, 1e3, 0.0, 0.0, h, 0, 0, 1e-6)
    assert abs(M[0]) == pytest.approx(0.2 * Fel * R, rel=1e-12)


def test_history_layout_from_registry():
    assert ContactModel(rolling="none").history_layout() == (0, 0, 3, 3)
    assert ContactModel(rolling="epsd2").history_layout() == (0, 0, 3, 6)
