"""Chapter-2 periodic screw conveyor: geometry and walls from the scene, fill-settle-cut, the screw run, and the
measurements of thesis section 2.2 (SI units throughout: m, s, rad/s, m^3/s).

Geometry (thesis 2.2, fig. 2.1): casing ρ = R_C, shaft ρ = R_S, helicoidal flight R_S..R_B of axial thickness δ
and pitch l, z along the axis in the flow direction, y up (gravity −y), periodic along z over L = n l (5 pitches in
the thesis). The walls are analytic (``dem.walls``); they extend one pitch beyond both ends of the periodic box so
that a particle near z0 or z0 + L meets the blade turn it would meet in the infinite conveyor (the flight is
periodic with l, and L is a multiple of l). The screw turns at ω_z = −ω for the clockwise sense seen from +z
(flow towards the viewer), with a right-handed flight (λ = l/2π > 0) so that the flanks push along +z; the screw
then lifts the particles on the x < 0 side, called *left* (h_L) as in the thesis (fig. 2.3a).

Procedure: a loose lattice fills the annulus, settles under gravity with the screw at rest (top-ups refill the
space freed by compaction), the particles whose centre lies above y = ε R_C are removed (eq. 2.1, ε = y/R_C), the
screw starts; after a transient the quantities below are sampled every ``snapshot_interval``.

Measurements (pure functions on particle arrays; the run only feeds them):

* mean volume throughput ⟨V̇⟩: signed volume of the particles whose centre crosses ``n_sections`` axial planes one
  pitch apart, per unit time, averaged over the planes and the gathering time (thesis 2.2). Positions are unwrapped
  across the periodic boundary (minimum image between samples), and plane j (with all its images z_j + kL) is
  crossed floor((z_u' − z_j)/L) − floor((z_u − z_j)/L) times between samples. Identity used in the tests: averaged
  over the planes of a periodic box, this equals Σ V_i Δz_i / (L Δt). Planes one pitch apart (the thesis' 5 in
  5 pitches) all see the same screw phase, so their mean converges only over whole screw periods (the thesis
  gathers 10 s = 8 turns at 48 rpm); the box flux (``throughput_flux``) does not depend on the phase.
* levels h_L, h_R: the box is cut into ``n_slices`` axial slices (75 of 2 mm = 2 r_P over 15 cm); in each slice the
  highest particle centre left (x < 0) and right (x > 0) of the axis is taken, its mean over the slices is
  averaged over ``level_window`` (0.5 s = 10 snapshots) and the window means are averaged; reported as y/R_C, the
  coordinate of ε (so a full conveyor gives h < 1, levels being counted at particle centres, fig. 2.6).
* mean velocities: v̄_z (axial) and v̄_r = ||(v_x, v_y)|| (the thesis' "radial" component, the speed in the cross
  section), particle means per snapshot, window-averaged like the levels, normalised by eq. 2.3:
  v_z^screw = ω l/2π, v_r^screw = ω (R_C + R_S)/2.
* efficiency η = ⟨V̇⟩ / ⟨V̇^max⟩ (eq. 2.4), ⟨V̇^max⟩ = S(ε) v_z^screw (eq. 2.5), S(ε) the part of the annulus
  R_S < ρ < R_C below y = ε R_C; η_φ = η / φ with the thesis' constant packing fraction φ = 0.63; also
  η_fill = ⟨V̇⟩ / (V_P/L · v_z^screw) with the particle volume V_P actually present (no packing assumption).

Modules: ``settings``, ``geometry`` (dimensions, walls, materials), ``formulas`` (eqs. 2.1-2.5), ``measurements``,
``filling`` (the lattice), ``run`` (settle, tile, one point), ``sweeps`` (points and checks), ``files``, ``stage``
(one point into its folder: ``rollcomp conveyor SCENE``, ``python -m dem.scenes.conveyor SCENE``).
"""
from __future__ import annotations

from .files import read_settled, write_json, write_settled
from .filling import lattice_fill
from .formulas import efficiency, epsilon_from_fill, fill_from_epsilon, occupied_area, screw_velocities
from .geometry import ConveyorGeometry, build_materials, build_walls, conveyor_geometry
from .measurements import (LevelMeter, ThroughputMeter, Unwrapper, WindowMean, plane_crossings, slice_levels,
                           velocity_means)
from .run import run_point, settle, tile_bed
from .settings import ConveyorError, ConveyorSettings
from .sweeps import (SWEEPS, THESIS_MU_PC, THESIS_OMEGAS, THESIS_SHAFTS, collapse_spread, sweep_args, sweep_checks,
                     sweep_points, throughput_minimum)

__all__ = ["ConveyorError", "ConveyorSettings", "ConveyorGeometry", "conveyor_geometry", "build_walls",
           "build_materials", "epsilon_from_fill", "fill_from_epsilon", "occupied_area", "screw_velocities",
           "Unwrapper", "plane_crossings", "ThroughputMeter", "slice_levels", "LevelMeter", "velocity_means",
           "WindowMean", "efficiency", "lattice_fill", "settle", "tile_bed", "run_point", "SWEEPS", "sweep_points",
           "sweep_args", "collapse_spread", "throughput_minimum", "sweep_checks",
           "write_json", "write_settled", "read_settled", "THESIS_SHAFTS", "THESIS_OMEGAS", "THESIS_MU_PC"]
