"""The static case catalogues (pipeline/verification.py): complete, current in the stage pages of
docs/verification.md, and checked against what the case functions report. Runs no verification case."""
from pathlib import Path

import pytest

from pipeline import cli
from pipeline.verification import Case, Catalogue, CatalogueError, FALLBACK, catalogue_markdown, catalogue_of

ROOT = Path(__file__).resolve().parents[2]
MODULES = [m for mods in cli.VERIFY.values() for m in mods]


@pytest.mark.parametrize("modname", MODULES)
def test_every_verify_module_has_a_catalogue(modname):
    cat = catalogue_of(modname)
    assert cat is not None and len(cat) > 0
    assert all(c.reference and c.tolerance >= 0 for c in cat)


@pytest.mark.parametrize("stage", list(cli.VERIFY))
def test_docs_verification_lists_the_catalogue(stage):
    """A stage page of docs/verification.md embeds `rollcomp verify --list STAGE`; regenerate it if this fails."""
    text = (ROOT / "docs" / f"verification-{stage}.md").read_text()
    assert catalogue_markdown({stage: cli.VERIFY[stage]}) in text


def test_cg_catalogue_matches_its_cases():
    from coarse_grain.verify import CASES, CATALOGUE
    assert [c.name for c in CATALOGUE] == list(CASES) and not FALLBACK


@pytest.mark.parametrize("modname", ["dem.verify", "dem.walls.verify", "dem.verify_cohesion", "fem.verify",
                                     "fem.verify_material", "coarse_grain.verify"])
def test_case_helper_refuses_uncatalogued_case(modname):
    import importlib
    mod = importlib.import_module(modname)
    entry = next(iter(mod.CATALOGUE))
    with pytest.raises(CatalogueError, match="not in the CATALOGUE"):
        mod.CATALOGUE.check("no_such_case", entry.quantity, entry.tolerance)
    with pytest.raises(CatalogueError, match="tolerance"):
        mod.CATALOGUE.check(entry.name, entry.quantity, entry.tolerance * 2 + 1)
    with pytest.raises(CatalogueError, match="not in the CATALOGUE"):   # the module's _case goes through it
        mod._case("no_such_case", entry.quantity, "1", 1.0, 1.0, entry.tolerance, {})


def test_compare_fails_drift_both_ways():
    cat = Catalogue("m", [Case("a", "q", 0.01, "ref"), Case("b", "q", 0.1, "ref"),
                          Case("c", "q", 0.1, "ref", quick=False)])
    ok = dict(name="a", quantity="q", unit="", expected=1.0, measured=1.0, rel_error=0.0, tolerance=0.01, passed=True,
              parameters={})
    out = cat.compare([ok, dict(ok, name="x"), dict(ok, name="b", tolerance=0.5)], quick=True)
    by = {c["name"]: c for c in out}
    assert by["a"]["passed"] and "catalogue_error" not in by["a"]
    assert not by["x"]["passed"] and "not in the CATALOGUE" in by["x"]["catalogue_error"]
    assert not by["b"]["passed"] and "tolerance" in by["b"]["catalogue_error"]
    assert "c" not in by                                           # full-set only
    assert "c" in {c["name"] for c in cat.compare([ok], quick=False) if not c["passed"]}


def test_verify_list_runs_nothing_and_prints_every_case(capsys):
    assert cli.main(["verify", "--list"]) == 0
    out = capsys.readouterr().out
    for modname in MODULES:
        for c in catalogue_of(modname):
            assert f"| `{c.name}` | {c.quantity} |" in out


def test_verify_list_fails_on_a_missing_module(monkeypatch, capsys):
    monkeypatch.setitem(cli.VERIFY, "cg", ("no_such_verify_module",))
    assert cli.main(["verify", "cg", "--list"]) == 1
    assert "no_such_verify_module" in capsys.readouterr().err
