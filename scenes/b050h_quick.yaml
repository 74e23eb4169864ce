# The B050H press at a fidelity meant to run the DEM stage in about ten minutes on two cores: the default scene
# (`make demo`). Tuned by the B050H-scene engineer (dem/scenes); each cheaper choice is named in `description`.
# Measured (Numba engine, 1 thread on the shared 2-core machine at load ~10, 2026-12-12): 160 000 steps, 4083 -> 6341
# particles, ~7.5 min CPU (1234 s wall under that load); not steady by the 3 s transient budget: the screw delivers
# ~6.0e-6 m^3/s at z0 while the gap passes ~3.9e-6 m^3/s at z4 (= solid fraction x roll speed x gap x roll width),
# so the chamber is still filling; the gap limits the throughput. Largest overlaps 0.23 r (pair), 0.12 r (wall).
# At 24 rpm (T_S = 2.5 s, 253 750 steps): screw-limited and steady, mean throughput over 2 periods 3.15, 3.20, 3.11,
# 3.05, 3.02e-6 m^3/s at z0..z4 (continuity z0-z3 within 2.6 %); the detector needs window + T_S = 5 s > the 3 s
# transient budget there, so metrics.json says steady_reached: false.
name: b050h_quick
fidelity: quick
description: >
  Quick variant of b050h_paper. Cheaper choices, each with its reason: (1) a 3-pitch screw (5.85 cm instead of
  15 cm) under a 3 cm hopper, with the monitoring planes kept at Table 3.3's offsets from the screw tip, so fewer
  particles sit in the barrel; (2) particles of r = 1.5 mm instead of 0.9 mm, ~4.6 times fewer for the same volume,
  which needs the casing widened to R_C = 2.15 cm (blade-casing clearance 4 mm > 2 r_max = 3.3 mm; the thesis chose
  its r_P the same way, as the largest that passes its 2 mm clearance) and the DEM gap scaled with r_P as in
  Table 3.2 (4 r_P = 6 mm), which moves the roll axes to keep z2 - z1 = 1.5 cm; (3) Young's modulus 1e6 Pa instead
  of 1e10 Pa (softened particles, common DEM practice): dt = 4e-5 s passes the time-step guard (0.2 t_Rayleigh =
  5.8e-5 s and 0.1 t_Hertz = 4.6e-5 s at 1 m/s for r_min = 1.35 mm) instead of 1e-6 s; the price is overlaps above
  0.15 r where the flight's end face sweeps the bed at the back wall (max_overlap 0.3; measured maxima in
  metrics.json); (4) a geometric pre-fill and
  0.2 s of settling instead of pouring at 7500 1/s; (5) a steady-state window of one screw period, threshold 0.10,
  at most 3 s of transient, and 2 screw periods of data instead of 5; (6) a CG square of 4.5 cm so that eq. 3.10
  holds with Δ = 2.5 r_P = 3.75 mm; (7) a coarse FEM mesh.
seed: 12345
device:
  kind: b050h
  screw: {length: 0.0585, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0215, omega_rpm: 48.0, rotation: clockwise}
  chamber: {width: 0.06, taper_length: 0.015}
  rolls: {diameter: 0.10, width: 0.038, gap_dem: 0.006, gap_fem: 0.002, omega_rpm: 6.0}
  hopper: {z_start: 0.0, length: 0.03, width: 0.035, height: 0.045}
  planes: {z0: 0.0285, z1: 0.0585, z2: 0.0741, z3: 0.0963, z4: 0.1185}   # z2: rolls meet the chamber walls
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
  gathering_periods: 2
  loading: {mode: prefill, insertion_rate: 7500.0, screw_speed_fraction: 0.25, target_particles: 40000,
            max_time: 0.2}
  steady: {threshold: 0.10, window_periods: 1.0, max_transient_time: 3.0}
cg:
  grid: {size: 0.045, nx: 39, ny: 25}
  width_factor: 2.5
  n_periods: 2
fem:
  mesh: {size: 0.004, refinement: 0.5}
  steps_per_period: 24
  n_periods: 3.0
