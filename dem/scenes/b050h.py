"""Geometry of the Komarek B050H press (thesis fig. 3.2, Table 3.1) built from the scene's parameters.

Axes (docs/geometry.md): z along the screw axis in the direction of flow, y vertical (gravity −y), x horizontal;
the screw runs from its back wall at z = 0 to its tip at z1 = l_s; the roll axes lie along x at z = z4,
y = ±(R + δ/2) (R = d_R/2, δ = DEM gap). Lengths in m, angular velocities in rad/s.

Parts (every number derived from ``scene.device``; nothing hard-coded but small clearances given in r_max):

* casing: inner cylinder ρ = R_C over [0, z1], with a window where the hopper opens into it
  (|x| < w_h/2, y > 0, z_h0 < z < z_h1): there the casing is the sector φ ∈ [π − φ_a, 2π + φ_a] (φ from +x
  towards +y, cos φ_a = w_h / 2R_C);
* back wall: disc at z = 0; hopper walls: two side plates x = ±w_h/2 from the casing up to the hopper height
  and two end annuli (inner radius R_C) at z_h0 (if > 0) and z_h1, open top;
* shaft ρ = R_S over [0, z1] with its tip disc at z1, and the helicoidal flight (pitch l_P, axial thickness t_sf,
  radii R_S..R_B) from z = 0 to z1, all turning at ω_S about z; clockwise seen from +z (flow towards the viewer)
  is ω_z = −ω_S, and the flight is then right-handed (λ = +l_P/2π) so that its flanks move along +z;
* compaction chamber: an annulus at z1 (inner radius R_C) closes the square w × w section around the casing
  mouth; plates y = ±w/2 from z1 to where the roll surfaces reach |y| = w/2 (z_meet; z2 of Table 3.3);
  side walls x = ±w/2 narrowing linearly over ``chamber.taper_length`` to the roll width w_R, then the cheek
  plates x = ±w_R/2 up to past the gap;
* rolls: solid cylinders (radius R, width w_R, axis x), the upper one (y > 0) turning at ω_x = −ω_R and the lower
  one at +ω_R, so both surfaces move along +z at the gap;
* gate: a plate across the gap at z = z4, active during loading only;
* outlet: particles whose centre passes z_out = z4 + max(4 r_max, R/10) are removed.

:func:`b050h_geometry` gives the derived numbers and the list of :class:`Part` records; :func:`inside_device`
the device's free volume (ignoring the screw), used by the pre-fill and by the leak watch.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["B050HGeometry", "Part", "GeometryError", "b050h_geometry", "inside_device", "chamber_half_width"]


class GeometryError(ValueError):
    """The scene's device parameters do not make a buildable press; names the key, value and what is allowed."""


@dataclass
class Part:
    """One wall, as a ``dem.walls.WallSet.add_<kind>(**params)`` call (m; kind in cylinder, disc, annulus,
    rectangle, roll, helicoid).

    ``role`` picks the motion: ``static``, ``screw`` (turns about +z through the axis at the geometry's signed
    ``omega_screw``), ``roll_upper`` / ``roll_lower`` (about +x through their centre at ∓ω_R), ``gate`` (active
    during loading only). ``omega`` is the operational signed angular velocity (rad/s) about ``rot_axis``.
    """

    name: str
    kind: str
    params: dict
    role: str = "static"
    rot_point: np.ndarray | None = None
    rot_axis: np.ndarray | None = None
    omega: float = 0.0


@dataclass
class B050HGeometry:
    """Derived dimensions of the press (m, rad/s) and its parts."""

    R_S: float
    R_B: float
    R_C: float
    pitch: float
    t_flight: float
    z1: float
    omega_screw: float          # signed ω_z of the screw (rad/s), −ω_S for clockwise
    lam: float                  # helix lead per radian λ (m/rad)
    hopper_z0: float
    hopper_z1: float
    hopper_w: float
    hopper_h: float
    w: float
    taper: float
    w_R: float
    R: float
    gap: float
    y_roll: float               # |y| of the roll axes, R + δ/2
    z4: float
    z_meet: float               # where the roll surfaces reach |y| = w/2 (Table 3.3's z2)
    z_out: float                # outlet: centres past this are removed
    z_end: float                # end of the cheek plates
    omega_roll: float           # ω_R (rad/s), magnitude
    r_max: float
    planes: list = field(default_factory=list)
    parts: list = field(default_factory=list)

    @property
    def z_taper_end(self) -> float:
        return self.z1 + self.taper

    @property
    def window_angles(self) -> tuple[float, float]:
        """Angular window (φ_a, φ_b) of the hopper opening in the casing, φ from +x towards +y."""
        pa = math.acos(self.hopper_w / (2 * self.R_C))
        return pa, math.pi - pa

    @property
    def hopper_y_bottom(self) -> float:
        """Height at which the hopper side plates meet the casing."""
        return math.sqrt(self.R_C ** 2 - (self.hopper_w / 2) ** 2)

    def part(self, name: str) -> Part:
        for p in self.parts:
            if p.name == name:
                return p
        raise KeyError(name)

    def bounding_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Box (m) holding the whole free volume of the device."""
        half = max(self.w / 2, self.hopper_w / 2, self.R_C)
        lo = np.array([-half, -max(self.w / 2, self.R_C), 0.0])
        hi = np.array([half, max(self.hopper_h, self.w / 2), self.z_end])
        return lo, hi


def _e(*c):
    return np.array(c, float)


X, Y, Z = _e(1, 0, 0), _e(0, 1, 0), _e(0, 0, 1)


def chamber_half_width(g: B050HGeometry, z) -> np.ndarray:
    """Half width along x of the chamber at axial position z: w/2 at z1 narrowing linearly to w_R/2 at z1 + taper."""
    z = np.asarray(z, float)
    if g.taper <= 0:
        return np.where(z < g.z1, g.w / 2, g.w_R / 2)
    s = np.clip((z - g.z1) / g.taper, 0.0, 1.0)
    return g.w / 2 + s * (g.w_R / 2 - g.w / 2)


def b050h_geometry(scene) -> B050HGeometry:
    """Derived dimensions and wall parts of the B050H press of ``scene`` (a :class:`pipeline.scene.Scene`)."""
    dev = scene.device
    if getattr(dev, "kind", None) != "b050h":
        raise GeometryError(f"device.kind: got {getattr(dev, 'kind', None)!r}; the B050H builder needs 'b050h'")
    s, ch, ro, ho, pl = dev.screw, dev.chamber, dev.rolls, dev.hopper, dev.planes
    r_max = scene.particles.r_max
    R = ro.diameter / 2
    y_roll = R + ro.gap_dem / 2
    w = ch.width
    if y_roll - w / 2 >= R:
        raise GeometryError(f"device.rolls.gap_dem: got {ro.gap_dem}; the rolls (radius {R} m, axes at |y| = R + "
                            f"gap_dem/2 = {y_roll:.4g} m) do not reach into the chamber of half width {w / 2} m: "
                            f"need gap_dem < device.chamber.width")
    z4 = pl.z4
    z_meet = z4 - math.sqrt(R * R - (y_roll - w / 2) ** 2)
    z1 = s.length
    if z_meet <= z1:
        raise GeometryError(f"device.planes.z4: got {z4}; the rolls would reach into the screw barrel (they meet "
                            f"the chamber walls at z = {z_meet:.4g} m <= z1 = {z1}); move z4 downstream")
    if z1 + ch.taper_length > z_meet + 1e-12:
        raise GeometryError(f"device.chamber.taper_length: got {ch.taper_length}; the narrowing must end before "
                            f"the rolls meet the chamber walls: taper_length <= z_meet - z1 = {z_meet - z1:.4g} m")
    if ho.width >= 2 * s.casing_radius:
        raise GeometryError(f"device.hopper.width: got {ho.width}; the hopper opening must be narrower than the "
                            f"casing diameter 2 R_C = {2 * s.casing_radius:.4g} m")
    if ho.height <= s.casing_radius + 4 * r_max:
        raise GeometryError(f"device.hopper.height: got {ho.height}; must exceed R_C + 4 r_max = "
                            f"{s.casing_radius + 4 * r_max:.4g} m")
    sense = -1.0 if s.rotation == "clockwise" else 1.0   # ω_z: clockwise seen from +z is negative about +z
    omega_z = sense * s.omega
    lam = -sense * s.pitch / (2 * math.pi)               # flanks move along +z: λ ω_z < 0
    z_out = z4 + max(4 * r_max, 0.1 * R)
    g = B050HGeometry(
        R_S=s.shaft_radius, R_B=s.blade_radius, R_C=s.casing_radius, pitch=s.pitch, t_flight=s.flight_thickness,
        z1=z1, omega_screw=omega_z, lam=lam, hopper_z0=ho.z_start, hopper_z1=ho.z_start + ho.length,
        hopper_w=ho.width, hopper_h=ho.height, w=w, taper=ch.taper_length, w_R=ro.width, R=R, gap=ro.gap_dem,
        y_roll=y_roll, z4=z4, z_meet=z_meet, z_out=z_out, z_end=z_out + 4 * r_max, omega_roll=ro.omega,
        r_max=r_max, planes=pl.as_list())
    g.parts = _parts(g)
    return g


def _parts(g: B050HGeometry) -> list[Part]:
    P = []
    o = _e(0, 0, 0)
    rho_hop = math.hypot(g.hopper_w / 2, g.hopper_h) * 1.02          # annuli large enough to close the hopper ends
    rho_ch = math.sqrt(2) * g.w / 2 * 1.02                          # ... and the square chamber around the mouth

    def ann(name, z, r_in, r_out, **kw):
        if r_in == 0:
            return Part(name, "disc", dict(center=_e(0, 0, z), normal=Z, radius=r_out), **kw)
        return Part(name, "annulus", dict(center=_e(0, 0, z), normal=Z, r_inner=r_in, r_outer=r_out), **kw)

    def cyl(name, r, z0, z1, inner, **kw):
        return Part(name, "cylinder", dict(axis_point=o, axis_dir=Z, radius=r, z_min=z0, z_max=z1, inner=inner),
                    **kw)

    def rect(name, center, e1, e2, **kw):      # rectangle from its centre and full edge vectors
        return Part(name, "rectangle", dict(corner=center - 0.5 * (e1 + e2), edge1=e1, edge2=e2), **kw)

    # --- barrel and hopper
    if g.hopper_z0 > 0:
        P.append(ann("back_wall", 0.0, 0.0, g.R_C))
        P.append(cyl("casing_rear", g.R_C, 0.0, g.hopper_z0, True))
        P.append(ann("hopper_back", g.hopper_z0, g.R_C, rho_hop))
    else:
        P.append(ann("back_wall", 0.0, 0.0, rho_hop))
    pa, pb = g.window_angles
    P.append(Part("casing_window", "cylinder", dict(axis_point=o, axis_dir=Z, radius=g.R_C, z_min=g.hopper_z0,
                                                    z_max=g.hopper_z1, inner=True, phi_range=(pb, pa + 2 * math.pi),
                                                    u_dir=X)))
    P.append(ann("hopper_front", g.hopper_z1, g.R_C, rho_hop))
    P.append(cyl("casing", g.R_C, g.hopper_z1, g.z1, True))
    yb = g.hopper_y_bottom
    Lz = g.hopper_z1 - g.hopper_z0
    Hy = g.hopper_h - yb
    for sgn, nm in ((1, "hopper_side_pos"), (-1, "hopper_side_neg")):
        P.append(rect(nm, _e(sgn * g.hopper_w / 2, yb + Hy / 2, g.hopper_z0 + Lz / 2), Lz * Z, Hy * Y))
    # --- screw: shaft, tip disc and flight turn at ω_S about +z
    scr = dict(role="screw", rot_point=o, rot_axis=Z, omega=g.omega_screw)
    P.append(cyl("shaft", g.R_S, 0.0, g.z1, False, **scr))
    P.append(ann("shaft_tip", g.z1, 0.0, g.R_S, **scr))
    th = g.t_flight / 2
    P.append(Part("flight", "helicoid", dict(axis_point=o, axis_dir=Z, pitch=g.pitch, r_inner=g.R_S,
                                             r_outer=g.R_B, thickness=g.t_flight, z_start=th, z_end=g.z1 - th,
                                             handedness=1 if g.lam > 0 else -1, phase=0.0, u_dir=X), **scr))
    # --- compaction chamber
    P.append(ann("chamber_back", g.z1, g.R_C, rho_ch))
    z_plate_end = g.z_meet + min(4 * g.r_max, 0.5 * (g.z4 - g.z_meet))   # reach a little into the rolls
    Lp = z_plate_end - g.z1
    for sgn, nm in ((1, "chamber_top"), (-1, "chamber_bottom")):
        P.append(rect(nm, _e(0, sgn * g.w / 2, g.z1 + Lp / 2), g.w * X, Lp * Z))
    if g.taper > 0:
        for sgn, nm in ((1, "taper_pos"), (-1, "taper_neg")):
            e1 = _e(sgn * (g.w_R - g.w) / 2, 0, g.taper)        # from (±w/2, z1) to (±w_R/2, z1 + taper)
            c = _e(sgn * (g.w + g.w_R) / 4, 0, g.z1 + g.taper / 2)
            P.append(rect(nm, c, e1, g.w * Y))
    Lc = g.z_end - g.z_taper_end
    for sgn, nm in ((1, "cheek_pos"), (-1, "cheek_neg")):
        P.append(rect(nm, _e(sgn * g.w_R / 2, 0, g.z_taper_end + Lc / 2), Lc * Z, g.w * Y))
    # --- rolls (axis x); upper roll turns at -ω_R about +x, lower at +ω_R: both surfaces move along +z at the gap
    for sgn, role in ((1, "roll_upper"), (-1, "roll_lower")):
        c = _e(0, sgn * g.y_roll, g.z4)
        P.append(Part(role, "roll", dict(center=c, radius=g.R, width=g.w_R, axis_dir=X), role=role, rot_point=c,
                      rot_axis=X, omega=-sgn * g.omega_roll))
    # --- gate closing the gap during loading
    hy = g.gap / 2 + 2 * g.r_max
    P.append(rect("gate", _e(0, 0, g.z4), g.w_R * X, 2 * hy * Y, role="gate"))
    return P


def inside_device(g: B050HGeometry, p: np.ndarray) -> np.ndarray:
    """True where the points p (n, 3) lie in the free volume of hopper, barrel (outside the shaft) or chamber
    (outside the rolls, before the outlet). The flight is not excluded (use the wall distances for that)."""
    p = np.atleast_2d(np.asarray(p, float))
    x, y, z = p[:, 0], p[:, 1], p[:, 2]
    rho = np.hypot(x, y)
    barrel = (z > 0) & (z < g.z1) & (rho > g.R_S) & (rho < g.R_C)
    hopper = (np.abs(x) < g.hopper_w / 2) & (z > g.hopper_z0) & (z < g.hopper_z1) & (y > 0) & (y < g.hopper_h) \
        & (rho > g.R_S)
    d_up = np.hypot(y - g.y_roll, z - g.z4)
    d_lo = np.hypot(y + g.y_roll, z - g.z4)
    chamber = (z >= g.z1) & (z < g.z_out) & (np.abs(y) < g.w / 2) & (np.abs(x) < chamber_half_width(g, z)) \
        & ((d_up > g.R) | (np.abs(x) > g.w_R / 2)) & ((d_lo > g.R) | (np.abs(x) > g.w_R / 2))
    return barrel | hopper | chamber
