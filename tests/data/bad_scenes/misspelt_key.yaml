# expect: dem.dtt
name: bad_misspelt
dem: {dtt: 1.0e-6}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
