# A resolution of 1e300 m.
image: {fixtures}/ros/warehouse.pgm
resolution: 1e300
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
