# expect: fem.uniform_inlet_velocity
name: bad_fem_overfeed
effects:
  fem: {inlet: uniform}
fem: {uniform_inlet_velocity: 0.05}   # needs a ribbon density far above the ceiling
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
