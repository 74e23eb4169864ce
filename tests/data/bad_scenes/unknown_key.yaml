# expect: particles.colour
name: bad_unknown_key
particles: {radius: 0.0009, colour: blue}
