"""The device geometry of a scene (SI: m, rpm, rad/s): the B050H press (screw, chamber, rolls, hopper, the planes
z0..z4 of Table 3.1) or the periodic conveyor of thesis 2.2, told apart by ``device.kind``."""
from __future__ import annotations

import math
from typing import Annotated, Literal, Union

from pydantic import Field, model_validator

from .base import F, Model

__all__ = ["Screw", "Chamber", "Rolls", "Hopper", "Planes", "B050HDevice", "ConveyorProcedure", "ConveyorDevice",
           "Device"]


class Screw(Model):
    length: float = F(0.15, unit="m", doc="Screw length l_s from z = 0 to the tip at z1 (Table 3.1).", gt=0, le=2)
    pitch: float = F(0.0195, unit="m", doc="Pitch l_P of the helicoidal flight (Table 3.1).", gt=0, le=0.5)
    flight_thickness: float = F(0.005, unit="m", doc="Axial thickness t_sf of the blade (Table 3.1).", gt=0, le=0.1)
    blade_radius: float = F(0.0175, unit="m", doc="Flight radius R_B = d_sf/2 (Table 3.1).", gt=0, le=0.5)
    shaft_radius: float = F(0.0095, unit="m", doc="Shaft radius R_S = d_ss/2 (Table 3.1).", gt=0, le=0.5)
    casing_radius: float = F(0.0195, unit="m",
                             doc="Casing radius R_C. Table 3.1 gives d_c = 3.8 cm but the text (3.2.3, 3.3.1) "
                                 "states R_C = 1.95 cm and a 0.2 cm blade-casing gap; 1.95 cm lets r_max pass.",
                             gt=0, le=0.5)
    omega_rpm: float = F(48.0, unit="rpm", doc="Operational screw speed ω_S (Table 3.2).", gt=0, le=600)
    rotation: Literal["clockwise", "counterclockwise"] = F(
        "clockwise", doc="Sense of rotation seen with the flow coming towards the viewer (fig. 3.7).")

    @property
    def omega(self) -> float:
        """ω_S in rad/s."""
        return self.omega_rpm * 2 * math.pi / 60

    @property
    def period(self) -> float:
        """Screw period T_S = 2π/ω_S in s."""
        return 2 * math.pi / self.omega


class Chamber(Model):
    width: float = F(0.06, unit="m", doc="Side w of the square compaction-region section from z1 (3.3.1).", gt=0, le=1)
    taper_length: float = F(0.015, unit="m",
                            doc="Axial length over which the chamber side walls narrow from w to the roll "
                                "width w_R (cheek plates) after z1; the thesis leaves the transition open "
                                "(docs/geometry.md).", ge=0, le=1)


class Rolls(Model):
    diameter: float = F(0.10, unit="m", doc="Roll diameter d_R (Table 3.1).", gt=0, le=2)
    width: float = F(0.038, unit="m", doc="Roll width w_R; the cheek plates sit at x = ±w_R/2 (Table 3.1).",
                     gt=0, le=1)
    gap_dem: float = F(0.0036, unit="m", doc="Roll gap in the DEM, widened on purpose (Table 3.2, 3.2.3).",
                       gt=0, le=0.1)
    gap_fem: float = F(0.002, unit="m", doc="Minimum roll gap δ_min of the FEM and the experiment (3.2.1).",
                       gt=0, le=0.1)
    omega_rpm: float = F(6.0, unit="rpm", doc="Roll speed ω_R (Table 3.2); roll surface speed ω_R d_R/2.",
                         ge=0, le=120)

    @property
    def omega(self) -> float:
        return self.omega_rpm * 2 * math.pi / 60


class Hopper(Model):
    length: float = F(0.04, unit="m", doc="Axial length (along z) of the hopper opening above the screw back; "
                                           "not given in the thesis (chosen to keep the screw flooded).",
                      gt=0, le=1)
    width: float = F(0.035, unit="m", doc="Opening width along x; narrower than the casing diameter 2 R_C.", gt=0,
                     le=1)
    height: float = F(0.05, unit="m", doc="Height of the hopper above the casing axis.", gt=0, le=1)
    z_start: float = F(0.0, unit="m", doc="Axial position of the hopper's back wall.", ge=0, le=2)


class Planes(Model):
    z0: float = F(0.12, unit="m", doc="Monitoring plane inside the screw barrel (Table 3.3).")
    z1: float = F(0.15, unit="m", doc="Compaction-region inlet, the screw tip; the CG and FEM inlet plane.")
    z2: float = F(0.165, unit="m", doc="Where the rolls meet the chamber walls (Table 3.3).")
    z3: float = F(0.1875, unit="m", doc="Mid point between z2 and z4 (Table 3.3).")
    z4: float = F(0.21, unit="m", doc="Roll gap: the plane of the roll axes (Table 3.3).")

    @model_validator(mode="after")
    def _ordered(self):
        zs = [self.z0, self.z1, self.z2, self.z3, self.z4]
        if any(b <= a for a, b in zip(zs, zs[1:])):
            raise ValueError(f"planes must increase z0 < z1 < z2 < z3 < z4, got {zs}")
        return self

    def as_list(self) -> list[float]:
        return [self.z0, self.z1, self.z2, self.z3, self.z4]


class B050HDevice(Model):
    kind: Literal["b050h"] = F("b050h", doc="The Komarek B050H press: hopper, screw, chamber, rolls (fig. 3.2).")
    screw: Screw = Field(default_factory=Screw)
    chamber: Chamber = Field(default_factory=Chamber)
    rolls: Rolls = Field(default_factory=Rolls)
    hopper: Hopper = Field(default_factory=Hopper)
    planes: Planes = Field(default_factory=Planes)


class ConveyorProcedure(Model):
    """Fill-settle-cut-run procedure and sampling of the chapter-2 conveyor (thesis 2.2; docs/conveyor.md)."""

    settle_time: float = F(0.5, unit="s", doc="Settling under gravity per fill round, screw at rest.", gt=0,
                           le=100)
    settle_rounds: int = F(4, doc="Fill + settle rounds (each tops up the space freed by compaction).", ge=1,
                           le=50)
    lattice_gap: float = F(0.02, unit="2 r_max", doc="Relative gap of the fill lattice (nearest-neighbour "
                                                     "distance 2 r_max (1 + gap)).", ge=0, le=1)
    transient_time: float = F(10.0, unit="s", doc="Screw running before the gathering (thesis: 10 s).", ge=0,
                              le=1e4)
    gather_time: float = F(10.0, unit="s", doc="Data gathering (thesis: 10 s).", gt=0, le=1e4)
    snapshot_interval: float = F(0.05, unit="s", doc="Interval of the sampled snapshots (thesis: 0.05 s).",
                                 gt=0, le=10)
    level_window: float = F(0.5, unit="s", doc="Averaging window of levels and velocities (thesis: 0.5 s).",
                            gt=0, le=100)
    slice_length: float | None = F(None, unit="m", doc="Axial slice of the levels; default 2 r_P (thesis: 75 "
                                                       "slices over 15 cm).", gt=0, le=1)
    packing_fraction: float = F(0.63, unit="-", doc="Packing fraction φ of the η/φ rescaling (thesis 2.3.3).",
                                gt=0, le=1)

    @model_validator(mode="after")
    def _windows(self):
        if self.level_window < self.snapshot_interval:
            raise ValueError(f"level_window = {self.level_window} s must be >= snapshot_interval = "
                             f"{self.snapshot_interval} s")
        if self.gather_time < self.level_window:
            raise ValueError(f"gather_time = {self.gather_time} s must be >= level_window = {self.level_window} s")
        return self


class ConveyorDevice(Model):
    kind: Literal["conveyor"] = F("conveyor", doc="Chapter-2 periodic screw conveyor (no hopper, no rolls).")
    screw: Screw = Field(default_factory=lambda: Screw(pitch=0.03, length=0.15, omega_rpm=48.0))
    fill_level: float = F(0.5, unit="-", doc="Fill level ε = y/R_C of eq. 2.1 (particles above y = ε R_C are "
                                             "removed after settling); −1 empty, 1 full.", ge=-1, le=1)
    n_sections: int = F(5, doc="Axial sections one pitch apart for the mean volume throughput.", ge=1, le=100)
    procedure: ConveyorProcedure = Field(default_factory=ConveyorProcedure)


Device = Annotated[Union[B050HDevice, ConveyorDevice], Field(discriminator="kind")]
