# expect: cg.width_factor
name: bad_cg_coarse
cg:
  grid: {size: 0.05, nx: 9, ny: 9}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
