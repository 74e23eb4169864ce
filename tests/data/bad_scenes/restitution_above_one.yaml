# expect: contacts.particle_particle.restitution
name: bad_restitution
contacts:
  particle_particle: {restitution: 1.5, friction: 0.53, rolling_friction: 0.25}
