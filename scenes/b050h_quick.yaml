# The default scene (`make demo`): the thesis' B050H press at a fidelity that runs end to end in minutes on two
# cores. Accuracy and cost of each choice: docs/accuracy-cost.md; what it departs from: `description`.
name: b050h_quick
fidelity: quick
description: >
  The thesis' B050H press (chapter 3), made cheap. Departures from the thesis, each for speed unless said:
  (1) a 3-pitch screw under a 3 cm hopper (monitoring planes at Table 3.3's offsets from the screw tip);
  (2) particles of r = 1.5 mm, not 0.9 mm, in a casing widened to R_C = 2.15 cm so that they pass the flight;
  (3) Young's modulus 1e6 Pa, not 1e10 Pa (dt 4e-5 s instead of 1e-6 s);
  (4) a geometric pre-fill, not pouring;
  (5) a DEM gap of 12 mm, not 3.6 mm (the thesis also widens the DEM gap; this screw delivers more than 6 mm passes);
  (6) a one-period steady-state window; 6 screw periods of data (the thesis gathers 5);
  (7) a coarse FEM mesh (4 mm);
  (8) an FEM gap of 6 mm, not 2 mm: at 2 mm the nip cannot pass this feed below full density
      (the mass balance gives a ribbon density of ~1.8); at 6 mm it is ~0.6, a usual MCC ribbon;
  (9) the FEM inlet on the rolls at 35 deg, not at the CG plane z1: the CG field is carried to it by plug
      transport, because a kinematic inlet at z1 compacts the feed zone into a plug.
  The screw and roll speeds are the thesis' (48 and 6 rpm). The chamber is fed, not flooded: its top stays
  partly empty (fig. 3.3).
seed: 12345
device:
  kind: b050h
  screw: {length: 0.0585, pitch: 0.0195, flight_thickness: 0.005, blade_radius: 0.0175, shaft_radius: 0.0095,
          casing_radius: 0.0215, omega_rpm: 48.0, rotation: clockwise}
  chamber: {width: 0.06, taper_length: 0.015}   # the DEM chamber narrows to the roll width after z1
  # gap_dem 12 mm lets the DEM chamber drain at this screw's delivery; gap_fem 6 mm passes it at ρ ≈ 0.6
  rolls: {diameter: 0.10, width: 0.038, gap_dem: 0.012, gap_fem: 0.006, omega_rpm: 6.0}
  hopper: {z_start: 0.0, length: 0.03, width: 0.035, height: 0.045}
  planes: {z0: 0.0285, z1: 0.0585, z2: 0.0741, z3: 0.09545, z4: 0.11681}   # z2: rolls meet the chamber walls
particles: {density: 1560.0, radius: 0.0015, polydispersity: 0.10, youngs_modulus: 1.0e6, poisson: 0.30}   # softened
walls: {youngs_modulus: 1.8e11, poisson: 0.30}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
effects:
  dem: {rolling_friction: cdt, cohesion: none, walls: analytic, periodic: false, insertion: true, rolls: true}
  fem: {roll_friction: coulomb, seal_friction: coulomb, inlet: cg}
dem:
  dt: 4.0e-5
  max_overlap: 0.3       # the flight's end face sweeps the bed at the back wall: overlaps up to ~0.25 r
  output_interval: 0.01
  full_snapshot_interval: 0.25
  gathering_periods: 6   # the harmonic fit's noise falls as 1/sqrt(periods) (docs/accuracy-cost.md)
  loading: {mode: prefill, insertion_rate: 7500.0, screw_speed_fraction: 0.25, target_particles: 40000,
            max_time: 0.2}
  steady: {threshold: 0.10, window_periods: 1.0, max_transient_time: 5.0}   # one-period means scatter by ~5 %
cg:
  grid: {size: 0.045, nx: 39, ny: 25}
  width_factor: 2.5       # Δ = 2.5 r_P: eq. 3.10 holds on the 4.5 cm square
  n_periods: 6          # the whole gathering window
fem:
  mesh: {size: 0.004, refinement: 0.5}
  inlet_angle: 35.0     # FEM inlet on the rolls, upstream of the nip; the z1 CG field is carried to it (fem-flow.md)
  steps_per_period: 96          # T_S/48 loses a quarter of the screw's signal at the gap (verify fem, signal case)
  velocity_extrapolation: true
  n_periods: 3.0
  max_periods: 8.0      # then on to the periodic state: two consecutive settled periods (reached after ~5)
  noise_band: true      # 4 more FEM runs, from the main run's end, on the CG's jackknife inlets: the band of fig. 3.15
