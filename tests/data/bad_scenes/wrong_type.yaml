# expect: dem.dt
name: bad_type
dem: {dt: "small"}
