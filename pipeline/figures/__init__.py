"""Thesis figures reproduced by the pipeline: one file per figure, named after it (fig3_15.png for figure 3.15),
plus ``fem_periods`` (not in the thesis: the FEM's mass budget per screw period, how far the nip got towards its
periodic state).

``FIGURES`` is the registry of the B050H press (chapter 3), ``CONVEYOR_FIGURES`` that of the chapter-2 conveyor
(fig2_*, from the conveyor sweep), ``REGISTRY`` both and ``figures_for(scene)`` those of the scene's device: figure
name -> (what it shows, the stage outputs it needs, the function that draws it).
Each drawing function has the signature ``draw(scene, root: Path, out: Path) -> None`` where ``root`` is
``results/<scene>/``; the stage-specific plotting lives in ``pipeline/figures/{dem,cg,fem}.py``.
"""
from __future__ import annotations

import importlib
import json
from dataclasses import dataclass
from pathlib import Path

from ..atomic import atomic_path, write_json
from .caveats import FIGURE_KEYS, SELF_NOTED, append_note_png, figure_note

__all__ = ["FIGURES", "CONVEYOR_FIGURES", "REGISTRY", "Figure", "figures_for", "make_all", "make_one", "caption",
           "write_index"]


@dataclass(frozen=True)
class Figure:
    name: str
    title: str
    needs: tuple[str, ...]      # paths relative to results/<scene>/
    func: str                   # "module:function"
    device: str = "b050h"       # the scene's device.kind the figure belongs to


FIGURES: dict[str, Figure] = {f.name: f for f in (
    Figure("fig3_3", "Vertical section of a steady-state snapshot coloured by v_z", ("dem/particles.h5",),
           "pipeline.figures.dem:fig3_3"),
    Figure("fig3_6", "Relative deviation Σ(V̇(z;t)) of the volume throughput against time (eq. 3.9)",
           ("dem/throughput.h5",), "pipeline.figures.dem:fig3_6"),
    Figure("fig3_7", "Outlet slice at z1 with the CG grid and one CG snapshot of v_z",
           ("cg/profiles.h5",), "pipeline.figures.cg:fig3_7"),
    Figure("fig3_8", "Phase-averaged CG v_z at t* = 0, T_S/3, 2T_S/3 (eq. 3.11)", ("cg/inlet_fields.h5",),
           "pipeline.figures.cg:fig3_8"),
    Figure("fig3_9", "Time-averaged cylindrical velocity components against z (eq. 3.12)", ("cg/profiles.h5",),
           "pipeline.figures.cg:fig3_9"),
    Figure("fig3_10", "v_x(t) on the planes z0, z1, z2", ("cg/profiles.h5",), "pipeline.figures.cg:fig3_10"),
    Figure("fig3_11", "CG field against the FEM inlet nodes (Keys transfer, eq. 3.14)",
           ("cg/inlet_fields.h5",), "pipeline.figures.cg:fig3_11"),
    # not a thesis figure: is the screw's period in the inlet field, node by node?
    Figure("inlet_harmonic", "First harmonic of the inlet v_z at the screw frequency: amplitude and phase, "
           "unresolved nodes hatched", ("cg/inlet_fields.h5",), "pipeline.figures.cg:inlet_harmonic"),
    Figure("fig3_13", "FEM inlet v_z at three phases", ("fem/nip.h5",), "pipeline.figures.fem:fig3_13"),
    Figure("fig3_14", "Axial velocity, contact pressure and relative density at the outlet at two times",
           ("fem/nip.h5",), "pipeline.figures.fem:fig3_14"),
    Figure("fig3_15", "Ribbon maps of relative density and pressure over width and time, traces A and B",
           ("fem/nip.h5",), "pipeline.figures.fem:fig3_15"),
    # not a thesis figure: how far the FEM got towards its periodic state (the largest FEM error measured on quick)
    Figure("fem_periods", "FEM mass budget, ribbon density and peak pressure per screw period",
           ("fem/metrics.json",), "pipeline.figures.fem:fem_periods"),
)}


# Chapter 2 (device.kind: conveyor): drawn from the quick sweep's points (workflow/rules/conveyor.smk)
_SWEEP = ("conveyor/quick/sweep.json",)
CONVEYOR_FIGURES: dict[str, Figure] = {f.name: f for f in (
    Figure("fig2_4", "Mean volume throughput against the fill level for the screw speeds", _SWEEP,
           "pipeline.figures.conveyor:fig2_4", "conveyor"),
    Figure("fig2_5", "Throughput per screw speed against the fill level (collapse over ω), three shafts", _SWEEP,
           "pipeline.figures.conveyor:fig2_5", "conveyor"),
    Figure("fig2_6", "Left and right particle levels against the fill level", _SWEEP,
           "pipeline.figures.conveyor:fig2_6", "conveyor"),
    Figure("fig2_7", "Level ratio h_R/h_L against the fill level", _SWEEP, "pipeline.figures.conveyor:fig2_7",
           "conveyor"),
    Figure("fig2_8", "Normalised axial and radial velocities (eq. 2.3) against the fill level", _SWEEP,
           "pipeline.figures.conveyor:fig2_8", "conveyor"),
    Figure("fig2_9", "Conveying efficiency η and η/0.63 (eqs. 2.4-2.5) against the fill level", _SWEEP,
           "pipeline.figures.conveyor:fig2_9", "conveyor"),
    Figure("fig2_10", "Throughput against the fill level for particle-conveyor frictions", _SWEEP,
           "pipeline.figures.conveyor:fig2_10", "conveyor"),
    Figure("fig2_14", "Efficiency against the fill level for particle-conveyor frictions", _SWEEP,
           "pipeline.figures.conveyor:fig2_14", "conveyor"),
)}
REGISTRY: dict[str, Figure] = {**FIGURES, **CONVEYOR_FIGURES}


def figures_for(scene) -> dict[str, Figure]:
    """The registered figures of the scene's device (FIGURES for the B050H press, CONVEYOR_FIGURES for the
    conveyor)."""
    kind = getattr(getattr(scene, "device", None), "kind", "b050h")
    return {n: f for n, f in REGISTRY.items() if f.device == kind}


def caption(scene) -> str:
    """The caption line every figure carries: scene and fidelity."""
    return f"scene {scene.name} (fidelity: {scene.fidelity})"


def _resolve(spec: str):
    mod, _, fn = spec.partition(":")
    try:
        module = importlib.import_module(mod)
    except ModuleNotFoundError as exc:
        if exc.name == mod or mod.startswith(str(exc.name)):
            return None
        raise
    return getattr(module, fn, None)


def make_one(name: str, scene, root: Path) -> Path:
    """Draw figure ``name`` into ``root/figures/<name>.png``; raise ``FileNotFoundError``/``LookupError``."""
    known = figures_for(scene)
    if name not in known:
        raise LookupError(f"unknown figure {name!r} for device {scene.device.kind!r}; known: {', '.join(known)}")
    fig = known[name]
    missing = [n for n in fig.needs if not (root / n).exists()]
    if missing:
        raise FileNotFoundError(f"needs {', '.join(missing)}")
    func = _resolve(fig.func)
    if func is None:
        raise LookupError(f"its drawing function {fig.func} is not built yet")
    out = root / "figures" / f"{name}.png"
    with atomic_path(out) as tmp:
        func(scene, root, tmp)
        if name in FIGURE_KEYS and not fig.func.startswith(SELF_NOTED):   # what the scene cannot reproduce
            append_note_png(tmp, figure_note(scene, name, root, width=10_000))
    return out


def make_all(scene, root: Path, only: list[str] | None = None) -> tuple[list[Path], list[tuple[str, str]]]:
    """Draw every figure whose inputs exist; returns (made paths, [(name, why not)]) and writes an index."""
    import matplotlib  # matplotlib: only where figures are drawn

    matplotlib.use("Agg")
    root = Path(root)
    made, skipped = [], []
    for name in only or figures_for(scene):
        try:
            made.append(make_one(name, scene, root))
        except (FileNotFoundError, LookupError) as exc:
            skipped.append((name, str(exc)))
    (root / "figures").mkdir(parents=True, exist_ok=True)
    write_index(scene, root, {n: why for n, why in skipped})
    return made, skipped


def write_index(scene, root: Path, not_made: dict | None = None) -> dict:
    """``figures/index.json``: every figure file present (with its title) and why the others are missing.

    Rebuilt from the files on disk, so per-figure runs (the Snakemake ``figure`` rule) never lose each other's
    entries."""
    fdir = Path(root) / "figures"
    idx_path = fdir / "index.json"
    old = {}
    if idx_path.exists():
        try:
            old = json.loads(idx_path.read_text()).get("not_made", {})
        except (json.JSONDecodeError, AttributeError):
            old = {}
    made = {n: f.title for n, f in figures_for(scene).items() if (fdir / f"{n}.png").exists()}
    why = {**old, **(not_made or {})}
    index = {"scene": scene.name, "fidelity": scene.fidelity, "made": made,
             "not_made": {n: w for n, w in why.items() if n not in made}}
    write_json(idx_path, index)
    return index
