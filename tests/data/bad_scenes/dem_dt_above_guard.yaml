# expect: dem.dt
name: bad_dt_above_guard
dem: {dt: 1.0e-5}   # the default particles (Y = 1e10 Pa, r_min = 0.81 mm) need dt < 1.05e-6 s
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
