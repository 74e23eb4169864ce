"""The arguments of every ``rollcomp`` command (argparse), each bound to its handler."""
from __future__ import annotations

import argparse

from ..provenance import package_version
from ..stages import STAGES
from .commands import cmd_effects, cmd_figures, cmd_gallery, cmd_report, cmd_run, cmd_schema, cmd_stage
from .conveyor import SETTINGS_FLAGS, cmd_conveyor
from .preflight import cmd_check
from .study import cmd_study
from .verify import cmd_verify

__all__ = ["build_parser"]


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="rollcomp", description="Roll-compaction simulation: screw-feeder DEM -> "
                                "coarse graining -> FEniCSx Drucker-Prager Cap nip model.",
                                epilog="Exit codes: 0 ok, 1 computation or verification failed, 2 bad input, "
                                "130/143 interrupted (SIGINT/SIGTERM).")
    p.add_argument("--results", default="results", help="root folder of the outputs (default: results)")
    p.add_argument("--version", action="version", version=f"rollcomp {package_version()}")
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
    cv = scene_cmd("conveyor", "run one point of a chapter-2 conveyor scene (docs/conveyor.md): fill, settle, cut, "
                   "run the screw, measure; point.json in --out", cmd_conveyor)
    cv.add_argument("--out", default=None, help="output folder (default: results/<scene>/conveyor)")
    grp = cv.add_mutually_exclusive_group()
    grp.add_argument("--fill", type=float, help="fill fraction f in (0, 1]; ε = 2f − 1")
    grp.add_argument("--epsilon", type=float, help="fill level ε = y/R_C (eq. 2.1); default device.fill_level")
    cv.add_argument("--omega-rpm", type=float, help="screw speed (rpm); default device.screw.omega_rpm")
    cv.add_argument("--shaft-radius", type=float, help="R_S (m); default device.screw.shaft_radius")
    cv.add_argument("--mu-pc", type=float, help="particle-conveyor sliding friction; default contacts")
    cv.add_argument("--settled", help="settled bed .npz to start from (made and kept here if missing)")
    cv.add_argument("--settle-only", action="store_true", help="only fill and settle: write the bed, no point")
    cv.add_argument("--tile", type=int, help="use --settled (a bed of fewer pitches) tiled this many times along "
                                             "the axis; --n-pitches must be the tiled count")
    for flag, typ in SETTINGS_FLAGS.items():
        cv.add_argument(f"--{flag}", type=typ, help="run setting (default: device.procedure)")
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
