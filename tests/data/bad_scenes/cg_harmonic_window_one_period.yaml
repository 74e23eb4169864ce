# expect: cg.n_periods
name: bad_cg_one_period
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
cg:
  n_periods: 1
