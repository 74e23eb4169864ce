"""The DEM verification cases of dem/verify.py (the ones `rollcomp verify dem` reports), each against theory."""
import pytest

from dem import verify as V

SPECS = ([("hertz", n) for n in V.CHUNG_OOI] + [("restitution", e) for e in V.RESTITUTIONS]
         + [("oblique", a) for a in V.OBLIQUE_ANGLES] + [("rolling", None), ("periodic", None)])


def _run(kind, arg):
    if kind == "hertz":
        return V.hertz_case(arg, steps_per_contact=1000)
    if kind == "restitution":
        return V.restitution_case(arg, steps_per_contact=500)
    if kind == "oblique":
        return V.oblique_case(arg, steps_per_contact=500)
    if kind == "rolling":
        return V.rolling_cdt_case()
    return V.periodic_momentum_case(steps=500)


@pytest.mark.parametrize("kind,arg", SPECS, ids=[f"{k}-{a}" for k, a in SPECS])
def test_case(kind, arg):
    cases = _run(kind, arg)
    assert cases
    for c in cases:
        assert set(c) == {"name", "quantity", "unit", "expected", "measured", "rel_error", "tolerance", "passed",
                          "parameters"}
        assert c["passed"], c
        assert c["rel_error"] <= c["tolerance"]


def test_oblique_rejects_sticking_angle():
    with pytest.raises(ValueError, match="gross sliding"):
        V.oblique_case(20.0)
