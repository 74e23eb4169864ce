"""Scene files: the pydantic schema, loading, validation and error reporting (ground floor).

A scene is one YAML file in SI units that configures every stage. ``load_scene(path)`` parses it with
``yaml.SafeLoader`` (a key given twice in one mapping is an error), validates it against :class:`Scene` (unknown
keys rejected with the nearest valid key suggested, booleans and non-finite numbers refused where a number is
expected, every field with unit and range, the sections without defaults required) and runs the cross-field checks:

- B050H: particles pass the blade–casing clearance c = R_C − R_B: 2 r_max < c (thesis 3.2.3); conveyor: larger
  particles are allowed (thesis 2.2), but one wedged in the clearance must stay under the overlap watch:
  2 r_max (1 − dem.max_overlap) < c;
- the CG grid satisfies thesis eq. 3.10: max(dx, dy) < Δ < w/2 − l/2 − r_max;
- the DEM roll gap exceeds the largest particle diameter and is below the roll diameter;
- the FEM gap need not be smaller than the DEM gap, but must be below the roll radius.

The checks that need a stage's own models (the DEM's time-step guard against the Rayleigh and Hertz times, the
press geometry, the FEM's settings and overfeed estimate, the CG settings) are each stage's ``preflight``, which
``rollcomp check`` runs as well.
Errors are collected into one :class:`SceneError` whose message names, for each problem, the key path, the value
given and what is allowed; the CLI prints it and exits with code 2.
"""
from __future__ import annotations

import math
from pathlib import Path
from difflib import get_close_matches
from typing import Annotated, Any, Literal, Union, get_args, get_origin

import yaml
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, ValidationError, model_validator

from .effects import by_stage

__all__ = ["Scene", "SceneError", "load_scene", "parse_scene", "scene_markdown", "resolved_yaml"]


class SceneError(ValueError):
    """A scene file is not valid; ``problems`` lists (key path, value, what is allowed)."""

    def __init__(self, source: str, problems: list[tuple[str, Any, str]]):
        self.source = source
        self.problems = problems
        lines = [f"{source}: {len(problems)} problem{'s' if len(problems) != 1 else ''} in the scene:"]
        for key, value, allowed in problems:
            shown = "(missing)" if value is _MISSING else repr(value)
            lines.append(f"  - {key}: got {shown}; {allowed}")
        super().__init__("\n".join(lines))


_MISSING = object()


def F(default=..., *, unit: str = "-", doc: str, **constraints):
    """A documented field: ``unit`` and ``doc`` go into the schema (and docs/scenes.md)."""
    return Field(default, description=doc, json_schema_extra={"unit": unit}, **constraints)


def _wants_number(annotation) -> bool:
    """True if a field of this annotation takes a number (int, float or a Literal of numbers), not a bool."""
    if annotation is bool:
        return False
    if annotation in (int, float):
        return True
    args = get_args(annotation)
    if get_origin(annotation) is Literal:
        return any(isinstance(a, (int, float)) and not isinstance(a, bool) for a in args)
    return any(_wants_number(a) for a in args)


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", validate_default=True, str_strip_whitespace=True, allow_inf_nan=False)


# --------------------------------------------------------------------------------------------- device geometry
class Screw(_Model):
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


class Chamber(_Model):
    width: float = F(0.06, unit="m", doc="Side w of the square compaction-region section from z1 (3.3.1).", gt=0, le=1)
    taper_length: float = F(0.015, unit="m",
                            doc="Axial length over which the chamber side walls narrow from w to the roll "
                                "width w_R (cheek plates) after z1; the thesis leaves the transition open "
                                "(docs/geometry.md).", ge=0, le=1)


class Rolls(_Model):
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


class Hopper(_Model):
    length: float = F(0.04, unit="m", doc="Axial length (along z) of the hopper opening above the screw back; "
                                           "not given in the thesis (chosen to keep the screw flooded).",
                      gt=0, le=1)
    width: float = F(0.035, unit="m", doc="Opening width along x; narrower than the casing diameter 2 R_C.", gt=0,
                     le=1)
    height: float = F(0.05, unit="m", doc="Height of the hopper above the casing axis.", gt=0, le=1)
    z_start: float = F(0.0, unit="m", doc="Axial position of the hopper's back wall.", ge=0, le=2)


class Planes(_Model):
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


class B050HDevice(_Model):
    kind: Literal["b050h"] = F("b050h", doc="The Komarek B050H press: hopper, screw, chamber, rolls (fig. 3.2).")
    screw: Screw = Field(default_factory=Screw)
    chamber: Chamber = Field(default_factory=Chamber)
    rolls: Rolls = Field(default_factory=Rolls)
    hopper: Hopper = Field(default_factory=Hopper)
    planes: Planes = Field(default_factory=Planes)


class ConveyorProcedure(_Model):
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


class ConveyorDevice(_Model):
    kind: Literal["conveyor"] = F("conveyor", doc="Chapter-2 periodic screw conveyor (no hopper, no rolls).")
    screw: Screw = Field(default_factory=lambda: Screw(pitch=0.03, length=0.15, omega_rpm=48.0))
    fill_level: float = F(0.5, unit="-", doc="Fill level ε = y/R_C of eq. 2.1 (particles above y = ε R_C are "
                                             "removed after settling); −1 empty, 1 full.", ge=-1, le=1)
    n_sections: int = F(5, doc="Axial sections one pitch apart for the mean volume throughput.", ge=1, le=100)
    procedure: ConveyorProcedure = Field(default_factory=ConveyorProcedure)


Device = Annotated[Union[B050HDevice, ConveyorDevice], Field(discriminator="kind")]


# --------------------------------------------------------------------------------------------- materials
class ParticleMaterial(_Model):
    density: float = F(1560.0, unit="kg/m^3", doc="Particle (true) density ρ_P (Table 3.2, MCC).", gt=0, le=30000)
    radius: float = F(0.0009, unit="m", doc="Mean particle radius r_P (Table 3.2).", gt=0, le=0.05)
    polydispersity: float = F(0.10, unit="-", doc="Radii uniform in r_P (1 ± polydispersity) (3.2.3).",
                              ge=0, lt=1)
    youngs_modulus: float = F(1.0e10, unit="Pa", doc="Young's modulus Y_P (Table 3.2).", ge=1e4, le=1e12)
    poisson: float = F(0.30, unit="-", doc="Poisson ratio ν_P (Table 3.2).", ge=0, lt=0.5)

    @property
    def r_min(self) -> float:
        return self.radius * (1 - self.polydispersity)

    @property
    def r_max(self) -> float:
        return self.radius * (1 + self.polydispersity)


class WallMaterial(_Model):
    youngs_modulus: float = F(1.8e11, unit="Pa", doc="Young's modulus Y_C of the conveyor parts (steel).",
                              ge=1e4, le=1e13)
    poisson: float = F(0.30, unit="-", doc="Poisson ratio ν_C.", ge=0, lt=0.5)


class PairLaw(_Model):
    restitution: float = F(unit="-", doc="Normal coefficient of restitution e (LIGGGHTS requires 0.05 < e ≤ 1).",
                           gt=0.05, le=1)
    friction: float = F(unit="-", doc="Coulomb sliding friction coefficient μ.", ge=0, le=10)
    rolling_friction: float = F(unit="-", doc="Rolling friction coefficient μ_r.", ge=0, le=10)


class Cohesion(_Model):
    """Parameters of the elasto-plastic adhesive law (effect ``cohesion: elastoplastic``), thesis eqs. 4.1–4.3."""
    k_p: float = F(1.0e3, unit="N/m", doc="Plastic (loading) stiffness k_p (eq. 4.1).", gt=0)
    k_e_max: float = F(5.0e3, unit="N/m", doc="Maximum elastic (unloading) stiffness k_e^max (eq. 4.3).", gt=0)
    k_c: float = F(5.0e2, unit="N/m", doc="Cohesive (adhesion) stiffness k_c (eq. 4.1).", ge=0)
    phi: float = F(0.05, unit="-", doc="Plasticity depth φ (eq. 4.2): δ*_max = k_e^max/(k_e^max − k_p) · φ · "
                                       "2 r_i r_j/(r_i + r_j).", gt=0, le=5)

    @model_validator(mode="after")
    def _stiff(self):
        if self.k_e_max < self.k_p:
            raise ValueError(f"k_e_max ({self.k_e_max}) must be >= k_p ({self.k_p})")
        return self


class Contacts(_Model):
    """Pair laws; the two Coulomb/restitution laws have no defaults (every scene states its powder)."""
    particle_particle: PairLaw
    particle_wall: PairLaw
    cohesion: Cohesion = Field(default_factory=Cohesion)
    cohesion_wall: Cohesion | None = Field(None, description="Elasto-plastic law of particle–wall contacts; "
                                                             "default the particle values with k_c = 0 (walls "
                                                             "not adhesive, as in the thesis' chapter 5).")


# --------------------------------------------------------------------------------------------- effects
class DemEffects(_Model):
    rolling_friction: Literal["cdt", "epsd2", "none"] = F("cdt", doc=by_stage("dem")["rolling_friction"].doc)
    cohesion: Literal["none", "elastoplastic"] = F("none", doc=by_stage("dem")["cohesion"].doc)
    walls: Literal["analytic", "mesh"] = F("analytic", doc=by_stage("dem")["walls"].doc)
    periodic: bool = F(False, doc=by_stage("dem")["periodic"].doc)
    insertion: bool = F(True, doc=by_stage("dem")["insertion"].doc)
    rolls: bool = F(True, doc=by_stage("dem")["rolls"].doc)


class FemEffects(_Model):
    roll_friction: Literal["coulomb", "none"] = F("coulomb", doc=by_stage("fem")["roll_friction"].doc)
    seal_friction: Literal["coulomb", "none"] = F("coulomb", doc=by_stage("fem")["seal_friction"].doc)
    inlet: Literal["cg", "uniform"] = F("cg", doc=by_stage("fem")["inlet"].doc)


class Effects(_Model):
    dem: DemEffects = Field(default_factory=DemEffects)
    fem: FemEffects = Field(default_factory=FemEffects)


# --------------------------------------------------------------------------------------------- stages
class Loading(_Model):
    mode: Literal["pour", "prefill"] = F("pour", doc="`pour`: insert particles in the hopper at a rate (the "
                                                     "thesis); `prefill`: place a loose lattice in the device "
                                                     "geometrically, then settle (cheaper).")
    insertion_rate: float = F(7500.0, unit="1/s", doc="Particles inserted per second in the hopper box.", gt=0,
                              le=1e7)
    screw_speed_fraction: float = F(0.25, unit="-", doc="Screw speed during loading as a fraction of ω_S.",
                                    ge=0, le=1)
    target_particles: int = F(80000, doc="Loading ends when this many particles are in the device (thesis "
                                         "~8e4).", ge=1, le=50_000_000)
    max_time: float = F(10.0, unit="s", doc="Upper bound of the loading phase.", gt=0, le=1e4)


class SteadyState(_Model):
    threshold: float = F(0.05, unit="-", doc="Steady when Σ(V̇(z;t)) (eq. 3.9) stays below this at every plane.",
                         gt=0, le=1)
    window_periods: float = F(2.0, unit="T_S", doc="Window (in screw periods) over which the criterion must hold.",
                              gt=0, le=100)
    max_transient_time: float = F(20.0, unit="s", doc="Time budget of the transient phase; if steady state is "
                                                      "not reached the run says so and writes what it has.",
                                  gt=0, le=1e4)


class DemSettings(_Model):
    dt: float = F(1.0e-6, unit="s", doc="Time step δt. The thesis' 5e-6 s exceeds the Rayleigh time of its "
                                         "particles; the DEM stage refuses a dt above its guard.", gt=0, le=1e-2)
    dt_override: bool = F(False, doc="Run with a dt above the guard anyway (not recommended).")
    output_interval: float = F(0.01, unit="s", doc="Δt between recorded snapshots of the CG planes (Table 3.2).",
                               gt=0, le=10)
    full_snapshot_interval: float = F(0.25, unit="s", doc="Interval of full-system snapshots in particles.h5.",
                                      gt=0, le=100)
    gathering_periods: int = F(5, unit="T_S", doc="Screw periods of data gathering after steady state (3.3).",
                               ge=1, le=1000)
    skin: float = F(0.4, unit="r_P", doc="Verlet-list skin as a fraction of the mean radius.", gt=0, le=5)
    threads: int = F(0, doc="Numba threads (0 = all available cores).", ge=0, le=1024)
    max_overlap: float = F(0.05, unit="r", doc="Stop the run if any overlap exceeds this fraction of the "
                                               "smaller radius.", gt=0, le=1)
    checkpoint_interval: float = F(0.5, unit="s", doc="Simulated time between checkpoints of the DEM stage (a "
                                                       "rerun resumes from the last one).", gt=0)
    engine: Literal["numba", "liggghts"] = F("numba", doc="DEM engine: the built-in Numba engine or LIGGGHTS.")
    loading: Loading = Field(default_factory=Loading)
    steady: SteadyState = Field(default_factory=SteadyState)


class Grid(_Model):
    size: float = F(0.05, unit="m", doc="Side l of the square CG region (3.3.1).", gt=0, le=1)
    nx: int = F(39, doc="Nodes N_X along x; dx = l/(N_X + 1) (3.3.1).", ge=2, le=2000)
    ny: int = F(25, doc="Nodes N_Y along y; dy = l/(N_Y + 1) (3.3.1).", ge=2, le=2000)
    center_x: float = F(0.0, unit="m", doc="Grid centre x.")
    center_y: float = F(0.0, unit="m", doc="Grid centre y.")

    @property
    def dx(self) -> float:
        return self.size / (self.nx + 1)

    @property
    def dy(self) -> float:
        return self.size / (self.ny + 1)


class CgSettings(_Model):
    plane_z: float | None = F(None, unit="m", doc="Plane of the inlet fields; default the device's z1.")
    grid: Grid = Field(default_factory=Grid)
    kernel: Literal["lucy", "gauss", "heaviside"] = F("lucy", doc="CG kernel: Lucy (eq. 3.7), Gaussian cut at "
                                                                  "3σ and renormalised, Heaviside.")
    mode: Literal["plane", "slab"] = F("plane", doc="Full 3-D kernel evaluated on the plane (the thesis), or a "
                                                    "2-D kernel times a top-hat slab in z.")
    width_factor: float = F(2.5, unit="r_P", doc="CG width Δ as a multiple of the mean radius (Δ = 2.5 r_P).",
                            gt=0, le=50)
    mask_threshold: float = F(0.05, unit="ρ_P", doc="Velocity is masked where the CG mass density is below this "
                                                    "fraction of the particle density.", ge=0, lt=1)
    n_periods: int = F(5, unit="T_S", doc="Screw periods N of the phase average (eq. 3.11).", ge=1, le=1000)
    phase_bins: int | None = F(None, doc="Phase snapshots per period; default round(T_S/Δt) as the data allow "
                                         "(125 for the thesis' Δt = 0.01 s; the thesis used T_S/Δt − 1 = 124).",
                               ge=1, le=100000)
    phase_rule: Literal["linear", "nearest"] = F("linear", doc="How an output time off the phase grid is "
                                                               "assigned: linear weights to the two neighbouring "
                                                               "phase bins, or the nearest bin.")
    phase_method: Literal["harmonic", "bins"] = F("harmonic", doc="Phase average: a least-squares fit of the "
                                                                   "mean and the first `harmonics` harmonics of "
                                                                   "the screw frequency to every snapshot "
                                                                   "(coarse_grain/harmonic.py), or eq. 3.11's "
                                                                   "phase bins.")
    harmonics: int = F(1, doc="Harmonics K of the screw frequency in the harmonic phase average; must stay below "
                              "the Nyquist limit T_S/(2 dem.output_interval). Each harmonic adds about as much "
                              "noise as the mean (docs/coarse-graining.md).", ge=1, le=50)
    trend: bool = F(False, doc="Fit a linear drift over the window with the harmonics (harmonic method).")
    significance: float = F(0.05, doc="Level α of the test of the first harmonic: 'resolved' where its p-value "
                                      "is below α (node maps: false-discovery rate α).", gt=0, lt=0.5)
    blocks_per_period: int = F(4, doc="Jackknife blocks per screw period for the harmonic fit's standard errors "
                                      "(each block must be much longer than the snapshots' correlation time).",
                               ge=2, le=100)
    noise_groups: int = F(4, doc="Parts G of the window left out in turn (delete-a-group jackknife) to make G "
                                 "replicate inlet fields; with fem.noise_band the FEM runs on each, for the "
                                 "band of its traces from the DEM sampling noise. 0: none.", ge=0, le=64)
    slab_thickness: float | None = F(None, unit="m", doc="Slab thickness in `slab` mode; default 2Δ.", gt=0,
                                     le=0.1)
    profile_slice: float = F(0.002, unit="m", doc="Axial slice width of the cylindrical profiles along z "
                                                  "(eq. 3.12, fig. 3.9).", gt=0, le=0.05)
    throughput_smooth: float | None = F(None, unit="s", doc="Smoothing window of V̇(z;t) before eq. 3.9; "
                                                            "default one screw period.", ge=0, le=100)
    t_start: float | None = F(None, unit="s", doc="Start of the CG time window; default the start of the DEM "
                                                  "data-gathering phase.", ge=0)


class MeshSettings(_Model):
    size: float = F(0.004, unit="m", doc="Characteristic element size of the nip mesh: n_z = ceil(length/size), "
                                         "n_x = ceil(w_R/size).", gt=0, le=0.1)
    refinement: float = F(0.5, unit="-", doc="Element size across the gap as a fraction of `size`: n_y = "
                                             "max(2, ceil(gap/(size·refinement))).", gt=0, le=1)
    cell: Literal["hexahedron", "tetrahedron"] = F("hexahedron", doc="Element shape of the nip mesh.")


class FemSettings(_Model):
    mesh: MeshSettings = Field(default_factory=MeshSettings)
    inlet_components: Literal["axial", "all"] = F(
        "axial", doc="Inlet velocity components prescribed from the inlet field: `axial` — u_z only, u_x and u_y "
                     "free (the thesis assigns the axial CG velocity to the inlet nodes, fig. 3.12); `all` — the "
                     "three components (the screw's swirl then drives powder against one chamber wall).")
    inlet_angle: float | None = F(35.0, unit="deg", doc="Roll angle θ_in of the FEM inlet plane, z_in = z4 − R sin "
                                                       "θ_in: the FEM starts on the rolls, upstream of the nip, and the "
                                                       "CG field of z1 is carried to it by plug transport "
                                                       "(docs/fem-flow.md, 'Inlet plane'); null: the inlet is the CG "
                                                       "plane z1 (the thesis' domain, whose long feed zone compacts to "
                                                       "a plug under a kinematic inlet).", gt=0, le=90)
    material: Literal["mcc_ph102"] = F("mcc_ph102", doc="DPC parameter table (fem/data, MCC Avicel PH-102).")
    inlet_density: float = F(0.30, unit="-", doc="Relative density at the inlet (tapped MCC 0.47/1.56 g/cm^3).",
                             gt=0, lt=1)
    inlet_density_source: Literal["scene", "cg"] = F(
        "scene", doc="Relative density of the FEM's feed: `scene` — `inlet_density` (the thesis' tapped density; the "
                     "FEM then takes in ρ_in/φ_DEM of the DEM's mass rate); `cg` — the CG field's flux-weighted "
                     "solid fraction at z1 (the DEM's mass rate; the ribbon gets denser: metrics.json `feed_needs` "
                     "gives the gap or roll speed for `ribbon_density_target`).")
    roll_friction: float = F(0.4, unit="-", doc="Coulomb μ between powder and rolls (3.2.4).", ge=0, le=2)
    seal_friction: float = F(0.4, unit="-", doc="Coulomb μ between powder and cheek plates (3.2.4).", ge=0, le=2)
    alpha: float = F(0.01, unit="-", doc="DPC transition-surface parameter α (eq. 3.5).", ge=0, le=0.2)
    strain_rate_reg: float = F(0.5, unit="1/s", doc="Regularising strain rate ε̇0 of the rigid-viscoplastic flow "
                                                    "stress. Values below ~3 % of the process rate ω_R R/δ_min "
                                                    "(0.47 1/s for the B050H) are raised to it, with a note in "
                                                    "metrics.json: the staggered scheme is not measured to converge "
                                                    "below.", gt=0, le=100)
    viscosity_rel: float = F(0.01, unit="-", doc="Perzyna-type viscous term c_v relative to the process rate "
                                                 "(continued downwards with ε̇0).", ge=0, le=10)
    friction_smoothing_rel: float = F(0.1, unit="-", doc="Regularising slip speed v0 of the Coulomb law relative to "
                                                         "the roll surface speed.", ge=1e-6, le=1)
    velocity_degree: Literal[1, 2] = F(1, doc="Polynomial degree of the velocity (Q1/P1 or Q2/P2). Q1 is the "
                                              "default: ~50x cheaper per period here, and Q2 showed an unexplained "
                                              "upper/lower roll asymmetry after ~1 s (docs/fem-flow.md).")
    outlet: Literal["ribbon_speed", "traction_free"] = F(
        "ribbon_speed", doc="Outlet at the minimum gap: the ribbon leaves at the roll surface speed (default), or "
                            "traction-free (the powder then dilates at the gap; see docs/fem-flow.md).")
    density_ceiling: float = F(0.999, unit="-", doc="Upper bound of the relative density. 0.999 lets the MCC "
                                                    "table's stiffening rows above 0.99 (Pb 368 -> 823 MPa) stop the "
                                                    "compaction; at 0.99 the bound cut the DPC where its cap centre is "
                                                    "~66 MPa, below the nip pressures (docs/fem-flow.md).",
                               gt=0.5, le=0.9999)
    ceiling_mode: Literal["conserve", "clip"] = F(
        "conserve", doc="What happens to density above `density_ceiling`: `conserve` — the mass moves to the "
                        "neighbouring nodes (fem/flow/ceiling.py; reported in metrics.json), `clip` — it is removed "
                        "(a mass sink, reported).")
    ribbon_density_target: float = F(0.6, unit="-", doc="Ribbon density that the default uniform inlet speed aims "
                                                        "at (mass balance).", ge=0.05, le=0.99)
    steps_per_period: int = F(24, doc="FEM time steps per screw period.", ge=1, le=10000)
    time_scheme: Literal["bdf2", "euler"] = F(
        "bdf2", doc="Time scheme of the density transport: `bdf2` — variable-step BDF2 (second order in time; with "
                    "`velocity_extrapolation` also in the coupling), `euler` — backward Euler (damps a T_S-periodic "
                    "signal ~0.45 per period at T_S/24; docs/fem-flow.md).")
    velocity_extrapolation: bool = F(False, doc="With `time_scheme: bdf2`, advect the density with the velocity "
                                               "extrapolated to the new time, u* = u_n + ω (u_n − u_{n−1}) (second "
                                               "order in the (ρ, u) coupling; without it the lagged u_n leaves the "
                                               "gap amplitude of a periodic inlet 27 % low at T_S/24). Unstable at "
                                               "T_S/24: use it with `steps_per_period` >= 48.")
    n_periods: float = F(4.0, unit="T_S", doc="Simulated screw periods (transient + periodic state); with "
                                              "`max_periods`, the least.", gt=0, le=1000)
    max_periods: float | None = F(None, unit="T_S", doc="March on past `n_periods` until the periodic state (two "
                                                        "consecutive periods meet `periodic_tolerance` and "
                                                        "`periodic_map_tolerance`), at most this many periods; "
                                                        "none: stop at `n_periods`. The run checkpoints every period "
                                                        "and a rerun with a larger value resumes.", gt=0, le=10000)
    periodic_tolerance: float = F(0.01, unit="-", doc="Periodic-state criterion of `max_periods`: the stored mass "
                                                      "changes by less than this fraction of the inflow in each of "
                                                      "two consecutive periods (also the storage message in "
                                                      "metrics.json).", gt=0, le=1)
    periodic_map_tolerance: float = F(0.01, unit="-", doc="Periodic-state criterion of `max_periods`, with "
                                                          "`periodic_tolerance`: the ribbon-density map over (x, "
                                                          "phase) changes by less than this (relative L2) from each "
                                                          "period to the next, twice in a row.", gt=0, le=1)
    trace_offset: float = F(0.005, unit="m", doc="Distance of the monitoring points A and B from the seals.", gt=0,
                            le=0.5)
    noise_band: bool = F(False, doc="Run the FEM again on each of the CG's `cg.noise_groups` jackknife inlet "
                                    "fields (costs that many FEM runs) for a 95 % band of the A and B traces, ρ_gap "
                                    "and the peak pressure from the DEM sampling noise (harmonic inlet only).")
    uniform_inlet_velocity: float | None = F(None, unit="m/s", doc="Inlet speed for `effects.fem.inlet: uniform`;"
                                                                   " default U = ρ_target·δ_min·w_R·ω_R R / "
                                                                   "(ρ_in·A_in) from the mass balance with "
                                                                   "`ribbon_density_target`.", gt=0)


# --------------------------------------------------------------------------------------------- scene
class Scene(_Model):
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


# --------------------------------------------------------------------------------------------- loading
def _loc(loc: tuple) -> str:
    out = []
    for part in loc:
        if isinstance(part, int):
            out.append(f"[{part}]")
        elif part in ("b050h", "conveyor"):  # discriminated-union tag in pydantic's location
            continue
        else:
            out.append(("." if out else "") + str(part))
    return "".join(out) or "(top level)"


def _allowed(err: dict) -> str:
    t, ctx = err["type"], err.get("ctx") or {}
    if t == "extra_forbidden":
        return "unknown key (not in the schema; see docs/scenes.md)" + _did_you_mean(err["loc"])
    if t == "missing":
        return "required key is missing"
    if t == "finite_number":
        return "must be a finite number (not .nan or .inf)"
    if t in ("greater_than", "greater_than_equal", "less_than", "less_than_equal"):
        op = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}[t]
        bound = next(iter(ctx.values()))
        return f"must be {op} {bound}"
    if t == "literal_error":
        return f"allowed: {ctx.get('expected')}"
    if t == "union_tag_invalid":
        return f"allowed kinds: {ctx.get('expected_tags')}"
    return err["msg"].replace("Value error, ", "")


def _submodel(annotation) -> type[BaseModel] | None:
    """The model class of a field annotation (``Model`` or ``Model | None``), or None."""
    for a in (annotation, *get_args(annotation)):
        if isinstance(a, type) and issubclass(a, BaseModel):
            return a
    return None


def _model_at(loc: tuple) -> type[BaseModel] | None:
    """The model whose fields are the keys at ``loc`` (a pydantic location, device tags included), or None."""
    model: Any = Scene
    for part in loc:
        if part in ("b050h", "conveyor"):
            model = B050HDevice if part == "b050h" else ConveyorDevice
            continue
        fields = getattr(model, "model_fields", None)
        if not fields or part not in fields:
            return None
        model = B050HDevice if (model is Scene and part == "device") else _submodel(fields[part].annotation)
    return model


def _all_keys(model=None, prefix: str = "") -> list[str]:
    """Every key path of the schema (the conveyor device's own keys under ``device.``)."""
    model = model or Scene
    out = []
    for name, fi in model.model_fields.items():
        key = prefix + name
        out.append(key)
        subs = (B050HDevice, ConveyorDevice) if (model is Scene and name == "device") else (_submodel(fi.annotation),)
        for sub in subs:
            if sub is not None:
                out += [k for k in _all_keys(sub, key + ".") if k not in out]
    return out


def _did_you_mean(loc: tuple) -> str:
    """'; did you mean ...?' for an unknown key: the nearest key of the same mapping (difflib), else the key paths
    elsewhere in the schema that end in the same name."""
    name = str(loc[-1])
    model = _model_at(loc[:-1])
    near = get_close_matches(name, list(model.model_fields), n=1, cutoff=0.6) if model is not None else []
    if near:
        where = _loc(loc[:-1])
        return f"; did you mean {(where + '.') if where != '(top level)' else ''}{near[0]}?"
    elsewhere = [k for k in _all_keys() if k.rsplit(".", 1)[-1] == name]
    return f"; did you mean {' or '.join(elsewhere[:3])}?" if elsewhere else ""


def _boolean_problems(data: Any, model: type[BaseModel], loc: tuple = ()) -> list[tuple[str, Any, str]]:
    """A YAML boolean (true/false) given where the schema takes a number (pydantic would read it as 1 or 0)."""
    out: list[tuple[str, Any, str]] = []
    if not isinstance(data, dict):
        return out
    for key, value in data.items():
        fi = model.model_fields.get(key) if isinstance(key, str) else None
        if fi is None:
            continue
        if model is Scene and key == "device":
            kind = value.get("kind", "b050h") if isinstance(value, dict) else None
            sub = {"b050h": B050HDevice, "conveyor": ConveyorDevice}.get(kind)
        else:
            sub = _submodel(fi.annotation)
        if sub is not None:
            out += _boolean_problems(value, sub, loc + (key,))
        elif isinstance(value, bool) and _wants_number(fi.annotation):
            unit = (fi.json_schema_extra or {}).get("unit", "")
            out.append((_loc(loc + (key,)), value, "a boolean (true/false) where a number is expected; give a "
                        "number" + (f" (unit: {unit})" if unit and unit != "-" else "")))
    return out


def _unit_of(loc: tuple) -> str:
    """Unit declared for the field at ``loc`` (walking the nested models), or ''."""
    fields = getattr(_model_at(tuple(loc[:-1])), "model_fields", None) if loc else None
    fi = fields.get(loc[-1]) if fields else None
    return (fi.json_schema_extra or {}).get("unit", "") if fi is not None else ""


def parse_scene(data: Any, source: str = "<scene>", text: str = "") -> Scene:
    """Validate an already-parsed mapping; raise :class:`SceneError` listing every problem.

    A ``device`` mapping without ``kind`` is the default device, ``b050h``."""
    if not isinstance(data, dict):
        raise SceneError(source, [("(top level)", type(data).__name__, "a scene file must be a YAML mapping")])
    if isinstance(data.get("device"), dict) and "kind" not in data["device"]:
        data = {**data, "device": {"kind": "b050h", **data["device"]}}
    booleans = _boolean_problems(data, Scene)
    try:
        scene = Scene.model_validate(data)
    except ValidationError as exc:
        problems = list(booleans)
        for err in exc.errors():
            if _loc(err["loc"]) in {key for key, _, _ in booleans}:
                continue    # the boolean read as 1 or 0 is out of range too: one message is enough
            unit = _unit_of(err["loc"])
            allowed = _allowed(err)
            if unit and unit != "-" and err["type"] not in ("extra_forbidden", "missing"):
                allowed += f" (unit: {unit})"
            value = _MISSING if err["type"] == "missing" else err.get("input")
            problems.append((_loc(err["loc"]), value, allowed))
        raise SceneError(source, problems) from None
    if booleans:
        raise SceneError(source, booleans)
    problems = scene.cross_field_problems()
    if problems:
        raise SceneError(source, problems)
    scene._source_text = text
    return scene


def _duplicate_keys(node, path: tuple = (), seen: set | None = None) -> list[tuple[str, Any, str]]:
    """Keys that appear more than once in one mapping of a composed YAML document (the last would win silently)."""
    seen = set() if seen is None else seen
    if id(node) in seen:
        return []
    seen.add(id(node))
    out: list[tuple[str, Any, str]] = []
    if isinstance(node, yaml.MappingNode):
        lines: dict[Any, list] = {}
        for k, v in node.value:
            if isinstance(k, yaml.ScalarNode) and k.tag != "tag:yaml.org,2002:merge":
                lines.setdefault(k.value, []).append((k.start_mark.line + 1, v))
        for name, hits in lines.items():
            if len(hits) > 1:
                values = [v.value if isinstance(v, yaml.ScalarNode) else "(mapping or list)" for _, v in hits]
                out.append((_loc(path + (name,)), values, "duplicate key (lines "
                             + ", ".join(str(n) for n, _ in hits) + "): each key may appear once in a mapping"))
        for k, v in node.value:
            out += _duplicate_keys(v, path + ((k.value if isinstance(k, yaml.ScalarNode) else "?"),), seen)
    elif isinstance(node, yaml.SequenceNode):
        for n, v in enumerate(node.value):
            out += _duplicate_keys(v, path + (n,), seen)
    return out


def _safe_load_unique(text: str, source: str) -> Any:
    """``yaml.safe_load`` (the same SafeLoader) that refuses a key given twice in one mapping."""
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        duplicates = _duplicate_keys(node)
        if duplicates:
            raise SceneError(source, duplicates)
        return loader.construct_document(node)
    finally:
        loader.dispose()


def load_scene(path) -> Scene:
    """Read a scene YAML file (``yaml.SafeLoader``; a key given twice in one mapping is an error) and validate it."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise SceneError(str(path), [("(file)", str(path), "file not found")]) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise SceneError(str(path), [("(file)", str(path), f"cannot read: {exc}")]) from None
    try:
        data = _safe_load_unique(text, str(path))
    except yaml.YAMLError as exc:
        raise SceneError(str(path), [("(yaml)", None, f"not valid YAML: {exc}")]) from None
    return parse_scene(data, str(path), text)


def resolved_yaml(scene: Scene) -> str:
    """The scene with all defaults filled in, as YAML."""
    return yaml.safe_dump(scene.model_dump(mode="json"), sort_keys=False, allow_unicode=True, width=100)


def scene_markdown() -> str:
    """Reference of every scene key (unit, default, allowed range, meaning) as Markdown (docs/scenes.md)."""
    rows = ["| key | unit | default | allowed | meaning |", "|---|---|---|---|---|"]

    def walk(model, prefix):
        for name, fi in model.model_fields.items():
            key = f"{prefix}{name}"
            ann = fi.annotation
            sub = None
            if isinstance(ann, type) and issubclass(ann, BaseModel):
                sub = ann
            if name == "device" and model is Scene:
                rows.append(f"| `device` | | `b050h` | kind: `b050h` or `conveyor` | {fi.description} |")
                walk(B050HDevice, "device.")
                walk(ConveyorDevice, "device[conveyor].")
                continue
            if sub is not None:
                walk(sub, key + ".")
                continue
            extra = fi.json_schema_extra or {}
            bounds = []
            for m in fi.metadata:
                for attr, op in (("gt", ">"), ("ge", "≥"), ("lt", "<"), ("le", "≤")):
                    v = getattr(m, attr, None)
                    if v is not None:
                        bounds.append(f"{op} {v}")
            if getattr(ann, "__origin__", None) is Literal or str(ann).startswith("typing.Literal"):
                bounds.append(" / ".join(f"`{a}`" for a in ann.__args__))
            default = "required" if fi.is_required() else (
                "(from factory)" if fi.default_factory is not None else f"`{fi.default}`")
            rows.append(f"| `{key}` | {extra.get('unit', '')} | {default} | {', '.join(bounds)} | "
                        f"{(fi.description or '').replace('|', '/')} |")

    walk(Scene, "")
    return "\n".join(rows) + "\n"
