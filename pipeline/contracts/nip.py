"""Contract ``nip.h5`` (format ``rollcomp.nip``, version 1): roll pressure and ribbon density from the FEM stage.

===============  ============  =====  ==========================================================
dataset          shape         unit   meaning
===============  ============  =====  ==========================================================
x                (nx,)         m      position across the roll width (seals at ±w_R/2)
roll_angle       (na,)         rad    angle from the gap (0 at the minimum gap, > 0 upstream)
times            (nt,)         s      FEM time (t* = times mod period for a periodic inlet)
pressure_upper   (nt,na,nx)    Pa     normal contact pressure on the upper roll, −σ_nn
pressure_lower   (nt,na,nx)    Pa     same on the lower roll
density_gap      (nt,nx)       -      relative density at the minimum gap (ribbon density)
pressure_A/B     (nt,)         Pa     peak roll pressure on the line x = x_A / x_B (5 mm from a seal)
density_A/B      (nt,)         -      ribbon density at x_A / x_B
extra/<name>     (nt, ...)     any    more series (roll force, torque, nip angle, ...), unit in attrs
===============  ============  =====  ==========================================================

Root attributes: x_A, x_B (m).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .common import ContractError, atomic_h5, open_contract, read_provenance, require_dataset

__all__ = ["FORMAT", "VERSION", "NipData", "write_nip", "read_nip"]

FORMAT = "rollcomp.nip"
VERSION = 1
_ARRAYS = ("x", "roll_angle", "times", "pressure_upper", "pressure_lower", "density_gap", "pressure_A",
           "pressure_B", "density_A", "density_B")


@dataclass
class NipData:
    x: np.ndarray
    roll_angle: np.ndarray
    times: np.ndarray
    pressure_upper: np.ndarray
    pressure_lower: np.ndarray
    density_gap: np.ndarray
    x_A: float
    x_B: float
    pressure_A: np.ndarray
    pressure_B: np.ndarray
    density_A: np.ndarray
    density_B: np.ndarray
    extra: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)

    def validate(self) -> "NipData":
        nt, na, nx = len(self.times), len(self.roll_angle), len(self.x)
        want = {"pressure_upper": (nt, na, nx), "pressure_lower": (nt, na, nx), "density_gap": (nt, nx),
                "pressure_A": (nt,), "pressure_B": (nt,), "density_A": (nt,), "density_B": (nt,)}
        for name, shape in want.items():
            a = np.asarray(getattr(self, name))
            if a.shape != shape:
                raise ValueError(f"NipData.{name} has shape {a.shape}, expected {shape}")
        for name in _ARRAYS:
            if not np.all(np.isfinite(np.asarray(getattr(self, name), float))):
                raise ValueError(f"NipData.{name} contains non-finite values")
        for k, v in self.extra.items():
            v = np.asarray(v, float)
            if v.shape[:1] != (nt,) or not np.all(np.isfinite(v)):
                raise ValueError(f"NipData.extra[{k!r}] must be finite with first dimension {nt}")
        return self


def write_nip(path, data: NipData, scene_text: str = "", units: dict | None = None) -> None:
    """Validate and write ``nip.h5`` atomically; ``units`` maps extra series names to their unit strings."""
    data.validate()
    with atomic_h5(path, FORMAT, VERSION, scene_text, {"x_A": float(data.x_A), "x_B": float(data.x_B)}) as f:
        for name in _ARRAYS:
            f.create_dataset(name, data=np.asarray(getattr(data, name), float), compression="lzf")
        g = f.create_group("extra")
        for k, v in data.extra.items():
            g[k] = np.asarray(v, float)
            g[k].attrs["unit"] = (units or {}).get(k, "")


def read_nip(path) -> NipData:
    """Read and validate a ``nip.h5``."""
    path = Path(path)
    with open_contract(path, FORMAT, VERSION) as f:
        arrays = {n: require_dataset(f, n, dtype_kind="f") for n in _ARRAYS}
        extra = {k: require_dataset(f, f"extra/{k}") for k in f.get("extra", {})}
        if "x_A" not in f.attrs or "x_B" not in f.attrs:
            raise ContractError(f"{path}: attributes x_A/x_B missing")
        xa, xb = float(f.attrs["x_A"]), float(f.attrs["x_B"])
        prov = read_provenance(f)
    data = NipData(**arrays, x_A=xa, x_B=xb, extra=extra, provenance=prov)
    try:
        return data.validate()
    except ValueError as exc:
        raise ContractError(f"{path}: {exc}") from exc
