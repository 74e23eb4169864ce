# expect: cg.width_factor
name: bad_cg_coarse
cg:
  grid: {size: 0.05, nx: 9, ny: 9}
