"""Files of a sweep point: atomic JSON (non-finite floats as null) and the settled bed (.npz)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from pipeline.atomic import atomic_path, write_text

__all__ = ["write_json", "write_settled", "read_settled"]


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
    return write_text(path, json.dumps(_finite_or_none(data), indent=1, sort_keys=True, allow_nan=False))


def write_settled(path, settled: dict):
    with atomic_path(path) as tmp, open(tmp, "wb") as f:
        np.savez(f, **settled)
    return Path(path)


def read_settled(path) -> dict:
    with np.load(path) as f:
        return {k: (f[k] if f[k].ndim else f[k].item()) for k in f.files}
