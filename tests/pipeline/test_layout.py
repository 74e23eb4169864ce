"""Repository layout rules that CI depends on."""
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def test_test_module_basenames_are_unique():
    """pytest's default import mode imports test modules by basename: two test_x.py in different folders clash."""
    names = Counter(p.name for p in (ROOT / "tests").rglob("test_*.py"))
    assert not [n for n, c in names.items() if c > 1]


def test_architecture_layout_exists():
    for p in ("dem", "coarse_grain", "fem", "pipeline", "meshes", "scenes", "tests", "benchmarks", "docs",
              "Snakefile", "README.md", "pyproject.toml", "Makefile", ".ci/run"):
        assert (ROOT / p).exists(), p


def test_no_stage_imports_another():
    """Middle floor: dem/, coarse_grain/, fem/ import no other stage (fem may use coarse_grain's Keys transfer)
    and nothing of the top floor (pipeline.cli, pipeline.figures, pipeline.report, pipeline.study)."""
    import re
    allowed = {"fem": {"coarse_grain"}}
    top = ("pipeline.cli", "pipeline.figures", "pipeline.report", "pipeline.study")
    bad = []
    for stage in ("dem", "coarse_grain", "fem"):
        for f in (ROOT / stage).rglob("*.py"):
            if f.name == "__main__.py":
                continue  # the python -m launchers (top-floor code kept in the package)
            text = f.read_text()
            for other in {"dem", "coarse_grain", "fem"} - {stage} - allowed.get(stage, set()):
                if re.search(rf"^\s*(from|import)\s+{other}\b", text, re.M):
                    bad.append(f"{f.relative_to(ROOT)} imports {other}")
            for t in top:
                if re.search(rf"^\s*(from|import)\s+{re.escape(t)}\b", text, re.M):
                    bad.append(f"{f.relative_to(ROOT)} imports {t}")
    assert not bad, bad
