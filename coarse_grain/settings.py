"""Settings of the CG stage: :class:`CGSettings` (SI units; defaults the thesis' 3.2.5 and 3.3.1), their range
checks, and :func:`settings_from_scene`, the only code of the stage that knows the scene schema."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from .diagnostics import rotation_sign
from .fields import MODES
from .grid import PlaneGrid, check_width
from .kernels import KERNELS
from .phase import RULES

__all__ = ["CGSettings", "SettingsError", "settings_from_scene", "PHASE_METHODS"]


class SettingsError(ValueError):
    """A CG setting is out of range."""


PHASE_METHODS = ("harmonic", "bins")


@dataclass(frozen=True)
class CGSettings:
    """Parameters of the CG stage, SI units (defaults: the thesis, 3.2.5 and 3.3.1)."""

    plane_z: float = 0.15                    # m, CG plane (z1)
    grid_length: float = 0.05                # m, side l of the square grid region
    n_x: int = 39                            # nodes along x
    n_y: int = 25                            # nodes along y
    center_xy: tuple = (0.0, 0.0)            # m, grid centre
    kernel: str = "lucy"
    mode: str = "plane"
    width: float = 2.25e-3                   # m, Δ = 2.5 r_P
    slab_thickness: float | None = None      # m, slab mode only (default 2Δ)
    mask_density: float = 78.0               # kg/m³ (0.05 ρ_P)
    n_periods: int = 5                       # N, eq. 3.11
    phase_bins: int | None = None            # default round(T_S/Δt)
    phase_rule: str = "linear"               # off-grid output times (coarse_grain.phase)
    phase_method: str = "harmonic"          # "harmonic" (coarse_grain.harmonic) or "bins" (eq. 3.11)
    harmonics: int = 1                       # K, harmonic method
    trend: bool = False                      # linear drift term, harmonic method
    significance: float = 0.05               # α of the first-harmonic test
    blocks_per_period: int = 4               # jackknife blocks per T_S
    noise_groups: int = 4                    # G delete-a-group replicates of the fit for the FEM's noise band (0: none)
    omega: float = 48 * 2 * math.pi / 60     # rad/s, ω_S
    rotation: str = "clockwise"              # seen with the flow coming towards the viewer
    chamber_width: float | None = 0.06       # m, w of eq. 3.10 (None: no side walls)
    max_radius: float = 0.99e-3              # m, max r_j of eq. 3.10
    particle_density: float = 1560.0         # kg/m³, ρ_P (flux check: ρ_P V̇)
    diagnostic_planes: tuple = (0.12, 0.15, 0.165)   # m, z0, z1, z2 (fig. 3.10)
    profile_z: tuple = (0.0, 0.21)           # m, axial range of the cylindrical profiles
    profile_slice: float = 0.002             # m, axial slice width (chapter 2: 2 mm)
    axis_xy: tuple = (0.0, 0.0)              # m, screw axis
    throughput_smooth: float | None = None   # s, moving average of V̇ before eq. 3.9 (default T_S)
    t_start: float | None = None             # s, start of the phase-average window (default: see _window)
    extra: dict = field(default_factory=dict)

    @property
    def period(self) -> float:
        return 2 * math.pi / self.omega

    def grid(self) -> PlaneGrid:
        return PlaneGrid(self.grid_length, self.grid_length, self.n_x, self.n_y,
                         origin=(float(self.center_xy[0]), float(self.center_xy[1]), float(self.plane_z)))

    def validate(self) -> "CGSettings":
        def pos(name):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise SettingsError(f"cg setting {name}={v!r} must be a finite positive number")
        for n in ("grid_length", "width", "omega", "particle_density", "profile_slice"):
            pos(n)
        if self.kernel not in KERNELS:
            raise SettingsError(f"cg setting kernel={self.kernel!r}; allowed: {', '.join(KERNELS)}")
        if self.mode not in MODES:
            raise SettingsError(f"cg setting mode={self.mode!r}; allowed: {', '.join(MODES)}")
        if self.phase_rule not in RULES:
            raise SettingsError(f"cg setting phase_rule={self.phase_rule!r}; allowed: {', '.join(RULES)}")
        rotation_sign(self.rotation)
        if not (math.isfinite(self.mask_density) and self.mask_density >= 0):
            raise SettingsError(f"cg setting mask_density={self.mask_density!r} must be ≥ 0 kg/m³")
        if not (isinstance(self.n_periods, int) and self.n_periods >= 1):
            raise SettingsError(f"cg setting n_periods={self.n_periods!r} must be an integer ≥ 1")
        if self.phase_method not in PHASE_METHODS:
            raise SettingsError(f"cg setting phase_method={self.phase_method!r}; allowed: {', '.join(PHASE_METHODS)}")
        if not (isinstance(self.harmonics, int) and self.harmonics >= 1):
            raise SettingsError(f"cg setting harmonics={self.harmonics!r} must be an integer ≥ 1")
        if not (isinstance(self.noise_groups, int) and (self.noise_groups == 0 or self.noise_groups >= 2)):
            raise SettingsError(f"cg setting noise_groups={self.noise_groups!r} must be 0 or an integer ≥ 2")
        if not (0 < self.significance < 0.5):
            raise SettingsError(f"cg setting significance={self.significance!r} must be in (0, 0.5)")
        if self.profile_z[1] <= self.profile_z[0]:
            raise SettingsError(f"cg setting profile_z={self.profile_z!r} must be an increasing pair in m")
        check_width(self.grid(), self.width, self.chamber_width, self.max_radius)
        return self


def settings_from_scene(scene) -> CGSettings:
    """Read ``scene.cg.*``, ``scene.device.*``, ``scene.particles.*`` into a ``CGSettings``."""
    cg, dev, part = scene.cg, scene.device, scene.particles
    planes = getattr(dev, "planes", None)
    z1 = cg.plane_z if cg.plane_z is not None else (planes.z1 if planes is not None else dev.screw.length)
    diag = (planes.z0, planes.z1, planes.z2) if planes is not None else (0.5 * dev.screw.length,)
    z_end = planes.z4 if planes is not None else dev.screw.length
    chamber = getattr(dev, "chamber", None)
    return CGSettings(
        plane_z=float(z1), grid_length=float(cg.grid.size), n_x=int(cg.grid.nx), n_y=int(cg.grid.ny),
        center_xy=(float(cg.grid.center_x), float(cg.grid.center_y)), kernel=cg.kernel, mode=cg.mode,
        width=float(cg.width_factor * part.radius), slab_thickness=getattr(cg, "slab_thickness", None),
        mask_density=float(cg.mask_threshold * part.density), n_periods=int(cg.n_periods),
        phase_bins=cg.phase_bins, phase_rule=getattr(cg, "phase_rule", "linear"),
        phase_method=cg.phase_method, harmonics=int(cg.harmonics), trend=bool(cg.trend),
        significance=float(cg.significance), blocks_per_period=int(cg.blocks_per_period),
        noise_groups=int(cg.noise_groups),
        omega=float(dev.screw.omega), rotation=dev.screw.rotation,
        chamber_width=float(chamber.width) if chamber is not None else None,
        max_radius=float(part.r_max), particle_density=float(part.density),
        diagnostic_planes=tuple(float(z) for z in diag), profile_z=(0.0, float(z_end)),
        profile_slice=float(getattr(cg, "profile_slice", 0.002)),
        t_start=None if getattr(cg, "t_start", None) is None else float(cg.t_start),
    ).validate()
