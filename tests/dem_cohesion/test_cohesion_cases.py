"""The cohesion verification cases of dem/verify_cohesion.py (the same functions `rollcomp verify dem` runs)."""
import math

import pytest

from dem import verify_cohesion as V

KEYS = {"name", "quantity", "unit", "expected", "measured", "rel_error", "tolerance", "passed", "parameters"}


def _check(cases):
    assert cases
    for c in cases:
        assert set(c) == KEYS
        assert math.isfinite(c["measured"]) and math.isfinite(c["expected"])
        assert c["passed"], (f"{c['name']}/{c['quantity']}: expected {c['expected']:.6g} measured "
                             f"{c['measured']:.6g} rel_error {c['rel_error']:.3g} > {c['tolerance']}")


@pytest.mark.parametrize("regime", ["plastic", "hard_core"])
def test_force_path_eq41(regime):
    _check(V.path_cases(regime))


def test_damping_law():
    _check(V.damping_case())


def test_restitution_linear_limit():
    _check(V.restitution_case())


@pytest.mark.parametrize("regime", sorted(V.EQUILIBRIUM_REGIMES))
def test_equilibrium_overlap_eq56(regime):
    cases = V.equilibrium_case(regime)
    _check(cases)
    # the pair moved across many neighbour-list rebuilds: δ_max survived the history transfer
    assert cases[0]["parameters"]["n_rebuilds"] >= 5


def test_eq56_closed_form_matches_eq52_eq43():
    # eq. 5.6 is eq. 5.2 with k_e of eq. 4.3 and δ*_max of eq. 5.5 (monodisperse, r = 1): check on a grid
    from dem.contact import normal_elastoplastic as ep
    for kp in (0.05, 0.3, 0.7):
        for phi in (0.02, 0.137, 0.5):
            for dmax in (0.001, 0.05, 0.3, 0.9):
                # r_eff = R* = r/2 = 0.5 so that 2 R* = r = 1
                d0 = ep.equilibrium_overlap(dmax, kp, 1.0, phi, 0.5)
                assert d0 == pytest.approx(V.eq56(dmax, kp, phi), rel=1e-12)


def test_uniaxial_bed_plastic_set_and_stiffer_unloading():
    # reported against eq. 4.11/4.12, asserted only as sanity bounds (see dem/verify_cohesion.uniaxial_cases)
    _check(V.uniaxial_cases(quick=True))
