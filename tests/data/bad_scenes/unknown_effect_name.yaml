# expect: effects.dem.magnetism
name: bad_effect_name
effects:
  dem: {magnetism: on}
