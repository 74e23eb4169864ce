"""The project's import graph, read with ``ast`` (nothing is imported): the helper of test_import_graph.py and
test_layout.py.

A node is a module of a project package (``dem.walls.builder``; a package is its ``__init__``). An edge
``a -> b`` says that executing ``a`` imports ``b``: ``import x.y`` and ``from x.y import n`` name ``x.y`` (and
``x.y.n`` where that is a module); the packages above the target that the importer is not itself inside run
too, so they are edges as well. Relative imports are resolved against the importer's package.
"""
from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGES = ("dem", "coarse_grain", "fem", "meshes", "pipeline")


def module_files(root: Path = ROOT, packages=PACKAGES) -> dict[str, Path]:
    """Module name -> file of every module of the project packages (subpackages included)."""
    out = {}
    for pkg in packages:
        for f in sorted((root / pkg).rglob("*.py")):
            rel = f.relative_to(root).with_suffix("")
            if "__pycache__" in rel.parts or not all((root / Path(*rel.parts[:i]) / "__init__.py").exists()
                                                     for i in range(1, len(rel.parts))):
                continue                      # not inside a package (a data or script folder)
            parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
            out[".".join(parts)] = f
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or \
        (isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def import_nodes(tree: ast.Module, module_level: bool = True):
    """(node, inside_function) of every import statement; ``module_level``: only those that run when the module is
    imported (module and class bodies, their if/try/with blocks; not ``if TYPE_CHECKING:``, not function bodies)."""
    def walk(body, in_func):
        for node in body:
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                yield node, in_func
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
                if not module_level:
                    yield from walk(node.body, True)
            elif isinstance(node, ast.If) and _is_type_checking(node.test):
                continue
            else:
                for name in ("body", "orelse", "finalbody", "handlers", "cases"):
                    sub = getattr(node, name, None)
                    if isinstance(sub, list):
                        yield from walk([s for s in sub if isinstance(s, ast.AST)], in_func)
    yield from walk(tree.body, False)


def uncommented_function_imports(source: str, packages=PACKAGES) -> list[tuple[int, str]]:
    """(line, text) of every import of a project module (``packages`` or relative) inside a function whose lines
    carry no comment: such an import is allowed only for an optional dependency, and the comment says which."""
    lines = source.splitlines()
    out = []
    for node, in_func in import_nodes(ast.parse(source), module_level=False):
        if not in_func:
            continue
        names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
        if not (getattr(node, "level", 0) or any(n.split(".")[0] in packages for n in names)):
            continue
        text = lines[node.lineno - 1: node.end_lineno]
        if not any("#" in t for t in text):
            out.append((node.lineno, text[0].strip()))
    return out


def _targets(node, importer: str, is_pkg: bool) -> list[str]:
    """Dotted names an import statement loads (before keeping the project's modules)."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    if node.level:
        pkg = importer.split(".") if is_pkg else importer.split(".")[:-1]
        pkg = pkg[: len(pkg) - (node.level - 1)]
        base = ".".join(pkg + ([node.module] if node.module else []))
    else:
        base = node.module
    return [base] + [f"{base}.{a.name}" for a in node.names if a.name != "*"]


def imports_of(mod: str, path: Path, modules, module_level: bool = True) -> set[str]:
    """Project modules that ``mod`` (file ``path``) imports (see the module docstring)."""
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    own = {".".join(mod.split(".")[:i]) for i in range(1, mod.count(".") + 2)}    # mod and its packages
    out = set()
    for node, _ in import_nodes(tree, module_level):
        for t in _targets(node, mod, is_pkg):
            parts = t.split(".")
            for i in range(1, len(parts) + 1):
                name = ".".join(parts[:i])
                if name in modules and name not in own:
                    out.add(name)
    return out


def import_graph(module_level: bool = True, root: Path = ROOT, packages=PACKAGES) -> dict[str, set[str]]:
    modules = module_files(root, packages)
    return {m: imports_of(m, f, modules, module_level) for m, f in modules.items()}


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (a -> ... -> a) per strongly connected component of more than one module (Tarjan)."""
    index, low, stack, on, comps = {}, {}, [], set(), []

    def strong(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                comps.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return [_a_cycle(graph, set(c)) for c in comps]


def _a_cycle(graph, comp: set[str]) -> list[str]:
    """A shortest cycle through the first module of a strongly connected component (breadth first)."""
    start = min(comp)
    prev, todo = {start: None}, [start]
    while todo:
        v = todo.pop(0)
        for w in sorted(graph[v] & comp):
            if w == start:
                path = [v]
                while prev[path[-1]] is not None:
                    path.append(prev[path[-1]])
                return path[::-1] + [start]
            if w not in prev:
                prev[w] = v
                todo.append(w)
    return sorted(comp)
