"""Contract ``inlet_fields.h5`` (format ``rollcomp.inlet_fields``, version 1): phase-averaged CG fields on a plane.

The fields of thesis eqs. 3.8 and 3.11 on a planar grid normal to z at ``z_plane``, one snapshot per phase
``phase_times`` (t* in [0, period)). Grid arrays are indexed [t, y, x]:

=================  =============  ========  ===============================================
dataset            shape          unit      meaning
=================  =============  ========  ===============================================
x, y               (nx,), (ny,)   m         node coordinates
phase_times        (nt,)          s         t* of each phase snapshot, 0 <= t* < period
mass_density       (nt,ny,nx)     kg/m^3    <ρ̄>
momentum_density   (nt,ny,nx,3)   kg/m^2/s  <p̄>
velocity           (nt,ny,nx,3)   m/s       <p̄>/<ρ̄>, 0 where masked
mask               (nt,ny,nx)     bool      True where <ρ̄> is above the threshold (velocity valid)
volume_fraction    (nt,ny,nx)     -         CG solid volume fraction
count              (nt,ny,nx)     -         phase-averaged number of particles whose kernel support covers the node
=================  =============  ========  ===============================================

Root attributes: z_plane (m), period (s), kernel, width (Δ, m), n_periods.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .common import ContractError, atomic_h5, open_contract, read_provenance, require_dataset

__all__ = ["FORMAT", "VERSION", "InletFields", "write_inlet_fields", "read_inlet_fields"]

FORMAT = "rollcomp.inlet_fields"
VERSION = 1


@dataclass
class InletFields:
    x: np.ndarray
    y: np.ndarray
    z_plane: float
    period: float
    phase_times: np.ndarray
    mass_density: np.ndarray
    momentum_density: np.ndarray
    velocity: np.ndarray
    mask: np.ndarray
    volume_fraction: np.ndarray
    count: np.ndarray
    kernel: str = "lucy"
    width: float = 0.0
    n_periods: int = 1
    provenance: dict = field(default_factory=dict)

    def validate(self) -> "InletFields":
        """Check shapes and finiteness; raise ``ValueError`` naming the offending array."""
        nt, ny, nx = len(self.phase_times), len(self.y), len(self.x)
        want = {"mass_density": (nt, ny, nx), "momentum_density": (nt, ny, nx, 3), "velocity": (nt, ny, nx, 3),
                "mask": (nt, ny, nx), "volume_fraction": (nt, ny, nx), "count": (nt, ny, nx)}
        for name, shape in want.items():
            a = np.asarray(getattr(self, name))
            if a.shape != shape:
                raise ValueError(f"InletFields.{name} has shape {a.shape}, expected {shape} ([t, y, x])")
            if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
                raise ValueError(f"InletFields.{name} contains non-finite values")
        if not (self.period > 0):
            raise ValueError(f"InletFields.period must be > 0, got {self.period}")
        pt = np.asarray(self.phase_times)
        if nt and (pt.min() < 0 or pt.max() >= self.period or np.any(np.diff(pt) <= 0)):
            raise ValueError("InletFields.phase_times must increase strictly within [0, period)")
        return self


def write_inlet_fields(path, fields: InletFields, scene_text: str = "") -> None:
    """Validate ``fields`` and write them atomically."""
    fields.validate()
    attrs = {"z_plane": float(fields.z_plane), "period": float(fields.period), "kernel": str(fields.kernel),
             "width": float(fields.width), "n_periods": int(fields.n_periods)}
    with atomic_h5(path, FORMAT, VERSION, scene_text, attrs) as f:
        for name in ("x", "y", "phase_times", "mass_density", "momentum_density", "velocity", "volume_fraction",
                     "count"):
            f.create_dataset(name, data=np.asarray(getattr(fields, name), float), compression="lzf")
        f.create_dataset("mask", data=np.asarray(fields.mask, bool), compression="lzf")


def read_inlet_fields(path) -> InletFields:
    """Read and validate an ``inlet_fields.h5``."""
    path = Path(path)
    with open_contract(path, FORMAT, VERSION) as f:
        try:
            data = {n: require_dataset(f, n) for n in ("x", "y", "phase_times", "mass_density",
                                                       "momentum_density", "velocity", "mask",
                                                       "volume_fraction", "count")}
            attrs = {k: f.attrs[k] for k in ("z_plane", "period", "kernel", "width", "n_periods")}
        except KeyError as exc:
            raise ContractError(f"{path}: attribute {exc} missing") from exc
        prov = read_provenance(f)
    kernel = attrs["kernel"].decode() if isinstance(attrs["kernel"], bytes) else str(attrs["kernel"])
    fields = InletFields(x=data["x"], y=data["y"], z_plane=float(attrs["z_plane"]), period=float(attrs["period"]),
                         phase_times=data["phase_times"], mass_density=data["mass_density"],
                         momentum_density=data["momentum_density"], velocity=data["velocity"],
                         mask=data["mask"].astype(bool), volume_fraction=data["volume_fraction"],
                         count=data["count"], kernel=kernel, width=float(attrs["width"]),
                         n_periods=int(attrs["n_periods"]), provenance=prov)
    try:
        return fields.validate()
    except ValueError as exc:
        raise ContractError(f"{path}: {exc}") from exc
