"""Types of kinopath's native module; `kinopath` re-exports all of it.

Coordinates are metres and radians in the frame the input came in: a pose is
`(x, y, theta)` of the vehicle's rear-axle centre, theta from the x axis.
An occupancy array is indexed `[row, column]` with row 0 at the map's origin
(its lowest y) and column 0 at its lowest x: `occupancy[iy, ix]` is the cell
whose lower-left corner is `origin + (ix, iy) * resolution`. That is the
ROS map's own layout flipped upside down from the image: flip an image with
`np.flipud` first. An occupancy array is `bool` or `uint8` (nonzero is
occupied), or `int8` as a ROS `nav_msgs/OccupancyGrid`'s data, whose rows are
already in this order: percent occupied, -1 unknown, judged as `map_server`
judges a pixel (occupied above 65 %, free below 19.6 %, unknown between), the
unknown cells blocked unless the planner's `unknown_space` is `"Free"`.
"""

import os
from collections.abc import Mapping, Sequence
from typing import Any, final

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "__version__",
    "PRESETS",
    "PATH_COLUMNS",
    "SMOOTHED_COLUMNS",
    "TRAJECTORY_COLUMNS",
    "DRIVE_COLUMNS",
    "InputError",
    "LoadError",
    "ScenarioError",
    "PlanningError",
    "NoPathError",
    "Vehicle",
    "Scenario",
    "Plan",
    "Drive",
    "Planner",
    "Field",
    "ReedsSheppPath",
    "load",
    "plan",
    "field",
    "reeds_shepp",
]

__version__: str

PRESETS: tuple[str, ...]
"""The vehicle presets: `gaz_a65r32` (the paper's 12 m bus), `tpcap` (the TPCAP car), `delivery_robot` (0.8 m × 0.5 m)."""

PATH_COLUMNS: tuple[str, ...]
"""Columns of `Plan.path`: `x`, `y`, `theta`, `reverse` (1.0 when reversing)."""
SMOOTHED_COLUMNS: tuple[str, ...]
"""Columns of `Plan.smoothed`: `x`, `y`, `theta`, `reverse`, `kappa` (1/m)."""
TRAJECTORY_COLUMNS: tuple[str, ...]
"""Columns of `Plan.trajectory`: `t` (s), `s` (m), `x`, `y`, `theta`, `kappa`, `v` (m/s, signed), `reverse`."""
DRIVE_COLUMNS: tuple[str, ...]
"""Columns of `Drive.states`: `t`, `x`, `y`, `theta`, `v`, `steer` (rad), `cross_track` (m)."""

class InputError(ValueError):
    """A bad value: the message is the Rust error's and names the field and value. (An
    argument of the wrong type, a string for a number, raises `TypeError` as usual.)"""

class LoadError(InputError):
    """A source that cannot be read or parsed (a missing file, a bad RON, CSV or YAML)."""

class ScenarioError(InputError):
    """A field with a bad value: a pose, a setting, a vehicle, an array's dtype or shape."""

class PlanningError(RuntimeError):
    """A stage failed on valid input (an internal fault, not the caller's)."""

class NoPathError(RuntimeError):
    """Raised by `Plan.raise_for_status` when the plan found no path."""

    plan: Plan

@final
class Vehicle:
    """A validated vehicle: a preset, or a custom specification in metres, radians and seconds."""

    def __new__(cls, preset: str | None = None, /, **fields: float) -> Vehicle:
        """`Vehicle("tpcap")` is a preset. With keyword arguments it is a custom vehicle
        (every field: `wheelbase_m`, `front_overhang_m`, `rear_overhang_m`, `width_m`,
        `max_steer_rad`, `max_steer_rate_radps`, `max_forward_speed_mps`,
        `max_reverse_speed_mps`, `max_accel_mps2`, `max_decel_mps2`, `max_lat_accel_mps2`),
        or, after a preset's name, that preset with the given fields replaced."""
    @property
    def name(self) -> str: ...
    @property
    def spec(self) -> dict[str, float]:
        """The fields of the specification, as a RON `Custom(...)` vehicle writes them."""
    @property
    def min_turning_radius_m(self) -> float: ...
    @property
    def length_m(self) -> float: ...
    @property
    def width_m(self) -> float: ...
    def footprint(self, pose: ArrayLike) -> NDArray[np.float64]:
        """The body's four corners (4 × 2) at `pose` (x, y, theta), anticlockwise from the rear right."""
    def footprints(self, poses: ArrayLike) -> NDArray[np.float64]:
        """The corners (N × 4 × 2) at each row of an N × ≥3 array of poses."""

@final
class Scenario:
    """A loaded and validated scenario: map, poses, vehicle and planner settings."""

    @property
    def name(self) -> str: ...
    @property
    def start(self) -> tuple[float, float, float]: ...
    @property
    def goal(self) -> tuple[float, float, float]: ...
    @property
    def vehicle(self) -> Vehicle: ...
    @property
    def occupancy(self) -> NDArray[np.bool_]:
        """The rasterised grid the planner plans on, after `margin_m` has grown its obstacles,
        `[iy, ix]`, row 0 at `origin`."""
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> tuple[float, float]:
        """Lower-left corner of cell (0, 0), in the input's frame."""
    @property
    def settings(self) -> dict[str, Any]:
        """The planner settings, as the RON `planner` section holds them."""
    def to_ron(self) -> str: ...

def load(
    source: str | os.PathLike[str],
    *,
    start: ArrayLike | None = None,
    goal: ArrayLike | None = None,
    vehicle: str | Vehicle | None = None,
    preset: str | None = None,
) -> Scenario:
    """Loads any source the CLI takes: a built-in (`parking`, `parking:BAY`, `random-100`,
    `random-100:SEED`), a `.ron` scenario, a TPCAP `.csv`, a ROS `.yaml` map (with `start`,
    `goal` and `vehicle`), a Moving AI `.map` or `.scen`. `start`, `goal`, `vehicle` and
    `preset` replace the scenario's, as the CLI's options do."""

def plan(scenario: Scenario | str | os.PathLike[str], **load_options: Any) -> Plan:
    """Plans a scenario once: field, search, smoothing, profile and drive. A path or name is
    loaded first with `load(scenario, **load_options)`."""

@final
class Field:
    """The obstacle distance map, the generalized Voronoi diagram and the Voronoi field
    of a grid, each an H × W array indexed `[iy, ix]`."""

    @property
    def obstacle_distance(self) -> NDArray[np.float32]:
        """`d_O`: from each cell centre to the nearest occupied cell centre, m (0 on
        occupied cells, inf without obstacles)."""
    @property
    def voronoi_distance(self) -> NDArray[np.float32]:
        """`d_V`: from each cell centre to the nearest GVD cell centre, m (inf without a GVD)."""
    @property
    def gvd(self) -> NDArray[np.bool_]:
        """The generalized Voronoi diagram's cells."""
    @property
    def values(self) -> NDArray[np.float32]:
        """`rho_V` in [0, 1]: 1 on obstacles, 0 beyond `d_o_max_m` of every obstacle."""
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> tuple[float, float]: ...
    @property
    def alpha_m(self) -> float: ...
    @property
    def d_o_max_m(self) -> float: ...
    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns)."""

def field(
    occupancy: ArrayLike,
    resolution: float,
    origin: Sequence[float] | None = None,
    *,
    alpha_m: float | None = None,
    d_o_max_m: float | None = None,
    unknown_space: str = "Blocked",
) -> Field:
    """The field of a bool, uint8 or int8 (ROS) occupancy array, row 0 at `origin` (default
    (0, 0)); unset parameters are a map alone's defaults, alpha 2 m and range 5 m;
    `unknown_space="Free"` plans an int8 array's unknown cells as free."""

@final
class Drive:
    """A simulated drive along the profiled path."""

    @property
    def states(self) -> NDArray[np.float64]:
        """N × 7, columns `DRIVE_COLUMNS`."""
    @property
    def metrics(self) -> dict[str, Any]:
        """The drive's metrics, as `plan.json` holds them (`reached_goal`, `goal_position_error_m`, ...)."""
    @property
    def reached_goal(self) -> bool: ...

@final
class Plan:
    """One planning query's result. A query that finds no path is a `Plan` too: its
    `status` says why (`no_path`, `time_limit`, `start_in_collision`, ...); call
    `raise_for_status()` to turn that into a `NoPathError`."""

    @property
    def status(self) -> str:
        """`found`, `drive_missed_goal`, or why no path was found."""
    @property
    def message(self) -> str: ...
    @property
    def found(self) -> bool:
        """Whether a path was found (the drive may still have missed the goal)."""
    @property
    def path(self) -> NDArray[np.float64]:
        """The search's path, N × 4 (`PATH_COLUMNS`); 0 × 4 when none was found."""
    @property
    def smoothed(self) -> NDArray[np.float64]:
        """The smoothed path, N × 5 (`SMOOTHED_COLUMNS`)."""
    @property
    def trajectory(self) -> NDArray[np.float64]:
        """The speed profile of the smoothed path, N × 8 (`TRAJECTORY_COLUMNS`)."""
    @property
    def drive(self) -> Drive | None:
        """The simulated drive along the smoothed path."""
    @property
    def polyline_drive(self) -> Drive | None:
        """The simulated drive along the raw polyline, for comparison."""
    @property
    def length_m(self) -> float | None: ...
    @property
    def cusps(self) -> list[int]:
        """Indices into `path` where the gear changes."""
    @property
    def timings(self) -> dict[str, float]:
        """Wall time of each stage and `total`, s."""
    @property
    def search(self) -> dict[str, Any]:
        """The search's statistics, as `plan.json` holds them."""
    @property
    def vehicle(self) -> Vehicle: ...
    def to_json(self) -> str:
        """The same document `kinopath plan` writes as `plan.json`."""
    def to_dict(self) -> dict[str, Any]:
        """`json.loads(self.to_json())`."""
    def raise_for_status(self) -> Plan:
        """Returns the plan when a path was found, else raises `NoPathError`."""

@final
class Planner:
    """A map with its Voronoi field built once, planned on many times."""

    def __new__(
        cls,
        occupancy: ArrayLike,
        resolution: float,
        origin: Sequence[float] | None = None,
        *,
        vehicle: str | Vehicle,
        settings: Mapping[str, Any] | None = None,
        name: str = "grid",
        **planner: Any,
    ) -> Planner:
        """`occupancy` is a 2-D bool, uint8 or int8 (ROS) array, `[iy, ix]` with row 0 at
        `origin` (default (0, 0)), read in place and never changed. `vehicle` is a
        preset's name or a `Vehicle`; a map has none of its own. `settings` and
        the keyword arguments are the RON `planner` section's keys (`margin_m`, `search`,
        `smoother`, ...); a keyword wins over the dict. `name` names the map in reports."""
    @staticmethod
    def from_scenario(scenario: Scenario) -> Planner: ...
    def plan(self, start: ArrayLike, goal: ArrayLike) -> Plan:
        """Plans from `start` to `goal` on the kept field. The GIL is released meanwhile,
        so threads plan in parallel."""
    def update(self, occupancy: ArrayLike) -> int:
        """Brings the field up to date after cells changed; returns how many did. The array
        is the map as the constructor takes it, before `margin_m` (a `Scenario.occupancy`
        is after it). Queries already running finish on the field they began with."""
    def field(self) -> Field: ...
    @property
    def vehicle(self) -> Vehicle: ...
    @property
    def resolution(self) -> float: ...
    @property
    def origin(self) -> tuple[float, float]: ...
    @property
    def shape(self) -> tuple[int, int]:
        """(rows, columns) of the map."""
    @property
    def settings(self) -> dict[str, Any]: ...
    @property
    def field_time_s(self) -> float:
        """Seconds the field took to build."""

@final
class ReedsSheppPath:
    """A shortest Reeds–Shepp path between two poses."""

    @property
    def word(self) -> str:
        """Such as `L+S+R-`: per segment its steer (L, S, R) and gear (+ forward, - reverse)."""
    @property
    def lengths(self) -> NDArray[np.float64]:
        """Each segment's length, m."""
    @property
    def length_m(self) -> float: ...
    @property
    def radius_m(self) -> float: ...
    @property
    def poses(self) -> NDArray[np.float64]:
        """Poses along the path, N × 4 (`x`, `y`, `theta`, `reverse`), from start to goal,
        every at most `step_m` (the one `reeds_shepp` was given)."""
    def sample(self, step_m: float) -> NDArray[np.float64]:
        """Poses every at most `step_m` metres, N × 4; a segment is cut into at most 2**18
        pieces, so a smaller step is widened to that."""

def reeds_shepp(start: ArrayLike, goal: ArrayLike, radius: float, step_m: float = 0.1) -> ReedsSheppPath:
    """The shortest Reeds–Shepp path for turning radius `radius` (m), sampled every `step_m`."""
