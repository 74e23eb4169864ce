"""The conveyor stage (``rollcomp conveyor SCENE``): one sweep point of a chapter-2 conveyor scene, or only its
settled bed. The bed is filled and settled with the screw at rest (``settle``) or read from ``settled`` (made and
kept there when missing, optionally tiled along the axis), cut at the fill level ε = y/R_C (eq. 2.1), and the
screw run measures the point (``run_point``: ⟨V̇⟩ in m³/s, levels, velocities in m/s, efficiencies); the point goes
to ``outdir/point.json``, the bed to ``settled`` (default ``outdir/settled.npz``)."""
from __future__ import annotations

import math
import sys
from pathlib import Path

from .files import read_settled, write_json, write_settled
from .formulas import epsilon_from_fill, fill_from_epsilon
from .geometry import conveyor_geometry
from .run import run_point, settle, tile_bed
from .settings import ConveyorError, ConveyorSettings

__all__ = ["run"]


def _log(msg: str) -> None:
    print(msg, file=sys.stderr, flush=True)


def run(scene, outdir, *, settings: ConveyorSettings | None = None, fill: float | None = None,
        epsilon: float | None = None, omega_rpm: float | None = None, shaft_radius: float | None = None,
        mu_pc: float | None = None, settled=None, settle_only: bool = False, tile: int | None = None,
        scene_path: str = "") -> dict:
    """Run one point of ``scene`` into ``outdir``; returns the point (or, with ``settle_only``, the bed's path).

    ``settings``: run settings (default: the scene's ``device.procedure``); ``fill`` f in (0, 1] (ε = 2f − 1) or
    ``epsilon`` (default ``device.fill_level``); ``omega_rpm``, ``shaft_radius`` (m) and ``mu_pc`` override the
    scene; ``tile``: the bed at ``settled`` (fewer pitches) repeated this many times along the axis;
    ``scene_path``: recorded in the point as ``scene``. Bad input raises :class:`ConveyorError` before any work.
    """
    st = settings or ConveyorSettings.from_scene(scene)
    if fill is not None and epsilon is not None:
        raise ConveyorError(f"fill = {fill!r} and epsilon = {epsilon!r}: give one of them")
    eps = (epsilon_from_fill(fill) if fill is not None else
           fill_from_epsilon(epsilon if epsilon is not None else scene.device.fill_level) * 2 - 1)
    if omega_rpm is not None and not (math.isfinite(omega_rpm) and omega_rpm > 0):
        raise ConveyorError(f"omega_rpm = {omega_rpm!r}: must be > 0 rpm")
    if mu_pc is not None and not (math.isfinite(mu_pc) and mu_pc >= 0):
        raise ConveyorError(f"mu_pc = {mu_pc!r}: must be >= 0")
    conveyor_geometry(scene, st.n_pitches, shaft_radius=shaft_radius)      # validates the shaft radius
    out = Path(outdir)
    bed = None
    spath = Path(settled) if settled else out / "settled.npz"
    if spath.exists():
        bed = read_settled(spath)
        if "L" not in bed:           # beds written before L was stored
            bed["L"] = int(bed["n_pitches"]) * scene.device.screw.pitch
        if tile:
            bed = tile_bed(bed, tile, seed=scene.seed)
        want_rs = shaft_radius if shaft_radius is not None else scene.device.screw.shaft_radius
        if abs(float(bed["R_S"]) - want_rs) > 1e-12 or int(bed["n_pitches"]) != st.n_pitches:
            raise ConveyorError(f"settled {spath}: bed made for R_S = {bed['R_S']}, n_pitches = "
                                f"{bed['n_pitches']}; asked R_S = {want_rs}, n_pitches = {st.n_pitches}")
    if tile and bed is None:
        raise ConveyorError(f"tile = {tile}: needs an existing settled bed to tile ({spath} is missing)")
    if bed is None:
        bed = settle(scene, st, shaft_radius=shaft_radius, log=_log)
        write_settled(spath, bed)
    if settle_only:
        return {"settled": str(spath)}
    res = run_point(scene, st, bed, epsilon=eps, omega_rpm=omega_rpm, mu_pc=mu_pc, log=_log)
    res["scene"] = str(scene_path)
    write_json(out / "point.json", res)
    return res
