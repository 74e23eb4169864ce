"""Shared machinery of the file contracts: atomic HDF5 writing, provenance, defensive opening."""
from __future__ import annotations

import contextlib
import json
from pathlib import Path
from typing import Iterator

import h5py
import numpy as np

from ..atomic import atomic_path
from ..provenance import git_commit, package_version, utc_now

__all__ = ["ContractError", "atomic_h5", "open_contract", "write_provenance", "read_provenance",
           "require_dataset", "partial_path"]


class ContractError(ValueError):
    """A file does not satisfy its contract (wrong format or version, truncated, missing data)."""


def partial_path(path) -> Path:
    """Where a checkpointed writer builds ``path`` across runs: ``.<name>.partial`` next to it (never complete)."""
    path = Path(path)
    return path.with_name(f".{path.name}.partial")


def _why_missing(path: Path) -> str:
    """What the writing stage left instead of ``path``: its metrics.json status, a partial file to resume."""
    why = ""
    try:
        m = json.loads((path.parent / "metrics.json").read_text())
        if isinstance(m, dict) and m.get("status") not in (None, "ok"):
            why += f"; its stage ended with status {m['status']!r} ({m.get('error') or 'see metrics.json'})"
    except (OSError, ValueError):
        pass
    if partial_path(path).exists():
        why += f"; {partial_path(path).name} is an unfinished run's: rerun that stage to resume it"
    return why


@contextlib.contextmanager
def atomic_h5(path, fmt: str | None = None, version: int | None = None, scene_text: str = "",
              attrs: dict | None = None) -> Iterator[h5py.File]:
    """Open a temporary HDF5 file next to ``path``; on success mark it complete and rename it to ``path``.

    If the block raises, the temporary file is removed and ``path`` is left untouched. When ``fmt`` is given the
    provenance attributes are written at the start and ``end_time``/``complete`` at the end.
    """
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        if fmt is not None:
            write_provenance(f, fmt, int(version or 1), scene_text, attrs)
        yield f
        f.attrs["end_time"] = utc_now()
        f.attrs["complete"] = True


def write_provenance(h5: h5py.File, fmt: str, version: int, scene_text: str = "",
                     attrs: dict | None = None) -> None:
    """Write format name, version, scene text, package version, git commit and start time as root attributes."""
    h5.attrs["format"] = fmt
    h5.attrs["version"] = int(version)
    h5.attrs["scene_text"] = scene_text or ""
    h5.attrs["package_version"] = package_version()
    h5.attrs["git_commit"] = git_commit()
    h5.attrs["start_time"] = utc_now()
    h5.attrs["complete"] = False
    for k, v in (attrs or {}).items():
        h5.attrs[k] = v


def read_provenance(h5: h5py.File) -> dict:
    """The provenance attributes of an open contract file as plain Python values."""
    out = {}
    for k in ("format", "version", "scene_text", "package_version", "git_commit", "start_time", "end_time"):
        if k in h5.attrs:
            v = h5.attrs[k]
            out[k] = v.decode() if isinstance(v, bytes) else (v.item() if isinstance(v, np.generic) else v)
    return out


def open_contract(path, fmt: str, version: int) -> h5py.File:
    """Open ``path`` read-only and check it is a complete ``fmt`` file of ``version``; else :class:`ContractError`."""
    path = Path(path)
    if not path.exists():
        raise ContractError(f"{path}: file not found (expected a {fmt} file){_why_missing(path)}")
    try:
        f = h5py.File(path, "r")
    except (OSError, ValueError) as exc:
        raise ContractError(f"{path}: not a readable HDF5 file (truncated or corrupt?): {exc}") from exc
    try:
        got = f.attrs.get("format")
        got = got.decode() if isinstance(got, bytes) else got
        if got != fmt:
            raise ContractError(f"{path}: format is {got!r}, expected {fmt!r}")
        ver = f.attrs.get("version")
        if ver is None or int(ver) != int(version):
            raise ContractError(f"{path}: {fmt} version {ver!r} is not supported (this reader reads version "
                                f"{version})")
        if not bool(f.attrs.get("complete", False)):
            raise ContractError(f"{path}: the writer did not finish this file (complete flag missing)")
    except ContractError:
        f.close()
        raise
    return f


def require_dataset(f: h5py.File, name: str, ndim: int | None = None, shape_tail: tuple | None = None,
                    dtype_kind: str | None = None) -> np.ndarray:
    """Read dataset ``name`` fully, checking its rank, trailing shape and dtype kind ('f', 'i', 'b')."""
    if name not in f:
        raise ContractError(f"{f.filename}: dataset {name!r} is missing")
    ds = f[name]
    if not isinstance(ds, h5py.Dataset):
        raise ContractError(f"{f.filename}: {name!r} is not a dataset")
    if ndim is not None and ds.ndim != ndim:
        raise ContractError(f"{f.filename}: {name!r} has {ds.ndim} dimensions, expected {ndim}")
    if shape_tail is not None and tuple(ds.shape[-len(shape_tail):]) != tuple(shape_tail):
        raise ContractError(f"{f.filename}: {name!r} has shape {ds.shape}, expected (..., "
                            f"{', '.join(map(str, shape_tail))})")
    try:
        arr = ds[()]
    except (OSError, ValueError) as exc:
        raise ContractError(f"{f.filename}: cannot read {name!r} (truncated?): {exc}") from exc
    if dtype_kind is not None and arr.dtype.kind not in dtype_kind:
        raise ContractError(f"{f.filename}: {name!r} has dtype {arr.dtype}, expected kind {dtype_kind!r}")
    if arr.dtype.kind == "f" and not np.all(np.isfinite(arr)):
        raise ContractError(f"{f.filename}: {name!r} contains non-finite values")
    return arr
