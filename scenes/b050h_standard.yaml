# The "standard" preset of docs/accuracy-cost.md: the quick scene's device with the settings that study justifies
# (more gathering periods, a finer FEM mesh). Measured accuracy and cost: docs/accuracy-cost.md.
name: b050h_standard
fidelity: standard
description: >
  Standard preset: the quick scene (b050h_quick) with 7 screw periods of data (the thesis gathers 5) and a
  2.9 mm FEM mesh. Departures from the thesis, as in the quick scene: (1) a 3-pitch screw under a 3 cm hopper;
  (2) particles of r = 1.5 mm, not 0.9 mm, in a casing widened to R_C = 2.15 cm; (3) Young's modulus 1e6 Pa, not
  1e10 Pa (dt 4e-5 s); (4) a geometric pre-fill, not pouring; (5) a DEM gap of 12 mm, not 3.6 mm; (6) a
  one-period steady-state window; (7) an FEM gap of 6 mm, not 2 mm (at 2 mm the nip cannot pass this feed below
  full density); (8) the FEM inlet on the rolls at 35 deg, not at z1: the CG field is carried to it by plug
  transport, because a kinematic inlet at z1 compacts the feed zone into a plug. Screw and roll speeds are the
  thesis' (48 and 6 rpm).
seed: 12345
device:
  kind: b050h
  screw: {length: 0.0585, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0215, omega_rpm: 48.0, rotation: clockwise}
  chamber: {width: 0.06, taper_length: 0.015}
  rolls: {diameter: 0.10, width: 0.038, gap_dem: 0.012, gap_fem: 0.006, omega_rpm: 6.0}
  # gap_fem 6 mm: the mass balance ρ_in Q_CG / (gap w_R ω_R R) gives a ribbon density ≈ 0.6 (1.1 at 3.2 mm)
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
  steps_per_period: 96          # T_S/48 loses a quarter of the screw's signal at the gap (verify fem, signal case)
  velocity_extrapolation: true
  n_periods: 3.0
  max_periods: 12.0     # then on to the periodic state: two consecutive settled periods
