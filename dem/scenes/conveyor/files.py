"""Files of a sweep point: atomic JSON (non-finite floats as null) and the settled bed (.npz)."""
from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path

import numpy as np

__all__ = ["write_json", "write_settled", "read_settled"]


def _atomic_write(path: Path, write):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def _finite_or_none(v):
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _finite_or_none(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite_or_none(x) for x in v]
    return v


def write_json(path, data: dict):
    """Atomic JSON; a non-finite float (e.g. h_R/h_L at h_L = 0) is written as null."""
    data = _finite_or_none(data)

    def w(tmp):
        with open(tmp, "w") as f:
            json.dump(data, f, indent=1, sort_keys=True, allow_nan=False)
    return _atomic_write(Path(path), w)


def write_settled(path, settled: dict):
    def w(tmp):
        with open(tmp, "wb") as f:
            np.savez(f, **settled)
    return _atomic_write(Path(path), w)


def read_settled(path) -> dict:
    with np.load(path) as f:
        return {k: (f[k] if f[k].ndim else f[k].item()) for k in f.files}
