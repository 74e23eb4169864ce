"""Every CG verification case (the same functions `rollcomp verify cg --quick` runs) must pass."""
import math

import pytest

from coarse_grain.verify import CASES

REQUIRED = ["lucy_integral_1d", "lucy_integral_2d", "lucy_integral_3d", "lattice_density", "uniform_velocity",
            "plane_flux_vs_crossings", "keys_quadratic_exact", "keys_convergence_order", "phase_average_synthetic"]
KEYS = {"name", "quantity", "unit", "expected", "measured", "rel_error", "tolerance", "passed", "parameters"}


def test_required_case_names_present():
    assert set(REQUIRED) <= set(CASES)


@pytest.mark.parametrize("name", list(CASES))
def test_case_passes(name):
    c = CASES[name](True)
    assert set(c) == KEYS
    assert c["name"] == name
    assert math.isfinite(c["measured"]) and math.isfinite(c["rel_error"])
    assert isinstance(c["parameters"], dict) and c["parameters"]
    assert c["passed"], c
