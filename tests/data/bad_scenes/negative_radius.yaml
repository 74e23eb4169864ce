# expect: particles.radius
name: bad_negative_radius
particles: {radius: -0.0009}
