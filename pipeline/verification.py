"""Static catalogues of the verification cases (``rollcomp verify --list``, docs/verification.md).

Each verify module (``pipeline.cli.VERIFY``) carries a ``CATALOGUE``: one :class:`Case` per reported
(name, quantity) with its tolerance, its reference and whether it is in the ``--quick`` set. The list is read
without running a case. It cannot drift from the code:

* every case dict is made by :meth:`Catalogue.record` (the one case constructor; a module binds its catalogue's as
  ``_case``), which calls :meth:`Catalogue.check` — a case that is not catalogued, or whose tolerance differs from
  the catalogue's, raises (so the tests that run the case functions fail);
* ``rollcomp verify`` compares what ``run_cases`` returned with the catalogue (:meth:`Catalogue.compare`): a
  catalogued case that did not run, or an uncatalogued one that did, is a failed case.

Ground floor: imports no stage, so the stages may import it.
"""
from __future__ import annotations

import importlib
import math
from dataclasses import dataclass

__all__ = ["Case", "Catalogue", "CatalogueError", "catalogue_of", "catalogue_markdown", "FALLBACK"]


class CatalogueError(AssertionError):
    """A verification case and its catalogue entry disagree (name, quantity or tolerance)."""


@dataclass(frozen=True)
class Case:
    name: str
    quantity: str
    tolerance: float
    reference: str
    quick: bool = True      #: in the ``--quick`` (CI) set; every case is in the full set

    @property
    def key(self) -> tuple[str, str]:
        return self.name, self.quantity


class Catalogue:
    """The cases of one verify module, in the order ``run_cases`` reports them."""

    def __init__(self, module: str, cases):
        self.module = module
        self.cases = tuple(cases)
        self._by_key = {c.key: c for c in self.cases}
        if len(self._by_key) != len(self.cases):
            raise CatalogueError(f"{module}: duplicate (name, quantity) in the catalogue")

    def __iter__(self):
        return iter(self.cases)

    def __len__(self):
        return len(self.cases)

    def keys(self, quick: bool) -> list[tuple[str, str]]:
        return [c.key for c in self.cases if c.quick or not quick]

    def check(self, name: str, quantity: str, tolerance: float) -> Case:
        """The catalogue entry of a case about to be reported; raises :class:`CatalogueError` if there is none or
        its tolerance differs."""
        entry = self._by_key.get((name, quantity))
        if entry is None:
            raise CatalogueError(f"verification case {name!r} ({quantity}) is not in the CATALOGUE of {self.module}; "
                                 "add it there (the stage pages of docs/verification.md are generated from it)")
        if not _same(entry.tolerance, tolerance):
            raise CatalogueError(f"verification case {name!r} ({quantity}): tolerance {tolerance!r} differs from the "
                                 f"CATALOGUE of {self.module} ({entry.tolerance!r})")
        return entry

    def record(self, name: str, quantity: str, unit: str, expected, measured, tolerance: float, parameters: dict,
               rel_error=None) -> dict:
        """The verification dict of one case (docs/verification.md), checked against this catalogue:
        ``rel_error`` defaults to |measured − expected|/|expected| (|measured − expected| where expected is 0); the
        case passes when it is finite and at most ``tolerance``."""
        self.check(name, quantity, tolerance)
        expected, measured = float(expected), float(measured)
        if rel_error is None:
            rel_error = abs(measured - expected) / abs(expected) if expected != 0 else abs(measured - expected)
        rel_error = float(rel_error)
        return {"name": name, "quantity": quantity, "unit": unit, "expected": expected, "measured": measured,
                "rel_error": rel_error, "tolerance": float(tolerance),
                "passed": bool(math.isfinite(rel_error) and rel_error <= tolerance), "parameters": parameters}

    def compare(self, cases: list[dict], quick: bool) -> list[dict]:
        """The reported cases, each failed where it disagrees with the catalogue, plus a failed entry for every
        catalogued case of this set that was not reported."""
        out, seen = [], set()
        for c in cases:
            c = dict(c)
            key = (c.get("name"), c.get("quantity"))
            seen.add(key)
            entry = self._by_key.get(key)
            problem = None
            if entry is None:
                problem = f"not in the CATALOGUE of {self.module}"
            elif not _same(entry.tolerance, c.get("tolerance")):
                problem = f"tolerance {c.get('tolerance')!r} differs from the CATALOGUE's {entry.tolerance!r}"
            if problem:
                c["passed"] = False
                c["catalogue_error"] = problem
            out.append(c)
        for key in self.keys(quick):
            if key not in seen:
                e = self._by_key[key]
                out.append({"name": e.name, "quantity": e.quantity, "unit": "", "expected": math.nan,
                            "measured": math.nan, "rel_error": math.nan, "tolerance": e.tolerance, "passed": False,
                            "parameters": {}, "catalogue_error": f"catalogued in {self.module} but not reported"})
        return out


def _same(a, b) -> bool:
    try:
        return float(a) == float(b)
    except (TypeError, ValueError):
        return False


# Verify modules that do not carry their own CATALOGUE: module -> catalogue (every module has one now).
FALLBACK: dict[str, Catalogue] = {}


def catalogue_of(modname: str) -> Catalogue | None:
    """The catalogue of a verify module (its ``CATALOGUE``, else the fallback here); None if it has neither."""
    mod = importlib.import_module(modname)
    cat = getattr(mod, "CATALOGUE", None)
    return cat if cat is not None else FALLBACK.get(modname)


def catalogue_markdown(verify: dict[str, tuple[str, ...]]) -> str:
    """Every catalogued case of the stages as Markdown tables (the stage pages linked from docs/verification.md)."""
    lines = []
    for stage, modules in verify.items():
        for modname in modules:
            cat = catalogue_of(modname)
            lines += [f"### `{stage}`: `{modname}`", ""]
            if cat is None:
                lines += ["No catalogue: `rollcomp verify` fails on this module.", ""]
                continue
            n_quick = sum(c.quick for c in cat)
            lines += [f"{len(cat)} cases ({n_quick} in `--quick`).", "",
                      "| case | quantity | tolerance | quick | reference |", "|---|---|---|---|---|"]
            for c in cat:
                lines.append(f"| `{c.name}` | {c.quantity} | {c.tolerance:g} | {'yes' if c.quick else 'no'} "
                             f"| {c.reference} |")
            lines.append("")
    return "\n".join(lines).rstrip() + "\n"
