# A miniature press for the test suite: every stage in seconds. Not physics to quote.
name: tiny
fidelity: test
description: >
  Test scene. A 2-pitch screw with a widened blade-casing clearance (4 mm) so that particles of r = 1.5 mm
  pass, a narrow chamber and small rolls, soft particles (Y = 1e6 Pa) and short phases.
seed: 7
device:
  kind: b050h
  screw: {length: 0.039, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0215, omega_rpm: 48.0, rotation: clockwise}
  chamber: {width: 0.045, taper_length: 0.005}
  rolls: {diameter: 0.06, width: 0.03, gap_dem: 0.005, gap_fem: 0.002, omega_rpm: 6.0}
  hopper: {z_start: 0.0, length: 0.02, width: 0.03, height: 0.03}
  planes: {z0: 0.02, z1: 0.039, z2: 0.045, z3: 0.057, z4: 0.069}
particles: {density: 1560.0, radius: 0.0015, polydispersity: 0.10, youngs_modulus: 1.0e6, poisson: 0.30}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
dem:
  dt: 5.0e-5
  output_interval: 0.01
  full_snapshot_interval: 0.1
  gathering_periods: 1
  loading: {mode: prefill, target_particles: 3000, max_time: 0.5}
  steady: {threshold: 0.25, window_periods: 0.5, max_transient_time: 1.0}
cg:
  grid: {size: 0.03, nx: 15, ny: 11}
  width_factor: 2.5
  n_periods: 1
fem:
  mesh: {size: 0.004, refinement: 0.5}
  steps_per_period: 8
  n_periods: 1.0
