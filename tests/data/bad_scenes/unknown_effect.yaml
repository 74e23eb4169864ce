# expect: effects.dem.rolling_friction
name: bad_effect
effects:
  dem: {rolling_friction: viscous}
