"""Contract ``throughput.h5`` (format ``rollcomp.throughput``, version 1): volume throughput per monitoring plane.

``volume_rate[k, j]`` (m^3/s) is the signed particle volume crossing plane ``plane_z[j]`` (m, normal +z, the flow
direction) during the output interval ending at ``times[k]`` (s), divided by the interval length. Optional
per-time series (``particle_count``, ``kinetic_energy`` in J, ``max_overlap`` in m, ...) live in group ``extra``.
Optional per-time phase labels live in ``phase`` (int8: 0 loading, 1 transient, 2 steady, 3 gathering).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .common import ContractError, atomic_h5, open_contract, read_provenance, require_dataset

__all__ = ["FORMAT", "VERSION", "write_throughput", "read_throughput", "PHASES"]

FORMAT = "rollcomp.throughput"
VERSION = 1
PHASES = {0: "loading", 1: "transient", 2: "steady", 3: "gathering"}


def write_throughput(path, *, plane_z, times, volume_rate, scene_text: str = "", extra: dict | None = None,
                     phase=None, plane_names=None, attrs: dict | None = None) -> None:
    """Write a ``throughput.h5`` atomically (see module docstring for the meaning of each array)."""
    plane_z = np.asarray(plane_z, float)
    times = np.asarray(times, float)
    volume_rate = np.asarray(volume_rate, float)
    if volume_rate.shape != (len(times), len(plane_z)):
        raise ValueError(f"volume_rate has shape {volume_rate.shape}, expected {(len(times), len(plane_z))}")
    for name, a in (("plane_z", plane_z), ("times", times), ("volume_rate", volume_rate)):
        if not np.all(np.isfinite(a)):
            raise ValueError(f"write_throughput: {name} contains non-finite values")
    with atomic_h5(path, FORMAT, VERSION, scene_text, attrs) as f:
        f["plane_z"] = plane_z
        f["times"] = times
        f["volume_rate"] = volume_rate
        if plane_names is not None:
            f["plane_names"] = np.array([str(s) for s in plane_names], dtype="S")
        if phase is not None:
            ph = np.asarray(phase, np.int8)
            if ph.shape != times.shape:
                raise ValueError("phase must have one entry per time")
            f["phase"] = ph
        g = f.create_group("extra")
        for k, v in (extra or {}).items():
            v = np.asarray(v, float)
            if v.shape[:1] != times.shape:
                raise ValueError(f"extra series {k!r} has shape {v.shape}, expected ({len(times)}, ...)")
            g[k] = v


def read_throughput(path) -> dict:
    """Read and validate a ``throughput.h5``: dict with plane_z, times, volume_rate, extras, provenance."""
    path = Path(path)
    with open_contract(path, FORMAT, VERSION) as f:
        out = {"plane_z": require_dataset(f, "plane_z", 1, dtype_kind="f"),
               "times": require_dataset(f, "times", 1, dtype_kind="f"),
               "volume_rate": require_dataset(f, "volume_rate", 2, dtype_kind="f")}
        if out["volume_rate"].shape != (len(out["times"]), len(out["plane_z"])):
            raise ContractError(f"{path}: volume_rate shape {out['volume_rate'].shape} does not match times "
                                f"and planes")
        if "plane_names" in f:
            out["plane_names"] = [s.decode() for s in f["plane_names"][()]]
        if "phase" in f:
            out["phase"] = require_dataset(f, "phase", 1, dtype_kind="i")
        if "extra" in f:
            for k in f["extra"]:
                out[k] = require_dataset(f, f"extra/{k}", dtype_kind="fi")
        out["provenance"] = read_provenance(f)
        out["attrs"] = {k: f.attrs[k] for k in f.attrs}
    return out
