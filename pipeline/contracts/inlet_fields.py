"""Contract ``inlet_fields.h5`` (format ``rollcomp.inlet_fields``, version 2): phase-averaged CG fields on a plane.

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

Root attributes: z_plane (m), period (s), kernel, width (Δ, m), n_periods, phase_method (``harmonic`` or
``bins``).

With ``phase_method = harmonic`` the group ``harmonic`` holds the fit of coarse_grain/harmonic.py, and the phase
snapshots above are its reconstruction at ``phase_times``. Coefficients are ordered [a_0, a_1, b_1, …, a_K, b_K]
(p = 2K + 1) of f(t) = a_0 + Σ a_k cos(k ω τ) + b_k sin(k ω τ), τ = t − (phase origin), the same time as
``phase_times``:

=======================  ================  ==================================================================
dataset                  shape             meaning
=======================  ================  ==================================================================
mass_density             (p,ny,nx)         coefficients of <ρ̄>, kg/m^3
momentum_density         (p,ny,nx,3)       coefficients of <p̄>, kg/m^2/s
volume_fraction, count   (p,ny,nx)         coefficients of the solid fraction and the count
velocity                 (p,ny,nx,3)       coefficients of the velocity to first order, m/s (0 where masked)
*_stderr                 as the above      jackknife standard errors (mass_density, momentum_density, velocity)
velocity_p_value         (ny,nx,3)         p-value of the test "no first harmonic" of each velocity component
velocity_resolved        (ny,nx,3)         bool, first harmonic resolved (Benjamini–Hochberg at ``alpha``)
replicates_mass_density  (G,p,ny,nx)       delete-a-group jackknife fits of <ρ̄> (G parts of the window)
replicates_momentum_...  (G,p,ny,nx,3)     the same for <p̄> (``replicates_momentum_density``)
=======================  ================  ==================================================================

Group attributes: order K, omega (rad/s), n_blocks (jackknife blocks), alpha, mask_density (kg/m^3: the velocity
is p/ρ where ρ reaches it). Version 1 files (bins only, no ``phase_method``) are refused: rerun ``rollcomp cg``.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from dataclasses import replace as _replace
from pathlib import Path

import numpy as np

from .common import ContractError, atomic_h5, open_contract, read_provenance, require_dataset

__all__ = ["FORMAT", "VERSION", "InletFields", "InletHarmonics", "write_inlet_fields", "read_inlet_fields"]

FORMAT = "rollcomp.inlet_fields"
VERSION = 2

def _check_arrays(obj, want: dict, layout: str = "") -> None:
    """Raise ``ValueError`` naming the first array of ``obj`` whose shape is not ``want[name]`` or that is not
    finite."""
    for name, shape in want.items():
        a = np.asarray(getattr(obj, name))
        if a.shape != shape:
            raise ValueError(f"{type(obj).__name__}.{name} has shape {a.shape}, expected {shape}{layout}")
        if a.dtype.kind == "f" and not np.all(np.isfinite(a)):
            raise ValueError(f"{type(obj).__name__}.{name} contains non-finite values")


HARMONIC_ARRAYS = ("mass_density", "momentum_density", "volume_fraction", "count", "velocity",
                   "mass_density_stderr", "momentum_density_stderr", "velocity_stderr")


@dataclass
class InletHarmonics:
    """The harmonic fit of the inlet fields (see the module docstring); arrays [coefficient, y, x(, component)]."""

    order: int
    omega: float
    n_blocks: int
    alpha: float
    mask_density: float
    mass_density: np.ndarray
    momentum_density: np.ndarray
    volume_fraction: np.ndarray
    count: np.ndarray
    velocity: np.ndarray
    mass_density_stderr: np.ndarray
    momentum_density_stderr: np.ndarray
    velocity_stderr: np.ndarray
    velocity_p_value: np.ndarray
    velocity_resolved: np.ndarray
    replicates_mass_density: np.ndarray | None = None
    replicates_momentum_density: np.ndarray | None = None

    @property
    def velocity_nodes(self) -> np.ndarray:
        """(ny, nx) bool: nodes whose mean density reaches ``mask_density``, where the velocity harmonics exist."""
        return np.asarray(self.mass_density)[0] >= self.mask_density

    @property
    def n_replicates(self) -> int:
        return 0 if self.replicates_mass_density is None else int(np.shape(self.replicates_mass_density)[0])

    def replicate(self, g: int) -> "InletHarmonics":
        """The fit without part g of the window (the delete-a-group jackknife), as an ``InletHarmonics``."""
        if not 0 <= g < self.n_replicates:
            raise ValueError(f"replicate {g} of {self.n_replicates}")
        return _replace(self, mass_density=self.replicates_mass_density[g],
                        momentum_density=self.replicates_momentum_density[g], replicates_mass_density=None,
                        replicates_momentum_density=None)

    def basis(self, t: float) -> np.ndarray:
        """[1, cos ωt, sin ωt, …] at time t (s) from the phase origin."""
        b = [1.0]
        for k in range(1, self.order + 1):
            b += [np.cos(k * self.omega * t), np.sin(k * self.omega * t)]
        return np.asarray(b)

    def validate(self, ny: int, nx: int) -> None:
        p = 2 * self.order + 1
        want = {"mass_density": (p, ny, nx), "momentum_density": (p, ny, nx, 3), "volume_fraction": (p, ny, nx),
                "count": (p, ny, nx), "velocity": (p, ny, nx, 3), "mass_density_stderr": (p, ny, nx),
                "momentum_density_stderr": (p, ny, nx, 3), "velocity_stderr": (p, ny, nx, 3),
                "velocity_p_value": (ny, nx, 3), "velocity_resolved": (ny, nx, 3)}
        if self.replicates_mass_density is not None:
            G = self.n_replicates
            want.update(replicates_mass_density=(G, p, ny, nx), replicates_momentum_density=(G, p, ny, nx, 3))
        _check_arrays(self, want)
        if not (self.order >= 1 and self.omega > 0 and self.n_blocks >= 3 and 0 < self.alpha < 1
                and self.mask_density >= 0):
            raise ValueError(f"InletHarmonics: order={self.order}, omega={self.omega}, n_blocks={self.n_blocks}, "
                             f"alpha={self.alpha}, mask_density={self.mask_density} out of range")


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
    phase_method: str = "bins"
    harmonic: InletHarmonics | None = None
    provenance: dict = field(default_factory=dict)

    def validate(self) -> "InletFields":
        """Check shapes and finiteness; raise ``ValueError`` naming the offending array."""
        nt, ny, nx = len(self.phase_times), len(self.y), len(self.x)
        want = {"mass_density": (nt, ny, nx), "momentum_density": (nt, ny, nx, 3), "velocity": (nt, ny, nx, 3),
                "mask": (nt, ny, nx), "volume_fraction": (nt, ny, nx), "count": (nt, ny, nx)}
        _check_arrays(self, want, " ([t, y, x])")
        if not (self.period > 0):
            raise ValueError(f"InletFields.period must be > 0, got {self.period}")
        pt = np.asarray(self.phase_times)
        if nt and (pt.min() < 0 or pt.max() >= self.period or np.any(np.diff(pt) <= 0)):
            raise ValueError("InletFields.phase_times must increase strictly within [0, period)")
        if self.phase_method not in ("harmonic", "bins"):
            raise ValueError(f"InletFields.phase_method={self.phase_method!r}; allowed: harmonic, bins")
        if (self.phase_method == "harmonic") != (self.harmonic is not None):
            raise ValueError("InletFields: phase_method 'harmonic' needs the harmonic fit, 'bins' must have none")
        if self.harmonic is not None:
            self.harmonic.validate(ny, nx)
        return self


def write_inlet_fields(path, fields: InletFields, scene_text: str = "") -> None:
    """Validate ``fields`` and write them atomically."""
    fields.validate()
    attrs = {"z_plane": float(fields.z_plane), "period": float(fields.period), "kernel": str(fields.kernel),
             "width": float(fields.width), "n_periods": int(fields.n_periods),
             "phase_method": str(fields.phase_method)}
    with atomic_h5(path, FORMAT, VERSION, scene_text, attrs) as f:
        for name in ("x", "y", "phase_times", "mass_density", "momentum_density", "velocity", "volume_fraction",
                     "count"):
            f.create_dataset(name, data=np.asarray(getattr(fields, name), float), compression="lzf")
        f.create_dataset("mask", data=np.asarray(fields.mask, bool), compression="lzf")
        h = fields.harmonic
        if h is not None:
            g = f.create_group("harmonic")
            for k in ("order", "n_blocks"):
                g.attrs[k] = int(getattr(h, k))
            for k in ("omega", "alpha", "mask_density"):
                g.attrs[k] = float(getattr(h, k))
            for name in HARMONIC_ARRAYS + ("velocity_p_value",):
                g.create_dataset(name, data=np.asarray(getattr(h, name), float), compression="lzf")
            g.create_dataset("velocity_resolved", data=np.asarray(h.velocity_resolved, bool), compression="lzf")
            if h.replicates_mass_density is not None:
                for name in ("replicates_mass_density", "replicates_momentum_density"):
                    g.create_dataset(name, data=np.asarray(getattr(h, name), float), compression="lzf")


def read_inlet_fields(path) -> InletFields:
    """Read and validate an ``inlet_fields.h5``."""
    path = Path(path)
    try:
        f = open_contract(path, FORMAT, VERSION)
    except ContractError as exc:
        if "version" in str(exc):
            raise ContractError(f"{exc}; version 1 files hold the bin average only: rerun `rollcomp cg`") from exc
        raise
    with f:
        try:
            data = {n: require_dataset(f, n) for n in ("x", "y", "phase_times", "mass_density",
                                                       "momentum_density", "velocity", "mask",
                                                       "volume_fraction", "count")}
            attrs = {k: f.attrs[k] for k in ("z_plane", "period", "kernel", "width", "n_periods", "phase_method")}
            attrs = {k: v.decode() if isinstance(v, bytes) else v for k, v in attrs.items()}
            harmonic = None
            if "harmonic" in f:
                g = f["harmonic"]
                arrays = {n: require_dataset(g, n) for n in HARMONIC_ARRAYS + ("velocity_p_value",
                                                                                 "velocity_resolved")}
                arrays["velocity_resolved"] = arrays["velocity_resolved"].astype(bool)
                if "replicates_mass_density" in g:
                    for name in ("replicates_mass_density", "replicates_momentum_density"):
                        arrays[name] = require_dataset(g, name)
                harmonic = InletHarmonics(order=int(g.attrs["order"]), omega=float(g.attrs["omega"]),
                                          n_blocks=int(g.attrs["n_blocks"]), alpha=float(g.attrs["alpha"]),
                                          mask_density=float(g.attrs["mask_density"]), **arrays)
        except KeyError as exc:
            raise ContractError(f"{path}: attribute or dataset {exc} missing") from exc
        prov = read_provenance(f)
    kernel = str(attrs["kernel"])
    fields = InletFields(x=data["x"], y=data["y"], z_plane=float(attrs["z_plane"]), period=float(attrs["period"]),
                         phase_times=data["phase_times"], mass_density=data["mass_density"],
                         momentum_density=data["momentum_density"], velocity=data["velocity"],
                         mask=data["mask"].astype(bool), volume_fraction=data["volume_fraction"],
                         count=data["count"], kernel=kernel, width=float(attrs["width"]),
                         n_periods=int(attrs["n_periods"]), phase_method=str(attrs["phase_method"]),
                         harmonic=harmonic, provenance=prov)
    try:
        return fields.validate()
    except ValueError as exc:
        raise ContractError(f"{path}: {exc}") from exc
