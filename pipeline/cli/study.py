"""``rollcomp study accuracy-cost SCENE``: the fidelity ladders of ``pipeline.study`` (error against CPU time), run
or rebuilt from a finished study's CSV, with its Markdown table and the spliced docs part."""
from __future__ import annotations

from pathlib import Path

from ..scene import load_scene
from ..stages import UsageError, log, results_dir, run_stage, stage_available
from ..study import STAGES as STUDY_STAGES
from ..study import merge_ladders, run_base_stage, run_study, splice_docs, write_markdown

__all__ = ["cmd_study"]


def cmd_study(args) -> int:
    scene = load_scene(args.scene)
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
                log(f"study: running the base scene's {up} stage first")
                run_base_stage(up, scene, root, run_stage)
    only = tuple(x for x in args.ladders.split(",") if x) if args.ladders else None
    if args.no_run:
        only = ("\0",)    # no knob contains it: every finished rung is read back, nothing runs
    csv_path = run_study(scene, root, stages, quick=args.quick, log=log, only=only)
    print(csv_path)
    if args.docs:
        print(write_markdown(csv_path, Path(args.docs), scene))
    if args.splice:
        print(splice_docs(csv_path, Path(args.splice), scene, args.img, plots_dir=csv_path.parent))
    return 0
