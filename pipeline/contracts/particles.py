"""Contract ``particles.h5`` (format ``rollcomp.particles``, version 1): DEM snapshots with varying particle count.

Layout: one HDF5 group per snapshot series (``full`` = whole system at a coarse interval, ``plane`` = only the
particles near the coarse-graining planes at every output step). Each group holds the particles of all its
snapshots concatenated, with ``offsets[i]:offsets[i+1]`` selecting snapshot ``i`` taken at ``times[i]``:

=============  ==========  ========  =====================================
dataset        shape       dtype     unit
=============  ==========  ========  =====================================
times          (S,)        float64   s
offsets        (S+1,)      int64     -
ids            (N,)        int64     -
position       (N, 3)      float32   m   (float32: 0.1 µm resolution over the device)
velocity       (N, 3)      float32   m/s
omega          (N, 3)      float32   rad/s
radius         (N,)        float64   m
mass           (N,)        float64   kg
=============  ==========  ========  =====================================
"""
from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from ..provenance import utc_now
from .common import ContractError, atomic_h5, open_contract, partial_path, read_provenance, write_provenance

__all__ = ["FORMAT", "VERSION", "ParticlesWriter", "PartialParticlesWriter", "partial_path", "ParticlesFile",
           "Group", "read_particles"]

FORMAT = "rollcomp.particles"
VERSION = 1
_FIELDS = {"position": (3, np.float32), "velocity": (3, np.float32), "omega": (3, np.float32),
           "radius": (None, np.float64), "mass": (None, np.float64), "ids": (None, np.int64)}


class ParticlesWriter:
    """Append snapshots to a ``particles.h5`` written atomically (visible under ``path`` only after ``close``)."""

    def __init__(self, path, scene_text: str = "", attrs: dict | None = None):
        self.path = Path(path)
        self._cm = atomic_h5(self.path, FORMAT, VERSION, scene_text, attrs)
        self._f = self._cm.__enter__()
        self._closed = False

    def _group(self, name: str) -> h5py.Group:
        if name in self._f:
            return self._f[name]
        g = self._f.create_group(name)
        g.create_dataset("times", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=(1024,))
        g.create_dataset("offsets", data=np.zeros(1, np.int64), maxshape=(None,), chunks=(1024,))
        for key, (width, dt) in _FIELDS.items():
            shape = (0, width) if width else (0,)
            g.create_dataset(key, shape=shape, maxshape=(None,) + shape[1:], dtype=dt,
                             chunks=(16384,) + shape[1:], compression="lzf")
        return g

    def add_snapshot(self, t: float, *, ids, position, velocity, omega, radius, mass, group: str = "full") -> None:
        """Append one snapshot of ``n`` particles at time ``t`` (s) to series ``group``."""
        if self._closed:
            raise ValueError("ParticlesWriter is closed")
        data = {"ids": ids, "position": position, "velocity": velocity, "omega": omega, "radius": radius,
                "mass": mass}
        n = len(np.asarray(ids))
        arrays = {}
        for key, (width, dt) in _FIELDS.items():
            a = np.asarray(data[key], dtype=dt)
            want = (n, width) if width else (n,)
            if a.shape != want:
                raise ValueError(f"add_snapshot: {key} has shape {a.shape}, expected {want}")
            if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                raise ValueError(f"add_snapshot: {key} contains non-finite values at t = {t}")
            arrays[key] = a
        g = self._group(group)
        s = g["times"].shape[0]
        g["times"].resize((s + 1,))
        g["times"][s] = float(t)
        start = int(g["offsets"][s])
        g["offsets"].resize((s + 2,))
        g["offsets"][s + 1] = start + n
        for key, a in arrays.items():
            ds = g[key]
            ds.resize((start + n,) + ds.shape[1:])
            ds[start:start + n] = a

    def close(self) -> None:
        if not self._closed:
            self._closed = True
            self._cm.__exit__(None, None, None)

    def abort(self) -> None:
        """Discard everything written (the target file is not created)."""
        if not self._closed:
            self._closed = True
            try:
                self._cm.__exit__(RuntimeError, RuntimeError("aborted"), None)
            except RuntimeError:
                pass

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is None:
            self.close()
        else:
            self.abort()
        return False


class PartialParticlesWriter(ParticlesWriter):
    """A ``particles.h5`` built by a checkpointed run in :func:`partial_path` (``complete = false`` there).

    :meth:`lengths` flushes the file and returns the number of snapshots and rows per series (what a checkpoint
    records); ``resume=lengths`` reopens the partial file and cuts every series back to those lengths, so the run
    continues as if it had never written past its checkpoint. :meth:`close` leaves the partial file for a resume;
    :meth:`finish` marks it complete and renames it to ``path`` (the only way it gets the final name).
    """

    def __init__(self, path, scene_text: str = "", attrs: dict | None = None, resume: dict | None = None):
        self.path = Path(path)
        self.partial = partial_path(self.path)
        self._closed = False
        if resume is None:
            self.partial.parent.mkdir(parents=True, exist_ok=True)
            self._f = h5py.File(self.partial, "w")
            write_provenance(self._f, FORMAT, VERSION, scene_text, attrs)
            return
        try:
            self._f = h5py.File(self.partial, "r+")
        except (OSError, ValueError) as exc:
            raise ContractError(f"{self.partial}: cannot be reopened ({exc})") from None
        try:
            self._truncate(resume)
        except (OSError, ValueError, KeyError) as exc:
            self._f.close()
            if isinstance(exc, ContractError):
                raise
            raise ContractError(f"{self.partial}: cannot be cut back to the checkpoint ({exc})") from None
        except BaseException:
            self._f.close()
            raise

    def _truncate(self, lengths: dict) -> None:
        for name in list(self._f):
            if name not in lengths:
                del self._f[name]
        for name, (s, n) in lengths.items():
            if name not in self._f:
                raise ContractError(f"{self.partial}: series {name!r} of the checkpoint is missing")
            g = self._f[name]
            if g["times"].shape[0] < s or g["ids"].shape[0] < n or int(g["offsets"][s]) != n:
                raise ContractError(f"{self.partial}: series {name!r} is shorter than the checkpoint's "
                                    f"{s} snapshots / {n} rows")
            g["times"].resize((s,))
            g["offsets"].resize((s + 1,))
            for key in _FIELDS:
                g[key].resize((n,) + g[key].shape[1:])

    def lengths(self) -> dict:
        """{series: [snapshots, rows]} written so far, flushed to disk."""
        self._f.flush()
        return {name: [int(g["times"].shape[0]), int(g["ids"].shape[0])] for name, g in self._f.items()}

    def finish(self) -> None:
        """Mark the file complete and give it its final name."""
        self._f.attrs["end_time"] = utc_now()
        self._f.attrs["complete"] = True
        self._f.close()
        self._closed = True
        os.replace(self.partial, self.path)

    def close(self) -> None:
        """Close, keeping the partial file (incomplete) for a resume."""
        if not self._closed:
            self._closed = True
            self._f.close()

    def abort(self) -> None:
        """Close and delete the partial file."""
        self.close()
        self.partial.unlink(missing_ok=True)


@dataclass
class Group:
    """One snapshot series of a ``particles.h5`` (arrays loaded lazily per snapshot)."""

    name: str
    times: np.ndarray
    offsets: np.ndarray
    _h5: h5py.Group

    def __len__(self) -> int:
        return len(self.times)

    def snapshot(self, i: int) -> dict:
        """Arrays of snapshot ``i``: ids, position, velocity, omega, radius, mass."""
        if not -len(self) <= i < len(self):
            raise IndexError(f"snapshot {i} out of range (group {self.name!r} has {len(self)})")
        i = i % len(self)
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])
        try:
            return {k: self._h5[k][a:b] for k in _FIELDS}
        except (OSError, ValueError) as exc:
            raise ContractError(f"group {self.name!r}: cannot read snapshot {i}: {exc}") from exc

    def block(self, i0: int, i1: int, columns=None) -> tuple[np.ndarray, dict]:
        """Snapshots ``i0 <= i < i1`` in one read: (offsets relative to the block start (k+1,), columns dict).

        ``columns`` (default all) selects among ids, position, velocity, omega, radius, mass; snapshot ``i0 + j``
        is ``rows[offsets[j]:offsets[j+1]]`` of each column.
        """
        if not 0 <= i0 <= i1 <= len(self):
            raise IndexError(f"block [{i0}, {i1}) out of range (group {self.name!r} has {len(self)})")
        cols = list(_FIELDS) if columns is None else list(columns)
        unknown = [c for c in cols if c not in _FIELDS]
        if unknown:
            raise ValueError(f"unknown particle column(s) {unknown}; allowed: {list(_FIELDS)}")
        a, b = int(self.offsets[i0]), int(self.offsets[i1])
        try:
            data = {k: self._h5[k][a:b] for k in cols}
        except (OSError, ValueError) as exc:
            raise ContractError(f"group {self.name!r}: cannot read snapshots {i0}..{i1}: {exc}") from exc
        return self.offsets[i0:i1 + 1] - a, data

    def __iter__(self):
        for i in range(len(self)):
            yield float(self.times[i]), self.snapshot(i)


class ParticlesFile:
    """A validated, open ``particles.h5``; use as a context manager or call :meth:`close`."""

    def __init__(self, path):
        self.path = Path(path)
        self._f = open_contract(self.path, FORMAT, VERSION)
        try:
            self.provenance = read_provenance(self._f)
            self.attrs = {k: self._f.attrs[k] for k in self._f.attrs}
            self.groups: dict[str, Group] = {}
            for name, g in self._f.items():
                if not isinstance(g, h5py.Group):
                    continue
                self.groups[name] = self._check_group(name, g)
        except ContractError:
            self._f.close()
            raise
        except (OSError, ValueError, KeyError) as exc:
            self._f.close()
            raise ContractError(f"{self.path}: malformed particles file: {exc}") from exc

    def _check_group(self, name: str, g: h5py.Group) -> Group:
        for key in ("times", "offsets", *_FIELDS):
            if key not in g:
                raise ContractError(f"{self.path}: group {name!r} lacks dataset {key!r}")
        times = g["times"][()]
        offsets = g["offsets"][()]
        n = g["ids"].shape[0]
        if offsets.shape != (len(times) + 1,) or offsets[0] != 0 or offsets[-1] != n or np.any(np.diff(offsets) < 0):
            raise ContractError(f"{self.path}: group {name!r} has inconsistent offsets")
        for key, (width, _) in _FIELDS.items():
            shape = g[key].shape
            if shape[0] != n or (width and shape[1:] != (width,)):
                raise ContractError(f"{self.path}: group {name!r} dataset {key!r} has shape {shape}")
        if np.any(np.diff(times) < 0):
            raise ContractError(f"{self.path}: group {name!r} times are not sorted")
        return Group(name, times, offsets, g)

    def close(self) -> None:
        self._f.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def read_particles(path) -> ParticlesFile:
    """Open and validate a ``particles.h5``; raises :class:`ContractError` if it is not one."""
    return ParticlesFile(path)
