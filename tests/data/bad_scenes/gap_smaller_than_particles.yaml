# expect: device.rolls.gap_dem
name: bad_gap
device:
  kind: b050h
  rolls: {gap_dem: 0.0015}
