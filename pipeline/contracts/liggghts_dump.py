"""Defensive reader of LIGGGHTS/LAMMPS ``dump custom`` text files.

A file holds one or more frames, each::

    ITEM: TIMESTEP
    <int>
    ITEM: NUMBER OF ATOMS
    <int>
    ITEM: BOX BOUNDS <flags>          (flags e.g. "ff ff ff", "pp pp ff"; triclinic adds "xy xz yz")
    <lo> <hi> [tilt]                   (three lines, x, y, z, in length units)
    ITEM: ATOMS <name> <name> ...
    <one row of numbers per atom>

Every number must parse and be finite; the row count must equal NUMBER OF ATOMS and every row must have
one value per column name. Anything else raises :class:`ContractError` naming the file, the line and what
was expected. Column ``id`` (and ``type``) are returned as int64, all others as float64; values are in
the units of the dump (SI for ``units si``).

API: ``read_frames(path)`` -> list of frames, ``read_dump(path)`` -> the single frame of a one-frame file,
``iter_dumps(pattern)`` -> the frames of all files matching a glob, in timestep order. A frame is a
:class:`DumpFrame` (a named tuple ``(timestep, box, columns)``; ``box`` is a (3, 2) array of lo/hi).
"""

from __future__ import annotations

import glob
import os
from typing import Iterator, NamedTuple

import numpy as np

try:  # the lead's shared error type; a local ValueError subclass until it exists
    from pipeline.contracts import ContractError  # type: ignore[attr-defined]
except ImportError:  # pragma: no cover - depends on the lead's package state

    class ContractError(ValueError):
        """A file does not follow its documented contract."""


__all__ = ["DumpFrame", "ContractError", "read_frames", "read_dump", "iter_dumps"]

_INT_COLUMNS = frozenset({"id", "type", "mol", "ix", "iy", "iz"})


class DumpFrame(NamedTuple):
    timestep: int
    box: np.ndarray  # (3, 2) lo, hi
    columns: dict  # name -> (n,) array


def _fail(path, lineno, msg):
    raise ContractError(f"LIGGGHTS dump {os.fspath(path)!s}, line {lineno}: {msg}")


def _expect_item(lines, i, path, prefix):
    if i >= len(lines):
        _fail(path, i + 1, f"file ends where 'ITEM: {prefix}' was expected (truncated)")
    if not lines[i].startswith("ITEM: " + prefix):
        _fail(path, i + 1, f"expected 'ITEM: {prefix}', found {lines[i][:60]!r}")
    return lines[i][len("ITEM: " + prefix):].split()


def _int_line(lines, i, path, what):
    if i >= len(lines):
        _fail(path, i + 1, f"file ends where {what} was expected (truncated)")
    try:
        value = int(lines[i].strip())
    except ValueError:
        _fail(path, i + 1, f"{what} must be an integer, found {lines[i][:60]!r}")
    if value < 0:
        _fail(path, i + 1, f"{what} must be >= 0, found {value}")
    return value


def _parse_frame(lines, i, path):
    _expect_item(lines, i, path, "TIMESTEP")
    timestep = _int_line(lines, i + 1, path, "the timestep")
    _expect_item(lines, i + 2, path, "NUMBER OF ATOMS")
    n = _int_line(lines, i + 3, path, "the number of atoms")
    flags = _expect_item(lines, i + 4, path, "BOX BOUNDS")
    triclinic = len(flags) >= 3 and flags[:3] == ["xy", "xz", "yz"]
    box = np.empty((3, 2))
    for d in range(3):
        j = i + 5 + d
        if j >= len(lines):
            _fail(path, j + 1, "file ends inside BOX BOUNDS (truncated)")
        parts = lines[j].split()
        if len(parts) != (3 if triclinic else 2):
            _fail(path, j + 1, f"BOX BOUNDS line needs {3 if triclinic else 2} numbers, found {lines[j]!r}")
        try:
            box[d] = [float(parts[0]), float(parts[1])]
        except ValueError:
            _fail(path, j + 1, f"BOX BOUNDS values must be numbers, found {lines[j]!r}")
        if not np.all(np.isfinite(box[d])) or box[d, 1] < box[d, 0]:
            _fail(path, j + 1, f"BOX BOUNDS must be finite with lo <= hi, found {lines[j]!r}")
    names = _expect_item(lines, i + 8, path, "ATOMS")
    if not names:
        _fail(path, i + 9, "ITEM: ATOMS lists no column names")
    if len(set(names)) != len(names):
        _fail(path, i + 9, f"duplicate column names in {names}")
    start = i + 9
    stop = start + n
    if stop > len(lines):
        _fail(path, len(lines), f"NUMBER OF ATOMS is {n} but only {len(lines) - start} rows follow (truncated)")
    rows = lines[start:stop]
    for k, row in enumerate(rows):
        if row.startswith("ITEM:"):
            _fail(path, start + k + 1, f"NUMBER OF ATOMS is {n} but a new ITEM starts after {k} rows")
    ncol = len(names)
    if n:
        try:
            flat = np.array(" ".join(rows).split(), dtype=np.float64)
        except ValueError:
            for k, row in enumerate(rows):  # find the offending row for the message
                try:
                    [float(v) for v in row.split()]
                except ValueError:
                    _fail(path, start + k + 1, f"non-numeric value in row {row[:80]!r}")
            raise
        if flat.size != n * ncol:
            for k, row in enumerate(rows):
                if len(row.split()) != ncol:
                    _fail(path, start + k + 1, f"row has {len(row.split())} values, {ncol} columns {names} expected")
        data = flat.reshape(n, ncol)
        bad = ~np.isfinite(data)
        if bad.any():
            r, c = np.argwhere(bad)[0]
            _fail(path, start + r + 1, f"non-finite value {data[r, c]} in column {names[c]!r}")
    else:
        data = np.empty((0, ncol))
    columns = {}
    for c, name in enumerate(names):
        col = data[:, c]
        if name in _INT_COLUMNS:
            if np.any(col != np.round(col)):
                _fail(path, start + 1, f"column {name!r} must hold integers")
            col = col.astype(np.int64)
        else:
            col = col.copy()
        columns[name] = col
    if "id" in columns and np.unique(columns["id"]).size != n:
        _fail(path, start + 1, "column 'id' holds duplicate atom ids")
    return DumpFrame(timestep, box, columns), stop


def read_frames(path) -> list[DumpFrame]:
    """All frames of one dump file, in file order."""
    try:
        with open(path, encoding="ascii", errors="strict") as fh:
            text = fh.read()
    except UnicodeDecodeError as exc:
        raise ContractError(f"LIGGGHTS dump {os.fspath(path)!s}: not an ASCII text file ({exc})") from exc
    lines = [ln.rstrip() for ln in text.splitlines()]
    while lines and not lines[-1]:
        lines.pop()
    if not lines:
        raise ContractError(f"LIGGGHTS dump {os.fspath(path)!s}: file is empty")
    frames = []
    i = 0
    while i < len(lines):
        frame, i = _parse_frame(lines, i, path)
        frames.append(frame)
    return frames


def read_dump(path) -> DumpFrame:
    """The single frame of a one-frame dump file (``dump custom N name.*.txt`` writes one per file)."""
    frames = read_frames(path)
    if len(frames) != 1:
        raise ContractError(
            f"LIGGGHTS dump {os.fspath(path)!s}: holds {len(frames)} frames, read_dump expects one "
            "(use read_frames or a '*' in the dump file name)"
        )
    return frames[0]


def _first_timestep(path):
    with open(path, encoding="ascii", errors="replace") as fh:
        head = [fh.readline() for _ in range(2)]
    if not head[0].startswith("ITEM: TIMESTEP"):
        raise ContractError(f"LIGGGHTS dump {os.fspath(path)!s}, line 1: expected 'ITEM: TIMESTEP', found {head[0][:60]!r}")
    try:
        return int(head[1].strip())
    except ValueError:
        raise ContractError(f"LIGGGHTS dump {os.fspath(path)!s}, line 2: the timestep must be an integer") from None


def iter_dumps(pattern) -> Iterator[DumpFrame]:
    """Frames of every file matching the glob ``pattern``, in timestep order, read one file at a time.

    Files are ordered by their first timestep (so ``dump.*.txt`` sorts numerically); the timesteps of the frames
    must then strictly increase, otherwise (overlapping or repeated timesteps) :class:`ContractError` is raised.
    """
    paths = glob.glob(os.fspath(pattern))
    if not paths:
        raise ContractError(f"no LIGGGHTS dump file matches {os.fspath(pattern)!r}")
    keyed = sorted((_first_timestep(p), p) for p in paths)
    last = None
    for _, p in keyed:
        for frame in read_frames(p):
            if last is not None and frame.timestep <= last:
                raise ContractError(f"LIGGGHTS dumps matching {os.fspath(pattern)!r} repeat or reorder timestep(s): "
                                    f"{frame.timestep} in {os.fspath(p)!s} after {last}")
            last = frame.timestep
            yield frame
