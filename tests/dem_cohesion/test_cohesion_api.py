"""Input checks and the time-step helpers of the elasto-plastic piece."""
import math

import numpy as np
import pytest

from dem.contact import ContactModel
from dem.contact import normal_elastoplastic as ep
from dem.materials import DemInputError, Material, MaterialTable


def _table():
    mt = ep.CohesiveMaterialTable()
    mt.add(Material("p", 1e7, 0.3, 1500.0))
    mt.add(Material("wall", 1e11, 0.3, 7800.0))
    mt.set_pair(0, 0, restitution=0.5, mu_slide=0.3)
    mt.set_pair(0, 1, restitution=0.5, mu_slide=0.3)
    return mt


@pytest.mark.parametrize("kw, word", [
    (dict(k_p=0.0, k_e_max=1.0, k_c=0.0, phi=0.1), "k_p"),
    (dict(k_p=2.0, k_e_max=1.0, k_c=0.0, phi=0.1), "k_e_max"),
    (dict(k_p=1.0, k_e_max=2.0, k_c=-1.0, phi=0.1), "k_c"),
    (dict(k_p=1.0, k_e_max=2.0, k_c=0.0, phi=0.0), "phi"),
    (dict(k_p=1.0, k_e_max=2.0, k_c=0.0, phi=float("nan")), "phi"),
])
def test_bad_cohesion_values_named(kw, word):
    with pytest.raises(DemInputError, match=word):
        _table().set_cohesion(0, 0, **kw)


def test_missing_pair_and_plain_table_refused():
    mt = _table()
    mt.set_cohesion(0, 0, k_p=1.0, k_e_max=2.0, k_c=0.0, phi=0.1)
    model = ContactModel(normal="elastoplastic")
    with pytest.raises(DemInputError, match=r"pair \(0, 1\)"):
        model.params(mt.compile())
    plain = MaterialTable()
    plain.add(Material("p", 1e7, 0.3, 1500.0))
    plain.set_pair(0, 0, restitution=0.5, mu_slide=0.3)
    with pytest.raises(DemInputError, match="CohesiveMaterialTable"):
        model.params(plain.compile())


def test_contact_time_and_critical_dt():
    k, m = 5.0e3, 1.0e-6
    assert ep.contact_time(k, m) == pytest.approx(math.pi * math.sqrt(m / k), rel=1e-15)
    gamma = ep.damping_coefficient(0.5, m, k)
    # the damped half period ends with restitution e = exp(-η t_c), η = γ/(2m)
    tc = ep.contact_time(k, m, gamma)
    assert math.exp(-gamma / (2 * m) * tc) == pytest.approx(0.5, rel=1e-12)
    assert ep.critical_dt(k, m) == pytest.approx(ep.contact_time(k, m) / 50, rel=1e-15)
    with pytest.raises(DemInputError, match="fraction"):
        ep.critical_dt(k, m, fraction=2.0)


def test_time_scale_uses_stiffest_branch_and_smallest_particle():
    mt = _table()
    mt.set_cohesion(0, 0, k_p=100.0, k_e_max=4.0e3, k_c=10.0, phi=0.1)
    mt.set_cohesion(0, 1, k_p=100.0, k_e_max=1.0e3, k_c=0.0, phi=0.1)
    cm = mt.compile()
    r = np.array([1e-3, 2e-3])
    m = 1500.0 * 4 / 3 * math.pi * 1e-9
    t = ep.time_scale(r, [0, 0], cm, wall_materials=[1])
    assert t == pytest.approx(min(ep.contact_time(4.0e3, m / 2), ep.contact_time(1.0e3, m)), rel=1e-12)
    assert cm.elastoplastic.time_scale(r, [0, 0], cm, [1]) == t


def test_linear_limit_is_plain_spring():
    # k_e_max = k_p, k_c = 0: F = k_p δ on loading and unloading (no plastic set)
    mt = _table()
    mt.set_cohesion(0, 0, k_p=300.0, k_e_max=300.0, k_c=0.0, phi=0.1)
    mt.set_cohesion(0, 1, k_p=300.0, k_e_max=300.0, k_c=0.0, phi=0.1)
    P = ep.params(mt.compile())
    hist = np.zeros((1, 1))
    for d in (1e-5, 3e-5, 2e-5, 0.5e-5):
        f, fel = ep.force(P, 0, 0, d, 0.0, 1e-3, 1e-6, hist, 0, 0)
        assert f == pytest.approx(300.0 * d, rel=1e-14) and fel == pytest.approx(300.0 * d, rel=1e-14)


def test_cohesion_free_engine_does_not_load_or_compile_the_piece():
    # the engine and the default contact model never import the elasto-plastic module, and the generated
    # kernel text of a cohesion-free model is the same with and without it registered
    import subprocess
    import sys
    code = ("import sys, dem.engine, dem.kernels\n"
            "from dem.contact import ContactModel\n"
            "from dem.contact.compose import pair_header\n"
            "h0 = pair_header(ContactModel(rolling='cdt'))\n"
            "assert 'dem.contact.normal_elastoplastic' not in sys.modules\n"
            "import dem.contact.normal_elastoplastic\n"
            "assert pair_header(ContactModel(rolling='cdt')) == h0 and 'elastoplastic' not in h0\n"
            "assert 'elastoplastic' in pair_header(ContactModel(normal='elastoplastic', rolling='cdt'))\n")
    subprocess.run([sys.executable, "-c", code], check=True)
