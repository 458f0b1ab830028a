# An origin at 1e308 m.
image: {fixtures}/ros/warehouse.pgm
resolution: 0.05
origin: [1e308, 1e308, 0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
