"""kinopath: Hybrid A* with a Voronoi field for car-like vehicles.

Plan, smooth, profile and drive on your own occupancy arrays or on any
scenario the `kinopath` command line reads. Poses are `(x, y, theta)` of the
rear-axle centre in metres and radians, in the frame the input came in. An
occupancy array is indexed `[row, column]` with row 0 at the map's origin
(its lowest y): flip an image's rows (`np.flipud`) first.

    import kinopath
    plan = kinopath.plan("parking")
    plan.path          # N x 4: x, y, theta, reverse
    plan.to_json()     # the command line's plan.json
"""

from ._kinopath import *  # noqa: F403 (the native module's names, listed in its __all__)
