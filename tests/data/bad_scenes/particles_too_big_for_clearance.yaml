# expect: particles.radius
name: bad_clearance
particles: {radius: 0.00095, polydispersity: 0.10}
