# expect: device.rolls.gap_dem
name: bad_gap_dem_wider_than_chamber
device:
  rolls: {gap_dem: 0.07}
contacts:
  particle_particle: {restitution: 0.83, friction: 0.53, rolling_friction: 0.25}
  particle_wall: {restitution: 0.80, friction: 0.20, rolling_friction: 0.10}
