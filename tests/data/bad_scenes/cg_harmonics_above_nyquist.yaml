# expect: cg.harmonics
name: bad_cg_nyquist
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
dem:
  output_interval: 0.25
cg:
  harmonics: 3
