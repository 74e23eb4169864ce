"""What a figure of a non-paper scene cannot show as the thesis does, in words for the figure itself.

Two sources, both read off the run, never typed per scene:

1. the scene's departures from the thesis values that matter for the figure: the schema defaults of the keys in
   ``THESIS_KEYS`` are Tables 3.1–3.3's values (``pipeline.scene``), so a key whose value differs from its default
   is a departure ("r_P 1.5 mm (thesis 0.9)");
2. the run's own caveats (:func:`pipeline.run_caveats.caveats`: steady state not reached, continuity off, CG flux
   short of the crossings, FEM not periodic) from the ``metrics.json`` of the stages the figure is drawn from.

:func:`figure_note` returns the wrapped text (empty for a paper scene whose run has no caveat); the figure
modules put it under the figure (:func:`add_note`), and :func:`pipeline.figures.make_one` adds it in a strip under
the PNG of the others (:func:`append_note_png`).
"""
from __future__ import annotations

import json
import textwrap
from pathlib import Path

from pipeline.run_caveats import caveats

__all__ = ["THESIS_KEYS", "FIGURE_KEYS", "SELF_NOTED", "departures", "figure_note", "add_note", "append_note_png"]

#: dotted scene key -> (label, factor to the shown unit, unit); defaults = the thesis' values
THESIS_KEYS = {
    "particles.radius": ("r_P", 1e3, "mm"),
    "particles.youngs_modulus": ("Y_P", 1.0, "Pa"),
    "device.screw.length": ("screw length", 1e2, "cm"),
    "device.screw.casing_radius": ("R_C", 1e2, "cm"),
    "device.screw.omega_rpm": ("ω_S", 1.0, "rpm"),
    "device.rolls.gap_dem": ("DEM gap", 1e3, "mm"),
    "device.rolls.omega_rpm": ("ω_R", 1.0, "rpm"),
    "device.planes.z1": ("z1", 1e2, "cm"),
    "dem.loading.mode": ("loading", None, ""),
    "dem.gathering_periods": ("data over", 1.0, "T_S"),
    "cg.grid.size": ("CG square", 1e2, "cm"),
    "cg.n_periods": ("phase average over", 1.0, "T_S"),
}
_DEM = ("particles.radius", "particles.youngs_modulus", "device.screw.length", "device.screw.casing_radius",
        "device.screw.omega_rpm", "device.rolls.gap_dem", "dem.loading.mode", "dem.gathering_periods")
_CG = ("particles.radius", "particles.youngs_modulus", "device.rolls.gap_dem", "cg.grid.size", "cg.n_periods",
       "dem.gathering_periods")
_FEM = ("particles.radius", "particles.youngs_modulus", "device.rolls.gap_dem", "cg.n_periods")
#: figure -> (keys whose departures it shows, stages whose run caveats apply)
FIGURE_KEYS = {
    "fig3_3": (_DEM, ("dem",)),
    "fig3_6": (_DEM, ("dem",)),
    "fig3_7": (_CG, ("dem", "cg")),
    "fig3_8": (_CG, ("dem", "cg")),
    "fig3_9": (_CG + ("device.screw.length", "device.planes.z1"), ("dem", "cg")),
    "fig3_10": (_CG, ("dem", "cg")),
    "fig3_11": (_CG, ("dem", "cg")),
    "inlet_harmonic": (_CG, ("dem", "cg")),
    "fig3_13": (_FEM, ("dem", "cg", "fem")),
    "fig3_14": (_FEM, ("dem", "cg", "fem")),
    "fig3_15": (_FEM, ("dem", "cg", "fem")),
}


#: modules whose figures draw the note themselves; pipeline.figures.make_one appends it under the others
SELF_NOTED = ("pipeline.figures.dem", "pipeline.figures.cg")


def _lookup(scene, key):
    """(value, default) of a dotted key, or None where the scene has no such key (another device kind)."""
    obj = scene
    *path, last = key.split(".")
    for p in path:
        obj = getattr(obj, p, None)
        if obj is None:
            return None
    fields = getattr(type(obj), "model_fields", {})
    if last not in fields:
        return None
    return getattr(obj, last), fields[last].default


def _fmt(v, factor):
    if factor is None or not isinstance(v, (int, float)):
        return str(v)
    x = v * factor
    return f"{x:.3g}" if abs(x) < 1e4 else f"{x:.0e}".replace("e+0", "e").replace("e+", "e")


def departures(scene, keys=None) -> list[str]:
    """'label value unit (thesis default)' for every key of ``keys`` (default all of THESIS_KEYS) that differs."""
    out = []
    for key in keys or THESIS_KEYS:
        got = _lookup(scene, key)
        if got is None:
            continue
        value, default = got
        label, factor, unit = THESIS_KEYS[key]
        if value == default:
            continue
        u = f" {unit}" if unit else ""
        out.append(f"{label} {_fmt(value, factor)}{u} (thesis {_fmt(default, factor)})")
    return list(dict.fromkeys(out))


def _run_caveats(scene, root, stages) -> list[str]:
    if root is None:
        return []
    metrics = {}
    for st in stages:
        p = Path(root) / st / "metrics.json"
        if p.exists():
            try:
                metrics[st] = json.loads(p.read_text())
            except json.JSONDecodeError:
                continue
    return [c for c in caveats(scene, metrics) if not c.startswith("Fidelity")]


def figure_note(scene, figure: str | None = None, root=None, width: int = 150) -> str:
    """The note under ``figure`` (a FIGURE_KEYS name; None: every departure, no run caveat), wrapped at ``width``
    characters; '' when there is nothing to say."""
    keys, stages = FIGURE_KEYS.get(figure, (None, ()))
    parts = []
    dep = departures(scene, keys)
    if dep and getattr(scene, "fidelity", "paper") != "paper":
        parts.append(f"Not as in the thesis ({scene.fidelity} scene): " + "; ".join(dep) + ".")
    elif dep:
        parts.append("Departs from the thesis values: " + "; ".join(dep) + ".")
    parts += _run_caveats(scene, root, stages)
    return "\n".join(textwrap.fill(p, width) for p in parts)


def add_note(fig, note: str, fontsize: float = 7.0) -> None:
    """Put ``note`` under the figure's axes (below y = 0 in figure coordinates; save with bbox_inches='tight')."""
    if note:
        fig.text(0.01, -0.01, note, ha="left", va="top", fontsize=fontsize, color="0.25")


def append_note_png(path, note: str, fontsize: float | None = None, dpi: int = 100) -> None:
    """Add ``note`` in a strip under an existing PNG (for the figures whose module does not draw it itself);
    the image above is kept pixel for pixel; ``fontsize`` (pt at ``dpi``) defaults to one that scales with the
    image width."""
    if not note:
        return
    import matplotlib.image as mpimg  # matplotlib: only where figures are drawn
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # matplotlib
    from matplotlib.figure import Figure  # matplotlib

    img = mpimg.imread(path)
    h, w = img.shape[:2]
    fontsize = fontsize or max(7.0, w / 150)
    chars = max(40, int(w / (0.55 * fontsize / 72 * dpi)))
    note = "\n".join(textwrap.fill(line, chars) for line in note.splitlines())
    strip = int((note.count("\n") + 1) * 1.45 * fontsize / 72 * dpi) + 10
    fig = Figure(figsize=(w / dpi, (h + strip) / dpi), dpi=dpi)
    FigureCanvasAgg(fig)
    ax = fig.add_axes((0, strip / (h + strip), 1, h / (h + strip)))
    ax.imshow(img, interpolation="none")
    ax.set_axis_off()
    fig.text(0.01, (strip - 5) / (h + strip), note, ha="left", va="top", fontsize=fontsize, color="0.25")
    fig.savefig(path, dpi=dpi, format="png")
