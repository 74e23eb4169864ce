# expect: fem.inlet_angle
name: bad_fem_inlet_angle
fem:
  inlet_angle: 2.0
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
