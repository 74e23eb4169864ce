"""One figure save: a Matplotlib figure as a PNG, written atomically (:mod:`pipeline.atomic`), with the note of
:mod:`pipeline.figures.caveats` (what the scene cannot reproduce) under the axes when there is one."""
from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg

from ..atomic import atomic_path
from .caveats import add_note

__all__ = ["save_png"]


def save_png(fig, out, dpi: float | None = None, note: str = "", tight: bool = False) -> Path:
    """Save ``fig`` to ``out`` (folder made); ``dpi`` None: Matplotlib's ``savefig.dpi``. A note, or ``tight``,
    crops to the drawn extent (``bbox_inches='tight'``, 0.1 in pad), so that the note below y = 0 is kept."""
    out = Path(out)
    if not isinstance(fig.canvas, FigureCanvasAgg):   # a bare Figure: the Agg canvas prints the PNG
        FigureCanvasAgg(fig)
    if note:
        add_note(fig, note)
    crop = {"bbox_inches": "tight", "pad_inches": 0.1} if note or tight else {}
    with atomic_path(out) as tmp:
        fig.savefig(tmp, dpi=dpi, format="png", **crop)
    return out
