# expect: contacts.particle_wall
name: bad_no_wall_law
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
