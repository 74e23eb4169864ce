"""``python -m dem.scenes.conveyor``: one sweep point (or the settled bed) of a conveyor scene."""
from __future__ import annotations

import argparse
import math
import sys
from dataclasses import replace
from pathlib import Path

from pipeline.scene import load_scene

from .files import read_settled, write_json, write_settled
from .formulas import epsilon_from_fill, fill_from_epsilon
from .geometry import conveyor_geometry
from .run import run_point, settle, tile_bed
from .settings import ConveyorError, ConveyorSettings

__all__ = ["settings_from_args", "main"]


def settings_from_args(a, scene=None) -> ConveyorSettings:
    """Run settings: the scene's ``device.procedure`` (when ``scene`` is given), overridden by the CLI flags."""
    kw = {}
    for name in ("n_pitches", "settle_time", "settle_rounds", "transient_time", "gather_time", "snapshot_interval",
                 "level_window", "threads", "dt"):
        val = getattr(a, name, None)
        if val is not None:
            kw[name] = val
    if scene is not None:
        return ConveyorSettings.from_scene(scene, **kw)
    return replace(ConveyorSettings(), **kw).validate()


def main(argv=None) -> int:
    """``python -m dem.scenes.conveyor SCENE --fill F --omega-rpm W --out DIR``: one sweep point, written
    atomically to DIR/point.json; ``--settle-only`` writes the settled bed DIR/settled.npz (reused by points given
    ``--settled``)."""
    ap = argparse.ArgumentParser(prog="python -m dem.scenes.conveyor", description=main.__doc__)
    ap.add_argument("scene")
    ap.add_argument("--out", required=True, help="output folder")
    grp = ap.add_mutually_exclusive_group()
    grp.add_argument("--fill", type=float, help="fill fraction f in (0, 1]; ε = 2f − 1")
    grp.add_argument("--epsilon", type=float, help="fill level ε = y/R_C (eq. 2.1); default device.fill_level")
    ap.add_argument("--omega-rpm", type=float, help="screw speed (rpm); default device.screw.omega_rpm")
    ap.add_argument("--shaft-radius", type=float, help="R_S (m); default device.screw.shaft_radius")
    ap.add_argument("--mu-pc", type=float, help="particle-conveyor sliding friction; default contacts")
    ap.add_argument("--settled", help="settled bed .npz to start from (made and kept here if missing)")
    ap.add_argument("--settle-only", action="store_true")
    ap.add_argument("--tile", type=int, help="use --settled (a bed of fewer pitches) tiled this many times along "
                                             "the axis (tile_bed); --n-pitches must be the tiled count")
    for name, typ in (("n-pitches", int), ("settle-time", float), ("settle-rounds", int), ("transient-time", float),
                      ("gather-time", float), ("snapshot-interval", float), ("level-window", float),
                      ("threads", int), ("dt", float)):
        ap.add_argument(f"--{name}", type=typ)
    a = ap.parse_args(argv)

    def log(msg):
        print(msg, file=sys.stderr, flush=True)
    try:
        scene = load_scene(a.scene)
        st = settings_from_args(a, scene)
        eps = (epsilon_from_fill(a.fill) if a.fill is not None else
               fill_from_epsilon(a.epsilon if a.epsilon is not None else scene.device.fill_level) * 2 - 1)
        if a.omega_rpm is not None and not (math.isfinite(a.omega_rpm) and a.omega_rpm > 0):
            raise ConveyorError(f"--omega-rpm = {a.omega_rpm!r}: must be > 0 rpm")
        if a.mu_pc is not None and not (math.isfinite(a.mu_pc) and a.mu_pc >= 0):
            raise ConveyorError(f"--mu-pc = {a.mu_pc!r}: must be >= 0")
        conveyor_geometry(scene, st.n_pitches, shaft_radius=a.shaft_radius)      # validates the shaft radius
        out = Path(a.out)
        settled = None
        spath = Path(a.settled) if a.settled else out / "settled.npz"
        if spath.exists():
            settled = read_settled(spath)
            if "L" not in settled:           # beds written before L was stored
                settled["L"] = int(settled["n_pitches"]) * scene.device.screw.pitch
            if a.tile:
                settled = tile_bed(settled, a.tile, seed=scene.seed)
            want_rs = a.shaft_radius if a.shaft_radius is not None else scene.device.screw.shaft_radius
            if abs(float(settled["R_S"]) - want_rs) > 1e-12 or int(settled["n_pitches"]) != st.n_pitches:
                raise ConveyorError(f"--settled {spath}: bed made for R_S = {settled['R_S']}, n_pitches = "
                                    f"{settled['n_pitches']}; asked R_S = {want_rs}, n_pitches = {st.n_pitches}")
        if a.tile and settled is None:
            raise ConveyorError(f"--tile {a.tile}: needs an existing --settled bed to tile ({spath} is missing)")
        if settled is None:
            settled = settle(scene, st, shaft_radius=a.shaft_radius, log=log)
            write_settled(spath, settled)
        if a.settle_only:
            return 0
        res = run_point(scene, st, settled, epsilon=eps, omega_rpm=a.omega_rpm, mu_pc=a.mu_pc, log=log)
        res["scene"] = str(a.scene)
        write_json(out / "point.json", res)
    except ValueError as exc:   # ConveyorError, SceneError, DemInputError
        log(f"error: {exc}")
        return 2
    return 0
