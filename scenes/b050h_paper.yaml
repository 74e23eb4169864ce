# The Komarek B050H press with the thesis' values (Tables 3.1-3.3, sections 3.2-3.4), in SI units: the reference
# the other B050H scenes depart from. Not for CI: days of CPU (docs/accuracy-cost.md). Run its DEM on LIGGGHTS over
# MPI (rollcomp dem SCENE --engine liggghts --np N).
name: b050h_paper
fidelity: paper
description: >
  The thesis' values. Departures, each forced by the thesis itself or by the FEM:
  (1) casing radius 1.95 cm (text 3.2.3/3.3.1), not Table 3.1's 3.8 cm diameter, so that particles of
      r_max = 0.99 mm pass the 2 mm blade-casing gap;
  (2) time step 1e-6 s, not 5e-6 s, which exceeds the Rayleigh time (1.75e-6 s) of the smallest particle;
  (3) the FEM inlet on the rolls at 35 deg (fem.inlet_angle), not at z1: the CG field is carried to it by plug
      transport, because a kinematic inlet at z1 compacts the feed zone into a plug.
seed: 20180101
device:
  kind: b050h
  screw:
    length: 0.15            # l_s (Table 3.1)
    pitch: 0.0195           # l_P
    flight_thickness: 0.005 # t_sf
    blade_radius: 0.0175    # d_sf / 2
    shaft_radius: 0.0095    # d_ss / 2
    casing_radius: 0.0195   # R_C from the text; Table 3.1's d_c = 3.8 cm would not let r_max pass
    omega_rpm: 48.0         # ω_S (Table 3.2), T_S = 1.25 s
    rotation: clockwise     # seen with the flow coming towards the viewer (fig. 3.7)
  chamber:
    width: 0.06             # w (3.3.1)
    taper_length: 0.015     # chamber narrows from w to the roll width between z1 and z2 (our reading)
  rolls:
    diameter: 0.10          # d_R
    width: 0.038            # w_R, cheek plates at x = ±1.9 cm
    gap_dem: 0.0036         # δ (Table 3.2), widened on purpose in the DEM
    gap_fem: 0.002          # δ_min of the FEM and the experiment
    omega_rpm: 6.0          # ω_R
  hopper:
    z_start: 0.0
    length: 0.04
    width: 0.035
    height: 0.06
  planes: {z0: 0.12, z1: 0.15, z2: 0.165, z3: 0.1875, z4: 0.21}   # Table 3.3
particles:
  density: 1560.0           # ρ_P, MCC
  radius: 0.0009            # r_P
  polydispersity: 0.10      # uniform ±10 %
  youngs_modulus: 1.0e10    # Y_P
  poisson: 0.30
walls:
  youngs_modulus: 1.8e11    # Y_C, steel
  poisson: 0.30
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
effects:
  dem: {rolling_friction: cdt, cohesion: none, walls: analytic, periodic: false, insertion: true, rolls: true}
  fem: {roll_friction: coulomb, seal_friction: coulomb, inlet: cg}
dem:
  dt: 1.0e-6                # the thesis' 5e-6 s exceeds the Rayleigh time; the guard refuses it
  output_interval: 0.01     # Δt, every 2000 steps of the thesis
  full_snapshot_interval: 0.25
  gathering_periods: 5      # 6.25 s
  loading:
    mode: pour
    insertion_rate: 7500.0
    screw_speed_fraction: 0.25
    target_particles: 80000
    max_time: 10.0          # the thesis switched to the transient at t = 10 s
  steady:
    threshold: 0.05
    window_periods: 2.0
    max_transient_time: 20.0
cg:
  grid: {size: 0.05, nx: 39, ny: 25}   # dx = 0.125 cm, dy = 0.192 cm (3.3.1)
  kernel: lucy
  mode: plane
  width_factor: 2.5         # Δ = 2.5 r_P = 0.225 cm
  n_periods: 5
fem:
  mesh: {size: 0.002, refinement: 0.5}
  inlet_density: 0.30
  roll_friction: 0.4
  seal_friction: 0.4
  alpha: 0.01
  steps_per_period: 124     # one FEM step per CG phase snapshot, as the thesis' 124 time matrices
  velocity_extrapolation: true   # second order in the (ρ, u) coupling (stable from T_S/48)
  n_periods: 3.0
  max_periods: 12.0        # then on to the periodic state: two consecutive settled periods
  inlet_angle: 35.0        # the FEM starts on the rolls upstream of the nip; the z1 CG field is carried to it
  trace_offset: 0.005
