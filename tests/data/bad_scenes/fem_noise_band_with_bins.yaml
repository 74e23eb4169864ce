# expect: fem.noise_band
name: bad_noise_band_bins
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
cg:
  phase_method: bins
fem:
  noise_band: true
