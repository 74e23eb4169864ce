"""The study table ``accuracy_cost.csv``: its columns, an atomic writer, a reader, and merging in the ladders of
another study's table."""
from __future__ import annotations

import csv
import math
from pathlib import Path

from ..atomic import atomic_path
from .noise import mark_noise

__all__ = ["FIELDS", "merge_ladders"]

FIELDS = ["stage", "knob", "rung", "preset", "wall_time_s", "cpu_time_s", "load_avg", "output", "value", "error",
          "noise_floor", "status", "scene_diff"]



def _read_csv(csv_path: Path) -> list[dict]:
    with open(csv_path) as fh:
        return list(csv.DictReader(fh))



def _write_rows(csv_path: Path, rows: list[dict]) -> None:
    """Write the CSV atomically (temp + rename), so a study stopped midway leaves a valid table."""
    with atomic_path(csv_path) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)



def merge_ladders(dst_csv: Path, src_csv: Path, knobs: tuple[str, ...], out_csv: Path | None = None) -> Path:
    """Put the rows of the ladders whose knob contains one of ``knobs`` from the study CSV ``src_csv`` into the
    study CSV ``dst_csv`` (written to ``out_csv``, default ``dst_csv``; atomic) and return its path.

    For continuing one ladder of a finished study in another results folder: the selected ladders' rows of
    ``dst_csv`` are replaced, in place, by those of ``src_csv`` (a ladder new to ``dst_csv`` goes after the last row
    of its stage); every other row is kept as it is and where it is. Noise floors and ``below noise`` are then
    re-marked (:func:`mark_noise`) from the floor rows of the merged table, i.e. those of ``dst_csv`` unless a
    selected ladder is a floor (the seed)."""
    if not knobs:
        raise ValueError("merge_ladders: no knob given (e.g. 'wall representation')")
    dst, src = _read_csv(Path(dst_csv)), _read_csv(Path(src_csv))

    def sel(r):
        return r["knob"] != "noise floor" and any(k in r["knob"] for k in knobs)

    new = [r for r in src if sel(r)]
    if not new:
        raise ValueError(f"merge_ladders: {src_csv} has no rows of a ladder matching {list(knobs)}")
    groups = list(dict.fromkeys((r["stage"], r["knob"]) for r in new))
    out: list[dict] = []
    placed: set = set()
    for r in dst:
        key = (r["stage"], r["knob"])
        if key in groups:
            if key not in placed:
                out += [n for n in new if (n["stage"], n["knob"]) == key]
                placed.add(key)
            continue
        out.append(r)
    for key in groups:
        if key in placed:
            continue
        rows = [n for n in new if (n["stage"], n["knob"]) == key]
        last = max((i for i, r in enumerate(out) if r["stage"] == key[0]), default=len(out) - 1)
        out[last + 1:last + 1] = rows
    path = Path(out_csv) if out_csv else Path(dst_csv)
    _write_rows(path, mark_noise([{k: r.get(k, "") for k in FIELDS} for r in out]))
    return path



def _cost(r) -> float:
    c = r.get("cpu_time_s", "")
    return float(c) if c not in ("", None) and math.isfinite(float(c)) else float(r["wall_time_s"])
