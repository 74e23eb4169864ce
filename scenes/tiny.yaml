# A miniature B050H press for the test suite: every stage end to end in the time a test may take.
# Its numbers check the pipeline, not the physics: do not quote them. Departures from b050h_paper: `description`.
name: tiny
fidelity: test
description: >
  Test scene: the thesis' B050H press shrunk until the whole workflow runs in the test suite. Departures from
  the thesis: (1) a 2-pitch screw under a 1.8 cm hopper, in a 5 cm chamber with 6 cm rolls of 3 cm width;
  (2) particles of r = 2 mm, not 0.9 mm, in a casing widened to R_C = 2.25 cm so that they pass the flight;
  (3) Young's modulus 1e6 Pa, not 1e10 Pa (dt 6.25e-5 s instead of 1e-6 s);
  (4) the screw at 192 rpm, not 48, and the rolls at 40 rpm, not 6 (the thesis' ratio of roll surface speed to
      flight-tip speed, 0.36);
  (5) a DEM gap of 8 mm (4 r_P, as Table 3.2's 3.6 mm is 4 r_P) and an FEM gap of 4.5 mm, not 2 mm;
  (6) a geometric pre-fill and 0.1 s of settling, not pouring;
  (7) a loose steady-state test over half a period, and 2 periods of data, not 5;
  (8) a coarse FEM mesh (4 mm) at T_S/24 for 3 periods;
  (9) the FEM inlet on the rolls at 35 deg (the default fem.inlet_angle), not at the CG plane z1.
seed: 7
device:
  kind: b050h
  screw: {length: 0.039, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0225, omega_rpm: 192.0, rotation: clockwise}   # fast: T_S = 0.3125 s is 5000 DEM steps
  chamber: {width: 0.05, taper_length: 0.005}
  # gap_fem 4.5 mm: a 2 mm gap cannot pass the DEM's feed below full density (mass balance)
  rolls: {diameter: 0.06, width: 0.03, gap_dem: 0.008, gap_fem: 0.0045, omega_rpm: 40.0}
  hopper: {z_start: 0.0, length: 0.018, width: 0.032, height: 0.04}
  planes: {z0: 0.028, z1: 0.039, z2: 0.0455, z3: 0.0598, z4: 0.074}   # z4: rolls meet the chamber at z2 (geometry.md)
particles: {density: 1560.0, radius: 0.002, polydispersity: 0.10, youngs_modulus: 1.0e6, poisson: 0.30}   # softened
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
dem:
  dt: 6.25e-5           # below the guard 0.2 t_Rayleigh = 7.9e-5 s of r_min = 1.8 mm at Y = 1e6 Pa
  threads: 1            # tests must not depend on a free second core
  max_overlap: 0.3      # soft particles pressed by a kinematic screw at 192 rpm overlap more than the default 0.05
  output_interval: 0.01
  full_snapshot_interval: 0.1
  gathering_periods: 2   # the harmonic phase average needs >= 2 screw periods
  loading: {mode: prefill, target_particles: 3000, max_time: 0.1}   # max_time: the settling after the pre-fill
  steady: {threshold: 0.25, window_periods: 0.5, max_transient_time: 1.0}   # loose and short, for the test budget
cg:
  grid: {size: 0.03, nx: 11, ny: 9}   # the roll width; eq. 3.10 holds for Δ = 5 mm
  width_factor: 2.5
  n_periods: 2          # the whole gathering window
fem:
  mesh: {size: 0.004, refinement: 0.5}
  steps_per_period: 24   # the staggered FEM step is unstable at T_S/12 (docs/fem-flow.md)
  n_periods: 3.0        # the nip needs ~2 periods to reach its periodic state (mass balance)
