# expect: fem.roll_friction
name: bad_fem_mu
fem: {roll_friction: 1.8}   # the schema allows 2, the FEM 1.5
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
