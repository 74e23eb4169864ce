# Thesis chapter 2: the periodic screw conveyor (5 pitches of 3 cm, R_S = 0.95 cm, R_B = 1.75 cm, R_C = 1.95 cm,
# blade 0.5 cm, r = 0.95 mm ± 5 % (thesis 1 mm ± 10 %, see description), Y = 5 MPa, ν = 0.45, μ_PP = 0.5, μ_PC = 0.25). Built and run by dem.scenes.conveyor;
# the sweep over ε, ω, R_S and μ_PC is workflow/rules/conveyor.smk (docs/conveyor.md).
name: conveyor_ch2
fidelity: paper
description: >
  Chapter-2 periodic screw conveyor. Values the thesis does not give, chosen here: particle density 1100 kg/m^3
  (rubber-like, the thesis says the particles roughly correspond to rubber balls); restitution 0.5 for both pairs
  (chapter 2 names a Hertzian spring-dashpot without e); walls of the same material as the particles
  (Y = 5 MPa, ν = 0.45, the thesis gives one Y for the contact law); no rolling friction (chapter 2 names none);
  dt = 1.5e-5 s = 0.2 t_Rayleigh of the smallest particle (the engine's guard). One departure from the thesis:
  particles r = 0.95 mm ± 5 % instead of 1 mm ± 10 %, because the scene schema requires the largest particle to
  pass the 2 mm blade-casing clearance (2 r_max < R_C - R_B) and the thesis' r_max = 1.1 mm does not (such a
  particle caught at the blade tip would also trip the overlap watch); the lead is asked to decide
  (docs/conveyor.md).
seed: 2
device:
  kind: conveyor
  screw: {length: 0.15, pitch: 0.03, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0195, omega_rpm: 48.0, rotation: clockwise}
  fill_level: 0.0
  n_sections: 5
particles: {density: 1100.0, radius: 0.00095, polydispersity: 0.05, youngs_modulus: 5.0e6, poisson: 0.45}
walls: {youngs_modulus: 5.0e6, poisson: 0.45}
contacts:
  particle_particle: {restitution: 0.5, friction: 0.5, rolling_friction: 0.0}
  particle_wall: {restitution: 0.5, friction: 0.25, rolling_friction: 0.0}
effects:
  dem: {rolling_friction: none, cohesion: none, walls: analytic, periodic: true, insertion: false, rolls: false}
dem:
  dt: 1.5e-5
  skin: 0.4
  max_overlap: 0.1
  output_interval: 0.05
  full_snapshot_interval: 0.5
