"""The ``rollcomp`` command line (top floor: with ``pipeline.stages``, which runs one stage, the only code besides
the Snakefile that knows every stage).

    rollcomp check SCENE            validate a scene and print it with every default filled in
    rollcomp dem|cg|fem SCENE       run one stage; outputs in results/<scene name>/<stage>/
    rollcomp figures SCENE          the thesis figures the outputs allow, in results/<scene name>/figures/
    rollcomp report SCENE           results/<scene name>/report.md and .html from metrics and figures
    rollcomp run SCENE              every stage that exists, in order, then the figures and the report
    rollcomp verify [STAGE] [--json] [--quick] [--list]   physics checks (docs/verification.md)
    rollcomp study accuracy-cost SCENE   fidelity ladders: error against wall time (docs/accuracy-cost.md)
    rollcomp effects | schema       the effects registry / the scene reference as Markdown

Exit codes: 0 success, 1 failure of a computation or a verification case, 2 bad input (scene, arguments, a stage
that is not built yet, an input file that is missing, incomplete or from a failed run), 130 / 143 stopped by SIGINT /
SIGTERM (one line: where it stopped and how to resume; pipeline/interrupt.py).
"""
from __future__ import annotations

import argparse
import importlib
import json
import os
import sys
import traceback
from pathlib import Path

import h5py  # noqa: F401  -- before any dolfinx import: the dolfinx wheel's HDF5 otherwise breaks h5py
import numpy as np

from . import interrupt
from .effects import effects_markdown
from .provenance import package_version
from .report import write_report
from .scene import SceneError, load_scene, resolved_yaml, scene_markdown
from .stages import STAGES, UsageError, stage_available
from .stages import log as _log
from .stages import module_exists as _module_exists
from .stages import run_stage as _run_stage
from .study import STAGES as STUDY_STAGES
from .study import merge_ladders, run_base_stage, run_study, splice_docs, write_markdown
from .summary import run_summary
from .verification import catalogue_markdown, catalogue_of

__all__ = ["main", "STAGES", "stage_available", "results_dir"]

#: verification modules per stage (each has run_cases(quick) -> list of case dicts)
VERIFY = {
    "dem": ("dem.verify", "dem.walls.verify", "dem.verify_cohesion"),
    "cg": ("coarse_grain.verify",),
    "fem": ("fem.verify_material", "fem.verify", "fem.verify_periodic"),
}


def results_dir(scene, root: str | os.PathLike = "results") -> Path:
    return Path(root) / scene.name


def _load(path):
    return load_scene(path)


# ------------------------------------------------------------------------------------------------ commands
def _cg_preflight(scene) -> None:
    """The CG stage's settings check (``coarse_grain.settings.settings_from_scene(...).validate()``)."""
    from coarse_grain.settings import settings_from_scene  # coarse_grain compiles numba kernels on import

    try:
        settings_from_scene(scene)
    except ValueError as exc:
        raise ValueError(f"cg: got settings the CG stage refuses; {exc}") from None


def _conveyor_preflight(scene) -> None:
    """The chapter-2 conveyor runner's checks of its settings and geometry (dem.scenes.conveyor)."""
    from dem.scenes import conveyor  # dem loads numba: only for a conveyor scene

    conveyor.ConveyorSettings.from_scene(scene)
    conveyor.conveyor_geometry(scene)


def preflight_problems(scene, engine: str | None = None) -> list[str]:
    """Every refusal that a stage which runs this scene would make before its work, from the scene alone (no stage
    output read, nothing run): one message per problem, each ``KEY: got VALUE; what is allowed``.

    B050H scenes: the DEM (``dem.stage.preflight``: geometry, pair laws, time-step guard), the CG settings and the
    FEM (``fem.stage.preflight``: settings, overfeed estimate of a uniform inlet). Conveyor scenes (which the
    dem/cg/fem stages do not run): the conveyor runner's settings and geometry.
    """
    if getattr(scene.device, "kind", None) == "conveyor":
        checks = [("dem.scenes.conveyor", _conveyor_preflight)]
    else:
        checks = [(STAGES["dem"][0], lambda sc: importlib.import_module("dem.stage").preflight(sc, engine)),
                  (STAGES["cg"][0], _cg_preflight),
                  (STAGES["fem"][0], lambda sc: importlib.import_module("fem.stage").preflight(sc))]
    problems = []
    for module, check in checks:
        if not _module_exists(module):
            continue
        try:
            check(scene)
        except ValueError as exc:
            problems += [str(p) for p in getattr(exc, "problems", None) or [exc]]
    return problems


class SceneRefused(ValueError):
    """A stage of the chain would refuse the scene (``preflight_problems``): exit code 2."""


def _refusal(source, problems: list[str]) -> str:
    n = len(problems)
    return (f"{source}: {n} problem{'s' if n != 1 else ''} a stage would refuse:\n"
            + "\n".join(f"  - {p}" for p in problems))


def _refuse(source, scene, engine: str | None = None) -> None:
    """Raise :class:`SceneRefused` if any stage of the chain would refuse ``scene``: a stage command checks the
    whole chain first, so that a scene the FEM refuses does not run the DEM and the CG first."""
    problems = preflight_problems(scene, engine)
    if problems:
        raise SceneRefused(_refusal(source, problems))


def cmd_check(args) -> int:
    scene = _load(args.scene)
    problems = preflight_problems(scene)
    if problems:
        _log(_refusal(args.scene, problems))
        return 2
    sys.stdout.write(resolved_yaml(scene))
    _log(f"{args.scene}: valid scene {scene.name!r} (fidelity {scene.fidelity})")
    return 0


def cmd_stage(args) -> int:
    scene = _load(args.scene)
    kw = {}
    if args.command == "dem" and getattr(args, "engine", None):
        kw["engine"] = args.engine
        if args.np:
            kw["np"] = args.np
        if args.dry_run:
            kw["dry_run"] = True
    _refuse(args.scene, scene, kw.get("engine"))
    _run_stage(args.command, scene, results_dir(scene, args.results), **kw)
    return 0


def cmd_figures(args) -> int:
    scene = _load(args.scene)
    if not _module_exists("pipeline.figures"):
        raise UsageError("figures are not built yet")
    from . import figures  # after its module_exists check above ("not built yet")

    only = args.only.split(",") if args.only else None
    if only:
        known = figures.figures_for(scene)
        unknown = [n for n in only if n not in known]
        if unknown:
            raise UsageError(f"unknown figure(s) {', '.join(unknown)}; known: {', '.join(known)}")
    made, missing = figures.make_all(scene, results_dir(scene, args.results), only)
    for path in made:
        print(path)
    for name, why in missing:
        _log(f"figure {name}: not made ({why})")
    if only and missing:
        return 1
    return 0


def cmd_report(args) -> int:
    scene = _load(args.scene)
    path = write_report(scene, results_dir(scene, args.results))
    print(path)
    return 0


def cmd_run(args) -> int:
    scene = _load(args.scene)
    _refuse(args.scene, scene)
    root = results_dir(scene, args.results)
    missing, n_figures = [], None
    for stage in STAGES:
        if not stage_available(stage):
            missing.append(stage)
            continue
        if stage == "cg" and not (root / "dem" / "particles.h5").exists():
            missing.append("cg (no DEM output)")
            continue
        _run_stage(stage, scene, root)
    if _module_exists("pipeline.figures"):
        from . import figures  # after its module_exists check above ("not built yet")

        made, _ = figures.make_all(scene, root)
        n_figures = len(made)
    else:
        missing.append("figures")
    report = write_report(scene, root)
    print(run_summary(scene.name, root, report, n_figures, missing))   # the key numbers and where the report is
    return 0


def collect_cases(stage: str, quick: bool) -> tuple[list[dict], list[str]]:
    """Run the verification cases of ``stage``; returns (cases, verify modules that were not found)."""
    cases, absent = [], []
    for modname in VERIFY[stage]:
        if not _module_exists(modname):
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


def cmd_verify_list(args) -> int:
    """The catalogued cases as Markdown (docs/verification.md links the stage pages that embed it); runs no case."""
    stages = list(VERIFY) if args.stage == "all" else [args.stage]
    missing = [m for st in stages for m in VERIFY[st] if not _module_exists(m)]
    for m in missing:
        _log(f"verify: FAIL: verification module {m} not found (listed in pipeline.cli.VERIFY)")
    print(catalogue_markdown({st: tuple(m for m in VERIFY[st] if m not in missing) for st in stages}), end="")
    return 1 if missing else 0


def cmd_verify(args) -> int:
    if args.list:
        return cmd_verify_list(args)
    stages = list(VERIFY) if args.stage == "all" else [args.stage]
    cases, absent = [], []
    for st in stages:
        c, a = collect_cases(st, args.quick)
        cases += c
        absent += a
    for a in absent:
        _log(f"verify: FAIL: verification module {a} not found (listed in pipeline.cli.VERIFY)")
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


def cmd_study(args) -> int:
    scene = _load(args.scene)
    if args.merge_into and not args.from_csv:
        raise UsageError("--merge-into needs --from-csv (the study CSV whose ladders are merged in)")
    if args.from_csv:  # tables and plots from a finished study's CSV (the data committed with the docs): no runs
        csv_path = Path(args.from_csv)
        if not csv_path.is_file():
            raise UsageError(f"--from-csv: {csv_path} is not a file (a study's accuracy_cost.csv)")
        if args.merge_into:  # one ladder continued elsewhere: its rows into the finished (committed) table
            knobs = tuple(x for x in (args.ladders or "").split(",") if x)
            if not knobs or not Path(args.merge_into).is_file():
                raise UsageError(f"--merge-into {args.merge_into}: needs an existing study CSV and --ladders "
                                 f"(parts of the knob names to merge), got --ladders {args.ladders!r}")
            try:
                csv_path = merge_ladders(Path(args.merge_into), csv_path, knobs)
            except ValueError as exc:
                raise UsageError(f"--merge-into: {exc}") from exc
        if args.docs:
            print(write_markdown(csv_path, Path(args.docs), scene))
        if args.splice:
            print(splice_docs(csv_path, Path(args.splice), scene, args.img))
        return 0
    stages = tuple(args.stages.split(","))
    bad = [s for s in stages if s not in STUDY_STAGES]
    if bad:
        raise UsageError(f"--stages: unknown stage(s) {', '.join(bad)}; allowed: {', '.join(STUDY_STAGES)}")
    for st in ({"pipeline": "fem"}.get(s, s) for s in stages):
        if not stage_available(st):
            raise UsageError(f"stage {st!r} is not built yet; the study needs it")
    root = results_dir(scene, args.results)
    needed = {"dem": ["dem", "cg"], "cg": ["dem"], "fem": ["dem", "cg"],  # dem: the base run is the noise floor
              "pipeline": ["dem", "cg"]}
    for st in stages if not args.no_run else ():  # upstream outputs of the base scene, reused by the ladders
        for up in needed.get(st, []):
            if not (root / up / "metrics.json").exists():
                _log(f"study: running the base scene's {up} stage first")
                run_base_stage(up, scene, root, _run_stage)
    only = tuple(x for x in args.ladders.split(",") if x) if args.ladders else None
    if args.no_run:
        only = ("\0",)    # no knob contains it: every finished rung is read back, nothing runs
    csv_path = run_study(scene, root, stages, quick=args.quick, log=_log, only=only)
    print(csv_path)
    if args.docs:
        print(write_markdown(csv_path, Path(args.docs), scene))
    if args.splice:
        print(splice_docs(csv_path, Path(args.splice), scene, args.img, plots_dir=csv_path.parent))
    return 0


def cmd_gallery(args) -> int:
    """Small copies of a scene's figures for the README (docs/gallery/), regenerated by `make gallery`."""
    from PIL import Image  # Pillow (matplotlib's dependency): only the gallery needs it

    scene = _load(args.scene)
    src = results_dir(scene, args.results) / "figures"
    figs = sorted(src.glob("fig*.png"))
    if not figs:
        raise UsageError(f"no figures in {src}: run `rollcomp run {args.scene}` (or snakemake) first")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    for old in out.glob("fig*.png"):
        old.unlink()
    for f in figs:
        with Image.open(f) as im:
            im = im.convert("RGB")
            im.thumbnail((args.width, args.width * 2), Image.LANCZOS)
            im = im.quantize(colors=256, method=Image.Quantize.MEDIANCUT)   # palette PNG: ~3x smaller
            tmp = out / f".{f.name}.tmp"
            im.save(tmp, format="PNG", optimize=True)
            os.replace(tmp, out / f.name)
        print(out / f.name)
    return 0


def cmd_effects(args) -> int:
    sys.stdout.write(effects_markdown())
    return 0


def cmd_schema(args) -> int:
    sys.stdout.write(scene_markdown())
    return 0


# ------------------------------------------------------------------------------------------------ parser
def _version() -> str:
    return package_version()


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rollcomp", description="Roll-compaction simulation: screw-feeder DEM -> "
                                "coarse graining -> FEniCSx Drucker-Prager Cap nip model.",
                                epilog="Exit codes: 0 ok, 1 computation or verification failed, 2 bad input, "
                                "130/143 interrupted (SIGINT/SIGTERM).")
    p.add_argument("--results", default="results", help="root folder of the outputs (default: results)")
    p.add_argument("--version", action="version", version=f"rollcomp {_version()}")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def scene_cmd(name, help_, func):
        sp = sub.add_parser(name, help=help_, description=help_)
        sp.add_argument("scene", help="scene file (YAML), e.g. scenes/b050h_quick.yaml")
        sp.add_argument("--results", default=argparse.SUPPRESS, help="root folder of the outputs")
        sp.set_defaults(func=func)
        return sp

    scene_cmd("check", "validate a scene file and print it with all defaults filled in", cmd_check)
    dem = scene_cmd("dem", "run the DEM stage (" + STAGES["dem"][1] + ")", cmd_stage)
    dem.add_argument("--engine", choices=["numba", "liggghts"], default=None,
                     help="DEM engine (default: the scene's dem.engine)")
    dem.add_argument("--np", type=int, default=None, help="MPI ranks for --engine liggghts")
    dem.add_argument("--dry-run", action="store_true", help="with --engine liggghts: write the deck, print the "
                                                             "command, do not run")
    scene_cmd("cg", "run the coarse-graining stage (" + STAGES["cg"][1] + ")", cmd_stage)
    scene_cmd("fem", "run the FEM stage (" + STAGES["fem"][1] + ")", cmd_stage)
    fg = scene_cmd("figures", "make the thesis figures that the existing outputs allow", cmd_figures)
    fg.add_argument("--only", default=None, help="comma-separated figure names, e.g. fig3_6,fig3_15")
    scene_cmd("report", "write results/<scene>/report.md and report.html", cmd_report)
    scene_cmd("run", "run every stage that exists, in order, then the figures", cmd_run)

    v = sub.add_parser("verify", help="run the physics verification cases", description="Run the physics "
                       "verification cases of a stage (docs/verification.md). Exit 0 all pass, 1 any fails.")
    v.add_argument("stage", nargs="?", default="all", choices=["dem", "cg", "fem", "all"])
    v.add_argument("--json", action="store_true", help="print one JSON report on standard output")
    v.add_argument("--quick", action="store_true", help="the fast CI subset")
    v.add_argument("--list", action="store_true", help="list the cases (name, quantity, tolerance, reference) as "
                   "Markdown without running them (the stage pages of docs/verification.md)")
    v.set_defaults(func=cmd_verify)

    ga = scene_cmd("gallery", "copy small versions of a scene's figures into docs/gallery/ (README)", cmd_gallery)
    ga.add_argument("--out", default="docs/gallery", help="folder of the small PNGs")
    ga.add_argument("--width", type=int, default=720, help="width in pixels (720: the notes under the figures "
                    "stay legible)")

    st = sub.add_parser("study", help="fidelity studies (accuracy against cost)",
                        description="Run the fidelity ladders of a scene and record error against wall time.")
    st.add_argument("study", choices=["accuracy-cost"])
    st.add_argument("scene", help="base scene file")
    st.add_argument("--stages", default="dem,cg,fem,pipeline", help="comma-separated stages whose ladders run "
                    "(pipeline: the ribbon density map end to end, on the DEM ladders' runs)")
    st.add_argument("--quick", action="store_true", help="two rungs per ladder")
    st.add_argument("--ladders", default=None, help="comma-separated parts of knob names: run only those ladders "
                                                    "(rungs already in the study folder are read back, not rerun)")
    st.add_argument("--docs", default=None, help="also write the Markdown table to this path")
    st.add_argument("--splice", default=None, help="write this scene's generated part (tables, plots, CSV copy) "
                    "into this Markdown file between its BEGIN/END GENERATED markers "
                    "(docs/notes/2026-12-accuracy-cost-tables.md)")
    st.add_argument("--img", default=None, help="folder of the copied plots and CSV (default: <splice dir>/img)")
    st.add_argument("--no-run", action="store_true", help="run no rung: rebuild the CSV, plots and tables from the "
                    "finished rungs in the study folder")
    st.add_argument("--from-csv", default=None, help="run nothing: tables and plots from this finished "
                    "accuracy_cost.csv (e.g. docs/img/accuracy_cost_quick.csv)")
    st.add_argument("--merge-into", default=None, help="with --from-csv and --ladders: replace those ladders' rows "
                    "of this finished study CSV by the --from-csv ones (others kept as they are), re-mark the noise, "
                    "then --docs/--splice from it")
    st.add_argument("--results", default=argparse.SUPPRESS, help="root folder of the outputs")
    st.set_defaults(func=cmd_study)

    e = sub.add_parser("effects", help="print the effects registry as Markdown")
    e.set_defaults(func=cmd_effects)
    s = sub.add_parser("schema", help="print the scene-file reference as Markdown")
    s.set_defaults(func=cmd_schema)
    return p


def _interrupted(args, signum: int, where: str = "", resume: str = "") -> int:
    """One line for a command stopped by a signal (where, how to go on); the exit code 128 + signal."""
    exc = interrupt.Interrupted(signum, where, resume)
    line = f"rollcomp {args.command}: {exc}"
    scene = getattr(args, "scene", None)
    if scene and args.command in (*STAGES, "run"):
        line += f" (rerun: rollcomp {args.command} {scene})" if where or resume else \
            f"; no output of the interrupted step was completed (rerun: rollcomp {args.command} {scene})"
    _log(line)
    return exc.exit_code


def _is_stage_failure(exc) -> bool:
    """A computation that stopped on its own guard (the DEM's overlap or non-finite watch): one line, exit 1."""
    eng = sys.modules.get("dem.engine")
    return eng is not None and isinstance(exc, eng.SimulationError)


def main(argv=None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: 2 on usage errors, 0 on --help
        return int(exc.code or 0)
    with interrupt.handling():  # SIGINT/SIGTERM: a clean stop, exit 130/143 (pipeline/interrupt.py)
        code = _dispatch(args)
        if code < 128 and interrupt.pending() is not None:   # the signal came as the command finished
            return _interrupted(args, interrupt.pending(), "after the command had finished",
                                "its outputs are complete")
        return code


def _dispatch(args) -> int:
    try:
        return int(args.func(args) or 0)
    except interrupt.Interrupted as exc:
        return _interrupted(args, exc.signum, exc.where, exc.resume)
    except KeyboardInterrupt:
        if interrupt.pending() is not None:
            return _interrupted(args, interrupt.pending())
        _log(f"rollcomp {args.command}: interrupted")
        return 130
    except SceneError as exc:
        _log(str(exc))
        return 2
    except UsageError as exc:
        _log(f"rollcomp {args.command}: {exc}")
        return 2
    except ValueError as exc:  # input errors raised by the stages name key, value and what is allowed
        _log(f"rollcomp {args.command}: error: {exc}")
        return 2
    except Exception as exc:
        if interrupt.pending() is not None:   # an error that the signal caused on its way through compiled code
            return _interrupted(args, interrupt.pending())
        if _is_stage_failure(exc):
            _log(f"rollcomp {args.command}: failed: {exc} (metrics.json has the status and the cause)")
            return 1
        traceback.print_exc()
        return 1


if __name__ == "__main__":
    sys.exit(main())
