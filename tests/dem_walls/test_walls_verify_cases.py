"""The dem.walls verification cases (quick subset), as ``rollcomp verify dem`` runs them."""
import math

import pytest

from dem.walls import verify

_KEYS = {"name", "quantity", "unit", "expected", "measured", "rel_error", "tolerance", "passed", "parameters"}


@pytest.fixture(scope="module")
def cases():
    return verify.run_cases(quick=True)


def test_case_format(cases):
    names = [c["name"] for c in cases]
    assert len(names) == len(set(names))
    assert "stl_wall_edge_continuity" in names and "helicoid_mesh_force" in names
    for c in cases:
        assert set(c) == _KEYS
        assert isinstance(c["passed"], bool) and isinstance(c["parameters"], dict)
        assert all(math.isfinite(c[k]) for k in ("expected", "measured", "rel_error", "tolerance"))


def test_cases_pass(cases):
    failed = [(c["name"], c["measured"], c["tolerance"]) for c in cases if not c["passed"]]
    assert not failed


def test_continuity_one_contact_every_step(cases):
    for c in cases:
        if c["name"].startswith("stl_wall_edge_continuity"):
            assert c["parameters"]["max_contacts_per_step"] == 1
            assert c["parameters"]["min_contacts_per_step"] == 1
