# A miniature press for the test suite: the whole DEM stage in about a minute on two cores. Not physics to quote.
# Tuned by the B050H-scene engineer (dem/scenes); every departure from b050h_paper is listed in `description`.
name: tiny
fidelity: test
description: >
  Test scene. Departures and why: (1) a 2-pitch screw (3.9 cm) under a 1.8 cm hopper, so the device holds
  about 2000 particles; (2) particles of r = 2 mm (the largest that pass the 5 mm blade-casing clearance of the
  widened casing R_C = 2.25 cm) so that few are needed; (3) soft particles (Y = 1e6 Pa) so that dt = 6.25e-5 s
  passes the time-step guard (0.2 t_Rayleigh = 7.9e-5 s for r_min = 1.8 mm); (4) a fast screw (192 rpm, T_S = 0.3125 s) so that
  a screw period costs 5000 steps, with the rolls at 40 rpm (roll surface speed / flight-tip speed 0.36 as in
  the thesis) and a DEM gap of 4 r_P (8 mm) as Table 3.2's 3.6 mm for r_P = 0.9 mm; (5) geometric pre-fill and a 0.1 s
  settling instead of pouring; (6) a short steady-state window (0.5 T_S) with a loose threshold (0.25) and two
  gathering periods (the least the harmonic phase average takes); (7) max_overlap 0.3: these soft particles, pushed by a kinematic screw at 192 rpm, reach
  pair overlaps of about 0.1-0.15 r (measured; see metrics.json max_overlap_pp_frac). The roll axes sit at z4 = 7.4 cm so that the rolls meet the 5 cm chamber at z2 = 4.5 cm,
  after the 0.5 cm narrowing to the roll width (docs/geometry.md).
seed: 7
device:
  kind: b050h
  screw: {length: 0.039, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0225, omega_rpm: 192.0, rotation: clockwise}
  chamber: {width: 0.05, taper_length: 0.005}
  rolls: {diameter: 0.06, width: 0.03, gap_dem: 0.008, gap_fem: 0.0045, omega_rpm: 40.0}
  hopper: {z_start: 0.0, length: 0.018, width: 0.032, height: 0.04}
  planes: {z0: 0.028, z1: 0.039, z2: 0.0455, z3: 0.0598, z4: 0.074}
particles: {density: 1560.0, radius: 0.002, polydispersity: 0.10, youngs_modulus: 1.0e6, poisson: 0.30}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
dem:
  dt: 6.25e-5
  threads: 1            # tests must not depend on a free second core (2 threads on a loaded machine: 50x slower)
  max_overlap: 0.3
  output_interval: 0.01
  full_snapshot_interval: 0.1
  gathering_periods: 2   # the harmonic phase average needs >= 2 screw periods
  loading: {mode: prefill, target_particles: 3000, max_time: 0.1}
  steady: {threshold: 0.25, window_periods: 0.5, max_transient_time: 1.0}
cg:
  grid: {size: 0.03, nx: 11, ny: 9}
  width_factor: 2.5
  n_periods: 2
fem:
  mesh: {size: 0.004, refinement: 0.5}
  steps_per_period: 24   # the staggered FEM step is unstable at T_S/12 (docs/fem-flow.md)
  n_periods: 3.0        # the nip needs ~2 periods to reach its periodic state (mass balance)
