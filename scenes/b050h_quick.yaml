# The B050H press at a fidelity that runs in minutes on two cores: the default scene (`make demo`).
# Same screw cross-section, chamber, rolls and materials as b050h_paper.yaml; each cheaper choice is named here.
name: b050h_quick
fidelity: quick
description: >
  Quick variant of b050h_paper. Cheaper choices: (1) a 3-pitch screw (5.85 cm instead of 15 cm) and a short
  hopper, so fewer particles are in the barrel, with the monitoring planes moved with the screw tip;
  (2) Young's modulus 1e7 Pa instead of 1e10 Pa (softened particles, common DEM practice) allowing a 20x larger
  time step - the accuracy cost of softening is measured in docs/accuracy-cost.md; (3) a geometric pre-fill of
  the device instead of pouring; (4) 2 screw periods of data instead of 5; (5) a coarse FEM mesh.
seed: 12345
device:
  kind: b050h
  screw: {length: 0.0585, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0195, omega_rpm: 48.0, rotation: clockwise}
  chamber: {width: 0.06, taper_length: 0.015}
  rolls: {diameter: 0.10, width: 0.038, gap_dem: 0.0036, gap_fem: 0.002, omega_rpm: 6.0}
  hopper: {z_start: 0.0, length: 0.03, width: 0.035, height: 0.04}
  planes: {z0: 0.0285, z1: 0.0585, z2: 0.0735, z3: 0.096, z4: 0.1185}   # Table 3.3 offsets from the screw tip
particles: {density: 1560.0, radius: 0.0009, polydispersity: 0.10, youngs_modulus: 1.0e7, poisson: 0.30}
walls: {youngs_modulus: 1.8e11, poisson: 0.30}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
effects:
  dem: {rolling_friction: cdt, cohesion: none, walls: analytic, periodic: false, insertion: true, rolls: true}
  fem: {roll_friction: coulomb, seal_friction: coulomb, inlet: cg}
dem:
  dt: 2.0e-5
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
