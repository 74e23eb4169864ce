"""Repository layout rules that CI depends on: unique test names, the architecture's folders, and the three floors
of docs/architecture.md for every module of every package (imports read with ``ast``, inside functions too)."""
from collections import Counter
from pathlib import Path

from import_graph import import_graph

ROOT = Path(__file__).resolve().parents[2]

#: the floors of docs/architecture.md: a module is on the floor of the longest entry that is it or a package above it
#: ("pipeline" itself, the empty package, is ground; a new pipeline module must be placed here)
GROUND = ("pipeline.scene", "pipeline.contracts", "pipeline.effects", "pipeline.provenance", "pipeline.numba_threads",
          "pipeline.progress", "pipeline.verification", "pipeline.interrupt", "pipeline.atomic", "meshes")
MIDDLE = ("dem", "coarse_grain", "fem")
TOP = ("pipeline.cli", "pipeline.stages", "pipeline.figures", "pipeline.report", "pipeline.run_caveats",
       "pipeline.study", "pipeline.summary", "pipeline.paraview")
#: stage -> the other stages it may import (fem: coarse_grain's Keys transfer)
ALLOWED = {"fem": {"coarse_grain"}}


def floor_of(module: str) -> str | None:
    if module == "pipeline":
        return "ground"
    best = None
    for floor, names in (("ground", GROUND), ("middle", MIDDLE), ("top", TOP)):
        for n in names:
            if (module == n or module.startswith(n + ".")) and (best is None or len(n) > len(best[1])):
                best = (floor, n)
    return best and best[0]


def _is_launcher(module: str) -> bool:
    """The ``python -m`` launchers (``dem/__main__.py``: top-floor code kept in the package)."""
    return module.endswith(".__main__")


def test_test_module_basenames_are_unique():
    """pytest's default import mode imports test modules by basename: two test_x.py in different folders clash."""
    names = Counter(p.name for p in (ROOT / "tests").rglob("test_*.py"))
    assert not [n for n, c in names.items() if c > 1]


def test_architecture_layout_exists():
    for p in ("dem", "coarse_grain", "fem", "pipeline", "meshes", "scenes", "tests", "benchmarks", "docs",
              "Snakefile", "README.md", "pyproject.toml", "Makefile", ".ci/run"):
        assert (ROOT / p).exists(), p


def test_every_module_is_on_a_floor():
    """dem, coarse_grain, fem, meshes, pipeline and all their subpackages: each module has its floor."""
    graph = import_graph(module_level=False)
    assert {m.split(".")[0] for m in graph} == {"dem", "coarse_grain", "fem", "meshes", "pipeline"}
    assert not [m for m in graph if floor_of(m) is None]


def test_ground_floor_imports_only_the_ground_floor():
    """pipeline.scene, .contracts, .effects, ..., meshes: no stage, nothing of the top floor."""
    bad = [f"{m} imports {t}" for m, ts in import_graph(module_level=False).items() if floor_of(m) == "ground"
           for t in sorted(ts) if floor_of(t) != "ground"]
    assert not bad, bad


def test_no_stage_imports_another():
    """Middle floor: dem/, coarse_grain/, fem/ import the ground floor and themselves (fem also coarse_grain's Keys
    transfer), nothing of another stage and nothing of the top floor."""
    bad = []
    for m, ts in import_graph(module_level=False).items():
        if floor_of(m) != "middle" or _is_launcher(m):
            continue
        stage = m.split(".")[0]
        for t in sorted(ts):
            other = t.split(".")[0]
            if floor_of(t) == "top" or (floor_of(t) == "middle" and other != stage
                                        and other not in ALLOWED.get(stage, set())):
                bad.append(f"{m} imports {t}")
    assert not bad, bad


def test_only_the_launchers_import_the_cli():
    """pipeline.cli is the roof: nothing but the ``python -m`` launchers imports it."""
    bad = [m for m, ts in import_graph(module_level=False).items() if "pipeline.cli" in ts and not _is_launcher(m)]
    assert not bad, bad
