# expect: contacts.particle_wall.rolling_friction
name: bad_missing
contacts:
  particle_wall: {restitution: 0.8, friction: 0.2}
