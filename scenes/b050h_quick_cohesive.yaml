# A cohesive, MCC-like powder in the quick press: effect `cohesion: elastoplastic` (Luding's elasto-plastic
# adhesive normal force, thesis eqs. 4.1-4.3; docs/cohesion.md). It is not a copy of the final
# scenes/b050h_quick.yaml: it keeps the thesis' particles (r_P = 0.9 mm, so ~4.6x more of them), casing
# (R_C = 1.95 cm) and DEM gap (3.6 mm), Y = 1e7 Pa, and a time step set by the stiffest branch k_e^max (below).
# Not run to steady state here: expect hours on two cores, and whether 3.6 mm passes what the screw delivers
# is not measured (the non-cohesive quick press needed 8 r_P at 48 rpm, see b050h_quick.yaml).
name: b050h_quick_cohesive
fidelity: quick
description: >
  Cohesive (elasto-plastic adhesive, MCC-like) copy of b050h_quick, itself a quick variant of b050h_paper.
  Cheaper choices: (1) a 3-pitch screw (5.85 cm instead of 15 cm) and a short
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
  # Thesis Table 4.5 (MCC Avicel PH-102, calibrated with k_e^max = 5.0e3 N/m, Table 4.1):
  #   k_p = <k̂_p> k_e^max = 4.92e-2 x 5.0e3 = 246 N/m, k_c = <k̂_c> k_e^max = 9.57e-3 x 5.0e3 = 47.9 N/m,
  #   plasticity depth φ = 0.137. Used here in N/m as calibrated (for r = 0.3125 mm particles; this scene's
  #   r = 0.9 mm spheres are therefore ~3x softer in P(Δ/H0) than the calibrated bed - k ∝ r would keep it).
  cohesion: {k_p: 246.0, k_e_max: 5.0e3, k_c: 47.9, phi: 0.137}
effects:
  dem: {rolling_friction: cdt, cohesion: elastoplastic, walls: analytic, periodic: false, insertion: true, rolls: true}
  fem: {roll_friction: coulomb, seal_friction: coulomb, inlet: cg}
dem:
  # contact time of the k_e^max branch for the smallest sphere (r = 0.81 mm, m* = m/2 = 1.74e-6 kg):
  # t_c = π sqrt(m*/k_e^max) = 5.9e-5 s; dt = t_c/12 (the thesis used t_c/50 with its smaller particles)
  dt: 5.0e-6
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
