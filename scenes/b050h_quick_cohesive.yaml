# A cohesive, MCC-like powder in a quick-sized B050H press: effect `cohesion: elastoplastic` (Luding's elasto-plastic
# adhesive normal force, thesis eqs. 4.1-4.3, Table 4.5; docs/cohesion.md). Not run end to end (docs/cohesion.md).
name: b050h_quick_cohesive
fidelity: quick
description: >
  The thesis' B050H press (chapter 3) with the cohesive MCC of chapter 4, made cheaper. It keeps the thesis'
  particles (r = 0.9 mm), casing (R_C = 1.95 cm) and gaps (DEM 3.6 mm, FEM 2 mm). Departures from the thesis:
  (1) a 3-pitch screw under a 3 cm hopper (monitoring planes at Table 3.3's offsets from the screw tip);
  (2) Young's modulus 1e7 Pa, not 1e10 Pa, and the calibrated contact stiffnesses in N/m of r = 0.3125 mm
      particles, so these spheres are ~3x softer in bulk (docs/cohesion.md);
  (3) a geometric pre-fill, not pouring;
  (4) 2 screw periods of data, not 5, and a one-period steady-state window;
  (5) a coarse FEM mesh (4 mm) at T_S/24;
  (6) the FEM inlet on the rolls at 35 deg (the default fem.inlet_angle), not at the CG plane z1.
seed: 12345
device:
  kind: b050h
  screw: {length: 0.0585, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0195, omega_rpm: 48.0, rotation: clockwise}
  chamber: {width: 0.06, taper_length: 0.015}
  rolls: {diameter: 0.10, width: 0.038, gap_dem: 0.0036, gap_fem: 0.002, omega_rpm: 6.0}
  hopper: {z_start: 0.0, length: 0.03, width: 0.035, height: 0.04}
  planes: {z0: 0.0285, z1: 0.0585, z2: 0.0735, z3: 0.096, z4: 0.1185}   # Table 3.3 offsets from the screw tip
particles: {density: 1560.0, radius: 0.0009, polydispersity: 0.10, youngs_modulus: 1.0e7, poisson: 0.30}   # softened
walls: {youngs_modulus: 1.8e11, poisson: 0.30}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
  # Table 4.5 (MCC, k_e^max = 5e3 N/m): k_p = 0.0492 k_e^max, k_c = 0.00957 k_e^max, φ = 0.137; not scaled with r
  cohesion: {k_p: 246.0, k_e_max: 5.0e3, k_c: 47.9, phi: 0.137}
effects:
  dem: {rolling_friction: cdt, cohesion: elastoplastic, walls: analytic, periodic: false, insertion: true, rolls: true}
  fem: {roll_friction: coulomb, seal_friction: coulomb, inlet: cg}
dem:
  dt: 5.0e-6     # t_c/12, t_c = π sqrt(m*/k_e^max) = 5.9e-5 s for r_min = 0.81 mm (the thesis: t_c/50)
  output_interval: 0.01
  full_snapshot_interval: 0.25
  gathering_periods: 2
  loading: {mode: prefill, insertion_rate: 7500.0, screw_speed_fraction: 0.25, target_particles: 40000,
            max_time: 2.0}
  steady: {threshold: 0.10, window_periods: 1.0, max_transient_time: 5.0}
cg:
  grid: {size: 0.05, nx: 39, ny: 25}
  width_factor: 2.5
  n_periods: 2
fem:
  mesh: {size: 0.004, refinement: 0.5}
  steps_per_period: 24
  n_periods: 3.0
  max_periods: 8.0      # then on to the periodic state: two consecutive settled periods
