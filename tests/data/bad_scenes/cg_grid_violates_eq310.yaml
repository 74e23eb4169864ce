# expect: cg.grid.size
name: bad_cg_grid
cg:
  grid: {size: 0.057, nx: 39, ny: 25}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
