# expect: contacts.cohesion.phi
name: bad_phi
effects:
  dem: {cohesion: elastoplastic}
dem: {dt: 1.0e-7}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
  cohesion: {phi: 3.0}
