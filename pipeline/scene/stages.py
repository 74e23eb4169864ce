"""The stage sections of a scene: the effect switches (``effects.dem``, ``effects.fem``, from the registry
pipeline/effects.py) and the settings of the DEM, the coarse graining (thesis eq. 3.9 to 3.11) and the FEM, in SI
units."""
from __future__ import annotations

from typing import Literal

from pydantic import Field

from ..effects import by_stage
from .base import F, Model

__all__ = ["DemEffects", "FemEffects", "Effects", "Loading", "SteadyState", "DemSettings", "Grid", "CgSettings",
           "MeshSettings", "FemSettings"]


class DemEffects(Model):
    rolling_friction: Literal["cdt", "epsd2", "none"] = F("cdt", doc=by_stage("dem")["rolling_friction"].doc)
    cohesion: Literal["none", "elastoplastic"] = F("none", doc=by_stage("dem")["cohesion"].doc)
    walls: Literal["analytic", "mesh"] = F("analytic", doc=by_stage("dem")["walls"].doc)
    periodic: bool = F(False, doc=by_stage("dem")["periodic"].doc)
    insertion: bool = F(True, doc=by_stage("dem")["insertion"].doc)
    rolls: bool = F(True, doc=by_stage("dem")["rolls"].doc)


class FemEffects(Model):
    roll_friction: Literal["coulomb", "none"] = F("coulomb", doc=by_stage("fem")["roll_friction"].doc)
    seal_friction: Literal["coulomb", "none"] = F("coulomb", doc=by_stage("fem")["seal_friction"].doc)
    inlet: Literal["cg", "uniform"] = F("cg", doc=by_stage("fem")["inlet"].doc)


class Effects(Model):
    dem: DemEffects = Field(default_factory=DemEffects)
    fem: FemEffects = Field(default_factory=FemEffects)


class Loading(Model):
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


class SteadyState(Model):
    threshold: float = F(0.05, unit="-", doc="Steady when Σ(V̇(z;t)) (eq. 3.9) stays below this at every plane.",
                         gt=0, le=1)
    window_periods: float = F(2.0, unit="T_S", doc="Window (in screw periods) over which the criterion must hold.",
                              gt=0, le=100)
    max_transient_time: float = F(20.0, unit="s", doc="Time budget of the transient phase; if steady state is "
                                                      "not reached the run says so and writes what it has.",
                                  gt=0, le=1e4)


class DemSettings(Model):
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


class Grid(Model):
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


class CgSettings(Model):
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


class MeshSettings(Model):
    size: float = F(0.004, unit="m", doc="Characteristic element size of the nip mesh: n_z = ceil(length/size), "
                                         "n_x = ceil(w_R/size).", gt=0, le=0.1)
    refinement: float = F(0.5, unit="-", doc="Element size across the gap as a fraction of `size`: n_y = "
                                             "max(2, ceil(gap/(size·refinement))).", gt=0, le=1)
    cell: Literal["hexahedron", "tetrahedron"] = F("hexahedron", doc="Element shape of the nip mesh.")


class FemSettings(Model):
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
