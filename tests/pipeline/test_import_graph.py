"""No import cycles (issue 27): the import graph of every package of the project (dem, coarse_grain, fem, meshes,
pipeline and their subpackages; read with ``ast``, relative imports resolved; tests/pipeline/import_graph.py) has
none, at module level and with the imports inside functions counted too (a function-level import hides a cycle,
it does not remove it); and a project module imported inside a function says why on its line (an optional
dependency, issue 27 item 6)."""
from import_graph import ROOT, cycles, import_graph, module_files, uncommented_function_imports


def _report(found) -> str:
    return "import cycles:\n" + "\n".join("  " + " -> ".join(c) for c in found)


def test_the_graph_covers_every_package():
    """Every folder with an __init__.py under the project packages is a node (a package missed is never checked)."""
    mods = module_files()
    for pkg in ("dem", "coarse_grain", "fem", "meshes", "pipeline"):
        for init in (ROOT / pkg).rglob("__init__.py"):
            assert ".".join(init.parent.relative_to(ROOT).parts) in mods, init


def test_cycles_are_found():
    """The detector itself: a three-module cycle and a self-contained package are told apart."""
    g = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert cycles(g) == [["a", "b", "c", "a"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_no_module_level_import_cycle():
    found = cycles(import_graph(module_level=True))
    assert not found, _report(found)


def test_no_import_cycle_hidden_in_a_function():
    found = cycles(import_graph(module_level=False))
    assert not found, _report(found)


def test_uncommented_function_imports_are_found():
    """The detector itself: project and relative imports in functions need a comment; module level and third-party
    imports do not."""
    src = ("import numpy\nfrom fem import dpc\n\n\ndef f():\n    import numba\n    from fem.flow import NipFlow\n"
           "    from .x import (a,\n                    b)  # deferred: dolfinx\n    import dem.walls as W\n\n\n"
           "class C:\n    def g(self):\n        from . import y\n")
    assert uncommented_function_imports(src) == [(7, "from fem.flow import NipFlow"), (10, "import dem.walls as W"),
                                                 (15, "from . import y")]


def test_function_level_project_imports_say_why():
    bad = [f"{f.relative_to(ROOT)}:{n}: {t}" for f in module_files().values()
           for n, t in uncommented_function_imports(f.read_text())]
    assert not bad, "function-level imports of project modules without a comment saying which optional " \
                    "dependency (or cycle) needs them:\n" + "\n".join(bad)
