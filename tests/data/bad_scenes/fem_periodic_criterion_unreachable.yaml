# expect: fem.max_periods
name: bad_fem_periodic_unreachable
fem:
  n_periods: 1
  max_periods: 2
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
