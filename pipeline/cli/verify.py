"""``rollcomp verify [STAGE] [--json] [--quick] [--list]``: run the verification cases of the stages' verify modules
(``VERIFY``), compare them with their catalogues (:mod:`pipeline.verification`) and print or list them. Exit 0 when
every case passes; 1 when any fails or a listed verify module is not found (never a silent pass)."""
from __future__ import annotations

import importlib
import json

import numpy as np

from ..stages import log, module_exists
from ..verification import catalogue_markdown, catalogue_of

__all__ = ["VERIFY", "collect_cases", "cmd_verify"]

#: verification modules per stage (each has run_cases(quick) -> list of case dicts)
VERIFY = {
    "dem": ("dem.verify", "dem.walls.verify", "dem.verify_cohesion"),
    "cg": ("coarse_grain.verify",),
    "fem": ("fem.verify_material", "fem.verify", "fem.verify_periodic"),
}


def _not_found(module: str) -> None:
    log(f"verify: FAIL: verification module {module} not found (listed in pipeline.cli.verify.VERIFY)")


def collect_cases(stage: str, quick: bool) -> tuple[list[dict], list[str]]:
    """Run the verification cases of ``stage``; returns (cases, verify modules that were not found)."""
    cases, absent = [], []
    for modname in VERIFY[stage]:
        if not module_exists(modname):
            absent.append(modname)
            continue
        mod = importlib.import_module(modname)
        got = mod.run_cases(quick=quick)
        cat = catalogue_of(modname)
        if cat is None:
            got = [dict(c, passed=False, catalogue_error=f"{modname} has no CATALOGUE") for c in got]
        else:
            got = cat.compare(got, quick)
        for case in got:
            case = dict(case)
            case.setdefault("stage", stage)
            cases.append(case)
    return cases, absent


def _cmd_list(args) -> int:
    """The catalogued cases as Markdown (docs/verification.md links the stage pages that embed it); runs no case."""
    stages = list(VERIFY) if args.stage == "all" else [args.stage]
    missing = [m for st in stages for m in VERIFY[st] if not module_exists(m)]
    for m in missing:
        _not_found(m)
    print(catalogue_markdown({st: tuple(m for m in VERIFY[st] if m not in missing) for st in stages}), end="")
    return 1 if missing else 0


def cmd_verify(args) -> int:
    if args.list:
        return _cmd_list(args)
    stages = list(VERIFY) if args.stage == "all" else [args.stage]
    cases, absent = [], []
    for st in stages:
        c, a = collect_cases(st, args.quick)
        cases += c
        absent += a
    for a in absent:
        _not_found(a)
    passed = not absent and all(bool(c["passed"]) for c in cases)
    if args.json:
        report = {"format": "rollcomp.verify", "version": 1, "stage": args.stage, "quick": bool(args.quick),
                  "cases": cases, "passed": passed, "missing_modules": absent}
        print(json.dumps(report, indent=2, default=_json_default))
    else:
        w = max((len(c["name"]) for c in cases), default=0)
        for a in absent:
            print(f"FAIL  {a}: verification module not found")
        for c in cases:
            mark = "PASS" if c["passed"] else "FAIL"
            print(f"{mark}  {c['name']:<{w}}  {c['quantity']}: measured {c['measured']:.6g} {c['unit']}, "
                  f"expected {c['expected']:.6g}, rel. error {c['rel_error']:.2e} (tol {c['tolerance']:.1e})")
        print(f"{sum(bool(c['passed']) for c in cases)} passed, {sum(not c['passed'] for c in cases)} failed"
              + (f", {len(absent)} verification modules not found" if absent else ""))
    return 0 if passed else 1


def _json_default(o):
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    return str(o)
