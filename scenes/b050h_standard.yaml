# The "standard" preset of docs/accuracy-cost.md: the quick scene's device with the settings the accuracy-cost study
# justifies (each number below is from that page; "extrapolated" where it says so):
#   DEM  Y = 1e6 Pa and dt = 4e-5 s as quick: from 1e6 to 1e8 Pa no DEM output moved beyond its noise floor on quick
#        (throughput within 0.6 %, measured) while 1e8 costs 4.2x the CPU; at 1e9 Pa (7x the CPU) the throughput is
#        2.5-3.3 % below the softer rungs (4-5x the floor, measured): a ~3 % softening bias, below the FEM mesh
#        error; the CPU goes into 7 gathering periods
#        instead: time-mean inlet-field noise <= 5 % (from 9 % at 2 periods, extrapolated with 1/sqrt(N)).
#   CG   as quick, N = all 7 periods.
#   FEM  h = 2.9 mm (6.7 % on the peak, 10.5 % on the ribbon map against 2 mm at 3 T_S, 4.2x the 4 mm CPU,
#        measured), 24 steps per T_S, at least 12 T_S and on to the periodic state (stored mass < 1 % of the inflow
#        per period), at most 48 T_S: at 4 mm the nip reaches it after 37 T_S (821 s CPU, measured; 12 T_S is 16 %
#        off it on the ribbon map); the run checkpoints every period, so a stopped run resumes.
#   Cost 1 868 s CPU on one core end to end (measured, edcb1b3: DEM 12.75 s simulated, FEM periodic after 25 T_S
#   with 3.6 % of the inflow clipped at the density ceiling; marching on to 43 T_S moves the ribbon map by 3 %).
name: b050h_standard
fidelity: standard
description: >
  Standard preset (docs/accuracy-cost.md): the quick scene with 7 gathering periods, a 2.9 mm FEM mesh and the
  FEM marched to its periodic state. Otherwise the quick scene's cheaper
  choices, each with its reason: (1) a 3-pitch screw (5.85 cm instead of
  15 cm) under a 3 cm hopper, with the monitoring planes kept at Table 3.3's offsets from the screw tip, so fewer
  particles sit in the barrel; (2) particles of r = 1.5 mm instead of 0.9 mm, ~4.6 times fewer for the same volume,
  which needs the casing widened to R_C = 2.15 cm (blade-casing clearance 4 mm > 2 r_max = 3.3 mm; the thesis chose
  its r_P the same way, as the largest that passes its 2 mm clearance); (3) a DEM gap of 12 mm (8 r_P; the
  thesis' 3.6 mm is 4 r_P): the thesis widens the DEM gap on purpose so that the particles flow out easily, yet
  not so far that the chamber empties (3.2.3); this screw (wider casing, larger particles) delivers ~6.4e-6 m^3/s
  at 48 rpm, which 4 r_P = 6 mm cannot pass (~3.9e-6 m^3/s: the chamber kept filling, no steady state), while
  12 mm keeps the capacity/delivery margin (~1.2) measured steady and screw-limited at 24 rpm with 6 mm; the
  roll axes move with it so that z2 - z1 = 1.56 cm stays (z4 = z2 + sqrt(R^2 - (R + gap/2 - w/2)^2), z3
  midway); (4) Young's modulus 1e6 Pa instead
  of 1e10 Pa (softened particles, common DEM practice; 1e7 and 1e8 Pa moved no output of the quick scene beyond
  its noise, docs/accuracy-cost.md): dt = 4e-5 s instead of ~1e-6 s; the price is overlaps up to ~0.25 r where the
  flight's end face sweeps the bed at the back wall (max_overlap 0.3); (5) a geometric pre-fill and 0.2 s of settling instead of pouring at 7500 1/s; (6) a
  steady-state window of one screw period and threshold 0.10 (the one-period means of this small system scatter
  by ~5 %), at most 5 s of transient (steady state came after 3.8 s), and 7 screw periods of data (the thesis gathers 5);
  (7) a CG square of 4.5 cm so that eq. 3.10 holds with Δ = 2.5 r_P = 3.75 mm; (8) a FEM mesh of 2.9 mm; (9) a FEM gap (gap_fem) of 6 mm instead of the thesis' 2 mm, see below. The screw
  and roll speeds are the thesis' (48 and 6 rpm). What it cannot reproduce: with the gap passing what the screw
  delivers, the chamber is fed, not flooded - the top of the chamber above the screw mouth stays partly empty
  (fig. 3.3), where the thesis' chamber is densely packed; the enclosed barrel between the hopper and z1 is
  2.85 cm long instead of ~11 cm, so the barrel plateau of fig. 3.9 is short; the phase-resolved inlet field stays noisy even with
  7 periods at this particle size (~30 %, extrapolated from 51-56 % at 2 periods); at the thesis' 2 mm gap the FEM nip could not pass
  this DEM feed (the CG volume flow at the inlet density 0.30) below full density (a ribbon density of ~1.8 by the
  FEM's ribbon_density_estimate); the FEM gap is therefore 6 mm, where the same feed leaves at ~0.61
  (fem.ribbon_density_target 0.60, a usual MCC ribbon density), so the FEM figures 3.13-3.15 are for a three times
  wider gap than the thesis';
  (10) the FEM inlet lies on the rolls at 35 deg (fem.inlet_angle), not at the CG plane z1: the CG field is
  carried to it by plug transport, because a kinematic inlet at z1 compacts the feed zone into a plug.
seed: 12345
device:
  kind: b050h
  screw: {length: 0.0585, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0215, omega_rpm: 48.0, rotation: clockwise}
  chamber: {width: 0.06, taper_length: 0.015}
  rolls: {diameter: 0.10, width: 0.038, gap_dem: 0.012, gap_fem: 0.006, omega_rpm: 6.0}
  # gap_fem 6 mm: the FEM nip needs rho_gap = rho_in Q_CG / (gap w_R omega_R R). With the mesh-independent inlet flux
  # of 33ac0ee (1.451e-5 m^3/s from the make-demo CG field of 2026-12-12 on every FEM mesh, 4 mm to 1 mm) that is
  # 1.14 at 3.2 mm (refused by the overfeed check) and 0.61 at 6 mm (measured: fem ribbon_density_estimate 0.608).
  # The earlier 3.2 mm came from the 4 mm mesh's nodal flux, which was 40 % low (docs/fem-flow.md).
  hopper: {z_start: 0.0, length: 0.03, width: 0.035, height: 0.045}
  planes: {z0: 0.0285, z1: 0.0585, z2: 0.0741, z3: 0.09545, z4: 0.11681}   # z2: rolls meet the chamber walls
particles: {density: 1560.0, radius: 0.0015, polydispersity: 0.10, youngs_modulus: 1.0e6, poisson: 0.30}
walls: {youngs_modulus: 1.8e11, poisson: 0.30}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
effects:
  dem: {rolling_friction: cdt, cohesion: none, walls: analytic, periodic: false, insertion: true, rolls: true}
  fem: {roll_friction: coulomb, seal_friction: coulomb, inlet: cg}
dem:
  dt: 4.0e-5
  max_overlap: 0.3
  output_interval: 0.01
  full_snapshot_interval: 0.25
  gathering_periods: 7
  loading: {mode: prefill, insertion_rate: 7500.0, screw_speed_fraction: 0.25, target_particles: 40000,
            max_time: 0.2}
  steady: {threshold: 0.10, window_periods: 1.0, max_transient_time: 5.0}
cg:
  grid: {size: 0.045, nx: 39, ny: 25}
  width_factor: 2.5
  n_periods: 7
fem:
  mesh: {size: 0.0029, refinement: 0.5}
  inlet_angle: 35.0     # FEM inlet on the rolls, upstream of the nip; the z1 CG field is carried to it (fem-flow.md)
  steps_per_period: 24
  n_periods: 3.0
  max_periods: 12.0     # then on to the periodic state: two consecutive settled periods
