# Thesis chapter 2: the periodic screw conveyor (5 pitches of 3 cm, R_S = 0.95 cm, R_B = 1.75 cm, R_C = 1.95 cm,
# blade 0.5 cm, r = 1 mm ± 10 %, Y = 5 MPa, ν = 0.45, μ_PP = 0.5, μ_PC = 0.25): the base point of the sweep over
# ε, ω, R_S and μ_PC (workflow/rules/conveyor.smk, run by dem.scenes.conveyor; docs/conveyor.md).
name: conveyor_ch2
fidelity: paper
description: >
  Chapter-2 periodic screw conveyor with the thesis' values (2.2). Values the thesis does not give, chosen here:
  (1) particle density 1100 kg/m^3 (the thesis likens the particles to rubber balls);
  (2) restitution 0.5 for both pairs (chapter 2 names a Hertzian spring-dashpot without e);
  (3) walls of the particles' material (Y = 5 MPa, ν = 0.45: the thesis gives one Y for the contact law);
  (4) no rolling friction (chapter 2 names none);
  (5) dt = 1.45e-5 s, below 0.2 t_Rayleigh of the smallest particle (the engine's guard).
  Particles of r = 1 mm ± 10 % as in the thesis, although the largest do not fit the 2 mm blade-casing
  clearance (docs/conveyor.md). The procedure times are the thesis' (10 s transient, 10 s of data); the sweep
  variants override them (dem.scenes.conveyor.SWEEPS).
seed: 2
device:
  kind: conveyor
  screw: {length: 0.15, pitch: 0.03, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0195, omega_rpm: 48.0, rotation: clockwise}
  fill_level: 0.0        # ε = 0: filled up to the axis (half full); the sweep sets its own levels
  n_sections: 5
  procedure: {settle_time: 0.5, settle_rounds: 4, lattice_gap: 0.02, transient_time: 10.0, gather_time: 10.0,
              snapshot_interval: 0.05, level_window: 0.5, packing_fraction: 0.63}
particles: {density: 1100.0, radius: 0.001, polydispersity: 0.10, youngs_modulus: 5.0e6, poisson: 0.45}
walls: {youngs_modulus: 5.0e6, poisson: 0.45}
contacts:
  particle_particle: {restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
  particle_wall: {restitution: 0.5, friction: 0.25, rolling_friction: 0.0}
effects:
  dem: {rolling_friction: none, cohesion: none, walls: analytic, periodic: true, insertion: false, rolls: false}
dem:
  dt: 1.45e-5
  skin: 0.4
  max_overlap: 0.1     # a particle wedged in the clearance overlaps each face by 0.09 r_max, below this watch
  output_interval: 0.05
  full_snapshot_interval: 0.5
