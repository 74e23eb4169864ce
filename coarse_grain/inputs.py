"""Particle inputs of the CG stage: the ``particles.h5`` contract and LIGGGHTS ``dump custom`` text files.

Both yield ``(t, columns)`` pairs with columns ``position`` (n,3) m, ``velocity`` (n,3) m/s, ``mass`` (n,) kg,
``radius`` (n,) m (and ``ids``), the input of ``coarse_grain.fields.coarse_grain``.

LIGGGHTS dumps (``dump custom … id radius mass x y z vx vy vz`` or ``density`` instead of ``mass``):
time t = timestep × δt (``timestep_size`` δt in s, as in the input deck) + ``time_offset``; units must be SI
(``units si``). With ``density`` the mass is ρ 4/3 π r³.
"""
from __future__ import annotations

import math

import numpy as np

from pipeline.contracts.liggghts_dump import iter_dumps

__all__ = ["InputError", "particles_series", "liggghts_series"]


class InputError(ValueError):
    """Missing series or columns in the particle input."""


def particles_series(pfile, group: str = "plane", t_min: float = -math.inf, t_max: float = math.inf,
                     block: int = 64, columns=("position", "velocity", "mass", "radius")):
    """Yield (t, columns) of series ``group`` of an open ``ParticlesFile`` for t_min ≤ t ≤ t_max.

    Reads ``block`` snapshots per HDF5 access (one slice per column) instead of one per snapshot.
    """
    if group not in pfile.groups:
        raise InputError(f"{pfile.path}: particles.h5 has no series {group!r} (has {sorted(pfile.groups)})")
    g = pfile.groups[group]
    idx = np.flatnonzero((g.times >= t_min) & (g.times <= t_max))
    h5 = getattr(g, "_h5", None)
    if h5 is None:  # no bulk access: one read per snapshot
        for i in idx:
            yield float(g.times[i]), g.snapshot(int(i))
        return
    for b0 in range(0, idx.size, block):
        ii = idx[b0:b0 + block]
        i0, i1 = int(ii[0]), int(ii[-1])
        a, b = int(g.offsets[i0]), int(g.offsets[i1 + 1])
        try:
            data = {k: h5[k][a:b] for k in columns}
        except (OSError, ValueError) as exc:
            raise InputError(f"{pfile.path}: cannot read series {group!r} rows {a}:{b}: {exc}") from exc
        for i in ii:
            lo, hi = int(g.offsets[i]) - a, int(g.offsets[i + 1]) - a
            yield float(g.times[i]), {k: v[lo:hi] for k, v in data.items()}


def liggghts_series(pattern, timestep_size: float, time_offset: float = 0.0):
    """Yield (t, columns) for every frame of the LIGGGHTS dump files matching ``pattern`` (timestep order)."""
    if not (math.isfinite(timestep_size) and timestep_size > 0):
        raise InputError(f"timestep_size={timestep_size!r} must be the positive DEM time step δt in s")
    for frame in iter_dumps(pattern):
        c = frame.columns
        missing = [k for k in ("radius", "x", "y", "z", "vx", "vy", "vz") if k not in c]
        if missing or ("mass" not in c and "density" not in c):
            raise InputError(f"LIGGGHTS dump (timestep {frame.timestep}) lacks columns "
                             f"{missing + ([] if ('mass' in c or 'density' in c) else ['mass|density'])}; "
                             f"need: dump custom … id radius mass|density x y z vx vy vz")
        r = np.asarray(c["radius"], float)
        m = np.asarray(c["mass"], float) if "mass" in c else np.asarray(c["density"], float) * 4 / 3 * math.pi * r**3
        cols = {"position": np.c_[c["x"], c["y"], c["z"]].astype(float),
                "velocity": np.c_[c["vx"], c["vy"], c["vz"]].astype(float), "mass": m, "radius": r}
        if "id" in c:
            cols["ids"] = np.asarray(c["id"], np.int64)
        yield time_offset + frame.timestep * timestep_size, cols
