# expect: fem.density_ceiling
name: bad_fem_ceiling
fem: {inlet_density: 0.8, density_ceiling: 0.6}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
