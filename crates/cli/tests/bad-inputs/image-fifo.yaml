# The image is a FIFO (the test makes it), which would block a read.
image: fifo.pgm
resolution: 0.05
origin: [0.0, 0.0, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
