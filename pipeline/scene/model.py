"""The scene (:class:`Scene`): its sections and the cross-field checks that no single section can make, each with
its thesis rule (clearance 2 r_max < R_C − R_B, 3.2.3; the CG grid of eq. 3.10; the roll gaps; SI units)."""
from __future__ import annotations

import math
from typing import Any, Literal

from pydantic import Field, PrivateAttr

from .base import F, Model
from .device import B050HDevice, Device
from .materials import Contacts, ParticleMaterial, WallMaterial
from .stages import CgSettings, DemSettings, Effects, FemSettings

__all__ = ["Scene"]


class Scene(Model):
    name: str = F(doc="Scene name; outputs go to results/<name>/.", pattern=r"^[A-Za-z0-9_.-]+$", max_length=80)
    description: str = F("", doc="What the scene is for and how it departs from the thesis.")
    fidelity: Literal["test", "quick", "standard", "paper"] = F("quick", doc="Fidelity preset label "
                                                                           "(printed on figures).")
    seed: int = F(12345, doc="Seed of every random choice; a run is reproducible from its scene.", ge=0)
    device: Device = Field(default_factory=B050HDevice, description="Device geometry (discriminated by `kind`).")
    particles: ParticleMaterial = Field(default_factory=ParticleMaterial)
    walls: WallMaterial = Field(default_factory=WallMaterial)
    contacts: Contacts = Field(description="Pair laws (required: restitution and friction of the powder).")
    effects: Effects = Field(default_factory=Effects)
    dem: DemSettings = Field(default_factory=DemSettings)
    cg: CgSettings = Field(default_factory=CgSettings)
    fem: FemSettings = Field(default_factory=FemSettings)
    gravity: float = F(9.81, unit="m/s^2", doc="Gravity magnitude, along −y.", ge=0, le=100)

    # --- cross-field checks -------------------------------------------------------------------------
    def cross_field_problems(self) -> list[tuple[str, Any, str]]:
        p: list[tuple[str, Any, str]] = []
        if self.cg.noise_groups == 1:
            p.append(("cg.noise_groups", 1, "must be 0 (none) or at least 2 (a jackknife needs two parts)"))
        if self.fem.noise_band and (self.cg.phase_method != "harmonic" or self.cg.noise_groups < 2):
            p.append(("fem.noise_band", True, "needs the harmonic phase average (cg.phase_method: harmonic) with "
                      "cg.noise_groups >= 2"))
        if self.cg.phase_method == "harmonic":
            if self.cg.n_periods < 2:
                p.append(("cg.n_periods", self.cg.n_periods, "the harmonic phase average needs a window of at "
                          "least 2 screw periods (or set cg.phase_method: bins)"))
            t_s = 2 * math.pi / self.device.screw.omega
            k_max = math.ceil(t_s / (2 * self.dem.output_interval)) - 1
            if self.cg.harmonics > k_max:
                p.append(("cg.harmonics", self.cg.harmonics, f"must be <= {k_max}: the Nyquist limit "
                          f"T_S/(2 dem.output_interval) = {t_s / (2 * self.dem.output_interval):.4g} of the "
                          f"snapshot spacing"))
        if self.fem.max_periods is not None and self.fem.max_periods < self.fem.n_periods:
            p.append(("fem.max_periods", self.fem.max_periods,
                      f"must be at least fem.n_periods = {self.fem.n_periods} (the least simulated periods)"))
        s, r = self.device.screw, self.particles
        d_max = 2 * r.r_max
        clearance = s.casing_radius - s.blade_radius
        if not s.shaft_radius < s.blade_radius < s.casing_radius:
            p.append(("device.screw", [s.shaft_radius, s.blade_radius, s.casing_radius],
                      "need shaft_radius < blade_radius < casing_radius"))
        elif isinstance(self.device, B050HDevice) and d_max >= clearance:
            # thesis 3.2.3: the particle size of the press was chosen so that every particle passes the gap
            p.append(("particles.radius", r.radius,
                      f"largest particle diameter 2 r_max = {d_max:.4g} m must pass the blade-casing clearance "
                      f"R_C - R_B = {clearance:.4g} m (r_max = radius (1 + polydispersity); thesis 3.2.3)"))
        elif not isinstance(self.device, B050HDevice) and r.r_max - clearance / 2 >= self.dem.max_overlap * r.r_max:
            # conveyor (thesis 2.2: r = 1 mm ± 10 % in a 2 mm clearance): particles larger than the clearance are
            # allowed (they cannot enter it), but one wedged between blade tip and casing overlaps each face by
            # r_max − c/2, which must stay below the overlap watch
            p.append(("particles.radius", r.radius,
                      f"a largest particle (r_max = {r.r_max:.4g} m) wedged in the blade-casing clearance R_C - R_B "
                      f"= {clearance:.4g} m would overlap each face by r_max - clearance/2 = "
                      f"{r.r_max - clearance / 2:.4g} m = {1 - clearance / (2 * r.r_max):.3g} r_max, not below "
                      f"dem.max_overlap = {self.dem.max_overlap} r: need 2 r_max (1 - max_overlap) < clearance"))
        if s.flight_thickness >= s.pitch:
            p.append(("device.screw.flight_thickness", s.flight_thickness, f"must be < pitch ({s.pitch})"))
        if isinstance(self.device, B050HDevice):
            dev = self.device
            if dev.rolls.gap_dem <= d_max:
                p.append(("device.rolls.gap_dem", dev.rolls.gap_dem,
                          f"the DEM gap must exceed the largest particle diameter {d_max:.4g} m"))
            if dev.rolls.gap_dem >= dev.rolls.diameter:
                p.append(("device.rolls.gap_dem", dev.rolls.gap_dem,
                          f"must be below the roll diameter device.rolls.diameter = {dev.rolls.diameter}"))
            if 2 * s.casing_radius > dev.chamber.width:
                p.append(("device.chamber.width", dev.chamber.width,
                          f"the chamber must be at least the casing diameter {2 * s.casing_radius:.4g} m"))
            if dev.rolls.width > dev.chamber.width:
                p.append(("device.rolls.width", dev.rolls.width,
                          f"the roll width must not exceed the chamber width {dev.chamber.width}"))
            if abs(dev.planes.z1 - s.length) > 1e-9:
                p.append(("device.planes.z1", dev.planes.z1,
                          f"z1 is the screw tip: must equal device.screw.length = {s.length}"))
            # eq. 3.10: max(dx, dy) < Δ < w/2 − l/2 − max(r_j)
            g = self.cg.grid
            delta = self.cg.width_factor * r.radius
            upper = dev.chamber.width / 2 - g.size / 2 - r.r_max
            if not max(g.dx, g.dy) < delta:
                p.append(("cg.width_factor", self.cg.width_factor,
                          f"eq. 3.10 left side violated: max(dx, dy) = {max(g.dx, g.dy):.4g} m must be < "
                          f"Δ = width_factor·r_P = {delta:.4g} m (refine cg.grid.nx/ny or widen Δ)"))
            if not delta < upper:
                p.append(("cg.grid.size", g.size,
                          f"eq. 3.10 right side violated: Δ = {delta:.4g} m must be < w/2 − l/2 − r_max = "
                          f"{upper:.4g} m (shrink cg.grid.size or Δ)"))
            if abs(g.center_x) + g.size / 2 > dev.chamber.width / 2 or abs(g.center_y) + g.size / 2 > \
                    dev.chamber.width / 2:
                p.append(("cg.grid", [g.center_x, g.center_y, g.size], "the CG square must lie in the chamber"))
            if self.cg.plane_z is not None and not dev.planes.z0 <= self.cg.plane_z <= dev.planes.z4:
                p.append(("cg.plane_z", self.cg.plane_z, f"must lie between z0 and z4 "
                                                         f"({dev.planes.z0}..{dev.planes.z4})"))
            if dev.rolls.gap_fem >= dev.rolls.diameter / 2:
                p.append(("device.rolls.gap_fem", dev.rolls.gap_fem, "must be well below the roll radius"))
            if dev.hopper.z_start + dev.hopper.length > s.length:
                p.append(("device.hopper", [dev.hopper.z_start, dev.hopper.length],
                          f"the hopper must end before the screw tip z1 = {s.length}"))
        else:
            if not self.effects.dem.periodic:
                p.append(("effects.dem.periodic", False, "the conveyor device is periodic: set true"))
            if self.effects.dem.rolls or self.effects.dem.insertion:
                p.append(("effects.dem", {"rolls": self.effects.dem.rolls,
                                          "insertion": self.effects.dem.insertion},
                          "the conveyor has no rolls and no insertion: set both false"))
        if self.effects.dem.periodic and isinstance(self.device, B050HDevice):
            p.append(("effects.dem.periodic", True, "the B050H press is not periodic: set false"))
        return p

    # --- convenience ------------------------------------------------------------------------------
    @property
    def cg_plane_z(self) -> float:
        if self.cg.plane_z is not None:
            return self.cg.plane_z
        return self.device.planes.z1 if isinstance(self.device, B050HDevice) else self.device.screw.length / 2

    @property
    def cg_width(self) -> float:
        """CG width Δ in m."""
        return self.cg.width_factor * self.particles.radius

    _source_text: str = PrivateAttr("")

    @property
    def source_text(self) -> str:
        """The scene file's text, as read (provenance of every output)."""
        return self._source_text
