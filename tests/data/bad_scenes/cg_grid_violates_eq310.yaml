# expect: cg.grid.size
name: bad_cg_grid
cg:
  grid: {size: 0.057, nx: 39, ny: 25}
