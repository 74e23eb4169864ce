"""FEM settings from a scene: :class:`FEMSettings` (SI units) and :func:`settings_from_scene`.

A settings name that is a key of the scene's fem section is that key; :data:`SCENE_KEYS` names the scene key of
every other.  A value the settings refuse raises :class:`FEMInputError` naming its scene key, in the scene's units.
The feed plane and the uniform feed's default speed (mass balance ρ_in U A_in = ρ_target δ_min w_R ω_R R) are here
too: ``preflight`` and the run need them before any mesh.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, fields

import numpy as np

from fem.flow.march import PERIODIC_MIN_PERIODS, PERIODIC_RUN
from fem.flow.settings import RANGES, SCENE_DEVICE, SCENE_FEM, FlowSettings
from meshes.nip_mesh import NipGeometry, NipMeshParams

__all__ = ["FEMSettings", "FEMInputError", "settings_from_scene", "inlet_plane", "feed_plane", "default_speed", "SCENE_KEYS", "RATE0_REL_MIN"]


class FEMInputError(ValueError):
    """A FEM stage input is out of range; ``problems`` lists one message per problem."""

    def __init__(self, *problems: str):
        self.problems = list(problems)
        super().__init__("; ".join(self.problems))


RATE0_REL_MIN = 3e-2     # smallest ε̇_0 / ε̇_ref the scene adaptor passes on (see docs/fem-flow.md)


#: names of FlowSettings, FEMSettings, NipGeometry and NipMeshParams that are not a key of the scene's fem section ->
#: the scene keys they are made from (every other name is the fem key of that name)
SCENE_KEYS = {
    "omega_roll": "device.rolls.omega_rpm", "dt": "fem.steps_per_period", "period": "device.screw.omega_rpm",
    "t_end": "fem.n_periods", "t_max": "fem.max_periods", "z_cg": "device.planes.z1", "d_roll": "device.rolls.diameter",
    "w_roll": "device.rolls.width", "gap": "device.rolls.gap_fem", "w_chamber": "device.chamber.width",
    "z_in": "device.planes.z1", "z_gap": "device.planes.z4", "n_z": "fem.mesh.size", "n_y": "fem.mesh.refinement",
    "n_x": "fem.mesh.size", "cell": "fem.mesh.cell",
}


_NAME = re.compile(r"\b(?:(FlowSettings|FEMSettings|NipGeometry|NipMeshParams)\.)?(\w+)\b")


def _scene_message(msg: str) -> str:
    """An internal settings message with each settings name replaced by its scene key (a bare name only if it has an
    underscore, so that words such as "gap" stay words)."""
    def sub(m):
        name = m.group(2)
        key = SCENE_KEYS.get(name) or (f"fem.{name}" if name in type(SCENE_FEM).model_fields else None)
        return key if key and (m.group(1) or "_" in m.group(2)) else m.group(0)
    msg = _NAME.sub(sub, msg)
    m = re.match(r"([\w.]+) = (.+?):? (must|allowed|at least)(.*)$", msg, re.S)
    return f"{m.group(1)}: got {m.group(2)}; {m.group(3)}{m.group(4)}" if m else msg


def _gap_angle_floor(scene) -> float:
    """The smallest inlet roll angle [rad] that leaves 4 element lengths fem.mesh.size between inlet and gap."""
    R = scene.device.rolls.diameter / 2
    return math.asin(min(4 * scene.fem.mesh.size / R, 1.0))


def _scene_problems(scene) -> list[str]:
    """The scene values the FEM settings refuse, in the scene's keys and units (ranges of fem/flow/settings.py and
    FEMSettings that are narrower than the scene schema's)."""

    dev, fs, eff = scene.device, scene.fem, scene.effects.fem
    out = []
    lo, hi = RANGES["omega_roll"][:2]
    if not lo <= dev.rolls.omega <= hi:
        out.append(f"device.rolls.omega_rpm: got {dev.rolls.omega_rpm!r}; the FEM needs turning rolls, allowed "
                   f"{lo * 60 / (2 * math.pi):.3g} ... {hi * 60 / (2 * math.pi):.4g} rpm")
    for key, on in (("roll_friction", eff.roll_friction), ("seal_friction", eff.seal_friction)):
        lo, hi = RANGES["roll_friction"][:2]
        if on == "coulomb" and not lo <= getattr(fs, key) <= hi:
            out.append(f"fem.{key}: got {getattr(fs, key)!r}; the FEM allows {lo} ... {hi} (Coulomb μ)")
    lo, hi = RANGES["inlet_density"][:2]
    floor = FlowSettings.density_floor
    if not max(lo, floor) < fs.inlet_density <= hi:
        out.append(f"fem.inlet_density: got {fs.inlet_density!r}; the FEM allows above {max(lo, floor)} (its lower "
                   f"density clip) up to {hi}")
    if not fs.density_ceiling > fs.inlet_density:
        out.append(f"fem.density_ceiling: got {fs.density_ceiling!r}; must exceed fem.inlet_density = "
                   f"{fs.inlet_density!r} (the powder enters at the inlet density and is only compacted)")
    period = dev.screw.period
    dt = period / fs.steps_per_period
    lo, hi = RANGES["dt"][:2]
    if not lo <= dt <= hi:
        out.append(f"fem.steps_per_period: got {fs.steps_per_period!r}; the FEM time step T_S/steps_per_period = "
                   f"{dt:.3g} s (T_S = {period:.4g} s from device.screw.omega_rpm) must lie in {lo} ... {hi} s")
    if not 1e-4 <= period <= 1e4:
        out.append(f"device.screw.omega_rpm: got {dev.screw.omega_rpm!r}; the screw period T_S = {period:.4g} s must "
                   f"lie in 1e-4 ... 1e4 s for the FEM")
    n_max = max(fs.n_periods, fs.max_periods or 0.0)
    if fs.max_periods is not None and n_max < PERIODIC_MIN_PERIODS:
        out.append(f"fem.max_periods: got {fs.max_periods!r}; the periodic criterion compares {PERIODIC_RUN} "
                   f"consecutive complete periods after the first, so it cannot be met in fewer than "
                   f"{PERIODIC_MIN_PERIODS} periods: allowed >= {PERIODIC_MIN_PERIODS} (or null: stop at "
                   f"fem.n_periods)")
    if fs.inlet_angle is not None and fs.inlet_angle * math.pi / 180 < _gap_angle_floor(scene):
        out.append(f"fem.inlet_angle: got {fs.inlet_angle!r}; the FEM domain needs at least 4 element rows "
                   f"between the inlet and the gap: allowed >= {math.degrees(_gap_angle_floor(scene)):.3g} deg on "
                   f"this mesh (fem.mesh.size = {fs.mesh.size})")
    if n_max * period > 1e5:
        key = "fem.max_periods" if fs.max_periods is not None and fs.max_periods > fs.n_periods else "fem.n_periods"
        out.append(f"{key}: got {n_max!r}; {n_max:g} screw periods of {period:.4g} s exceed the FEM's 1e5 s")
    if not 2 * fs.trace_offset < dev.rolls.width:
        out.append(f"fem.trace_offset: got {fs.trace_offset!r}; must be below half the roll width device.rolls.width/2 "
                   f"= {dev.rolls.width / 2:.4g} m")
    if not dev.rolls.gap_fem < dev.chamber.width:
        out.append(f"device.rolls.gap_fem: got {dev.rolls.gap_fem!r}; must be smaller than device.chamber.width = "
                   f"{dev.chamber.width!r}")
    if not dev.chamber.width / 2 < dev.rolls.gap_fem / 2 + dev.rolls.diameter / 2:
        out.append(f"device.chamber.width: got {dev.chamber.width!r}; the FEM's rolls (axes at gap_fem/2 + diameter/2 "
                   f"= {(dev.rolls.gap_fem + dev.rolls.diameter) / 2:.4g} m) must close the chamber: need width < "
                   f"device.rolls.gap_fem + device.rolls.diameter")
    return out


@dataclass(frozen=True)
class FEMSettings:
    """Everything the FEM stage needs (SI units); a field named like a key of the scene's fem section is that key."""
    geometry: NipGeometry = field(default_factory=NipGeometry)
    mesh: NipMeshParams = field(default_factory=NipMeshParams)
    flow: FlowSettings = field(default_factory=FlowSettings)
    period: float = SCENE_DEVICE.screw.period        # s, screw period T_S (for the phase of a periodic inlet)
    t_end: float = SCENE_FEM.n_periods * SCENE_DEVICE.screw.period   # s, simulated time (the least, with t_max)
    t_max: float | None = None           # s, march past t_end until the periodic state (storage criterion), up to this
    periodic_tolerance: float = SCENE_FEM.periodic_tolerance
    record_from: float = 0.0             # s, first recorded time
    n_x_out: int = 21                    # output grid across the width
    n_angle_out: int = 25                # output grid over the roll angle
    uniform_inlet_velocity: float | None = SCENE_FEM.uniform_inlet_velocity   # m/s (None: from ribbon_density_target)
    ribbon_density_target: float = SCENE_FEM.ribbon_density_target
    trace_offset: float = SCENE_FEM.trace_offset   # m, A and B from the seals
    fields_every: int = 6                # write the field files every n steps (0: only the last)
    alpha: float = SCENE_FEM.alpha       # DPC transition parameter α (eq. 3.4, 3.5)
    z_cg: float | None = None            # m, the CG plane the feed is given on (None: the inlet plane itself)
    periodic_map_tolerance: float = SCENE_FEM.periodic_map_tolerance
    notes: tuple = ()                    # adaptor notes (e.g. a raised regularisation), copied to metrics.json

    def __post_init__(self):
        for name, lo, hi in (("period", 1e-4, 1e4), ("t_end", 1e-6, 1e5), ("ribbon_density_target", 0.05, 0.99),
                             ("trace_offset", 0.0, 1.0), ("periodic_tolerance", 1e-9, 1.0),
                             ("periodic_map_tolerance", 1e-9, 1.0)):
            v = getattr(self, name)
            if not (np.isfinite(v) and lo <= v <= hi):
                raise FEMInputError(f"FEMSettings.{name} = {v!r}: allowed {lo} ... {hi}")
        if self.t_max is not None and not (np.isfinite(self.t_max) and self.t_end <= self.t_max <= 1e5):
            raise FEMInputError(f"FEMSettings.t_max = {self.t_max!r}: allowed t_end ({self.t_end}) ... 1e5 s")
        if self.z_cg is not None and not (np.isfinite(self.z_cg) and self.z_cg <= self.geometry.z_in + 1e-12):
            raise FEMInputError(f"FEMSettings.z_cg = {self.z_cg!r}: the CG plane must lie upstream of the inlet "
                                f"z_in = {self.geometry.z_in}")
        if not 2 * self.trace_offset < self.geometry.w_roll:
            raise FEMInputError(f"FEMSettings.trace_offset = {self.trace_offset} m must be below half the roll width "
                                f"{self.geometry.w_roll / 2} m")
        for name in ("n_x_out", "n_angle_out"):
            if int(getattr(self, name)) < 2:
                raise FEMInputError(f"FEMSettings.{name} = {getattr(self, name)!r}: at least 2")


def settings_from_scene(scene) -> FEMSettings:
    """Map a B050H scene onto FEMSettings (see docs/fem-flow.md for the keys and units); a value the settings refuse
    raises :class:`FEMInputError` naming its scene key."""
    dev = scene.device
    if getattr(dev, "kind", None) != "b050h":
        raise FEMInputError(f"device.kind: got {getattr(dev, 'kind', None)!r}; the FEM stage needs the 'b050h' device "
                            "(rolls)")
    problems = _scene_problems(scene)
    if problems:
        raise FEMInputError(*problems)
    try:
        return _settings_from_scene(scene)
    except ValueError as exc:   # a range of the settings records not mirrored in _scene_problems
        raise FEMInputError(_scene_message(str(exc))) from None


#: the FlowSettings fields that are keys of the scene's fem section, copied by name
_FLOW_KEYS = tuple(f.name for f in fields(FlowSettings) if f.name in type(SCENE_FEM).model_fields)


def _settings_from_scene(scene) -> FEMSettings:
    dev = scene.device
    r, pl, fs = dev.rolls, dev.planes, scene.fem
    geo = NipGeometry(d_roll=r.diameter, w_roll=r.width, gap=r.gap_fem, w_chamber=dev.chamber.width,
                      z_in=inlet_plane(scene), z_gap=pl.z4)
    h = fs.mesh.size
    h_gap = fs.mesh.size * fs.mesh.refinement
    mp = NipMeshParams(n_z=max(4, math.ceil((geo.z_gap - geo.z_in) / h)), n_y=max(2, math.ceil(geo.gap / h_gap)),
                       n_x=max(2, math.ceil(geo.w_roll / h)), cell=fs.mesh.cell)
    period = dev.screw.period
    eff = scene.effects.fem
    rate_ref = r.omega * r.diameter / 2 / r.gap_fem
    eps0 = min(max(fs.strain_rate_reg, RATE0_REL_MIN * rate_ref), rate_ref)
    notes = ()
    if eps0 != fs.strain_rate_reg:
        notes = (f"fem.strain_rate_reg = {fs.strain_rate_reg} 1/s raised to {eps0:.4g} 1/s "
                 f"({eps0 / rate_ref:.3g} x the process rate {rate_ref:.4g} 1/s): the staggered Newton scheme is only "
                 f"measured to converge down to {RATE0_REL_MIN} x the process rate",)
    flow = FlowSettings(**{k: getattr(fs, k) for k in _FLOW_KEYS} | dict(
        omega_roll=r.omega, dt=period / fs.steps_per_period, strain_rate_reg=eps0,
        roll_friction=fs.roll_friction if eff.roll_friction == "coulomb" else 0.0,
        seal_friction=fs.seal_friction if eff.seal_friction == "coulomb" else 0.0))
    t_max = None if fs.max_periods is None else max(fs.max_periods, fs.n_periods) * period
    return FEMSettings(geometry=geo, mesh=mp, flow=flow, period=period, t_end=fs.n_periods * period, t_max=t_max,
                       periodic_tolerance=fs.periodic_tolerance, uniform_inlet_velocity=fs.uniform_inlet_velocity,
                       trace_offset=fs.trace_offset, alpha=fs.alpha, ribbon_density_target=fs.ribbon_density_target,
                       z_cg=pl.z1, periodic_map_tolerance=fs.periodic_map_tolerance, notes=notes)


def inlet_plane(scene) -> float:
    """z of the FEM inlet plane [m]: the roll angle ``fem.inlet_angle`` θ_in, z_in = z4 − R sin θ_in, or the CG
    plane z1 where that lies downstream of it (or where the key is null: the thesis' domain)."""
    dev, fs = scene.device, scene.fem
    z1 = dev.planes.z1
    if fs.inlet_angle is None:
        return z1
    R = dev.rolls.diameter / 2
    return max(z1, dev.planes.z4 - R * math.sin(math.radians(fs.inlet_angle)))


def feed_plane(st: FEMSettings) -> float:
    """z of the plane the feed is given on [m]: the CG plane, or the inlet plane where none is set."""
    return st.geometry.z_in if st.z_cg is None else st.z_cg


def default_speed(st: FEMSettings) -> float:
    """The uniform feed's speed on the feed plane for the target ribbon density (mass balance)."""
    g = st.geometry
    a_in = float(g.area(feed_plane(st)))
    v_roll = st.flow.omega_roll * g.radius
    return st.ribbon_density_target * g.gap * g.w_roll * v_roll / (st.flow.inlet_density * a_in)
