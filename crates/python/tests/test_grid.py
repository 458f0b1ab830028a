"""Planning on a NumPy occupancy grid: layout, frame, dtypes, updates and settings."""

from __future__ import annotations

import math

import numpy as np
import pytest

import kinopath

RES = 0.05
ROWS, COLS = 240, 300  # 12 m tall (y), 15 m wide (x)
WALL_COLS = slice(148, 152)  # an inner wall at x in [7.4, 7.6) m ...
GAP_ROWS = slice(140, 180)  # ... open for y in [7.0, 9.0) m
START = (3.0, 3.0, 0.0)
GOAL = (12.0, 3.0, 0.0)  # straight across, but the wall forces a detour through the gap


def _room(gap_open: bool = True) -> np.ndarray:
    occ = np.zeros((ROWS, COLS), dtype=bool)
    occ[:2, :] = occ[-2:, :] = True
    occ[:, :2] = occ[:, -2:] = True
    occ[:, WALL_COLS] = True
    if gap_open:
        occ[GAP_ROWS, WALL_COLS] = False
    return occ


def _angle_diff(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    return np.abs(np.remainder(np.asarray(a) - np.asarray(b) + math.pi, math.tau) - math.pi)


def _assert_ends(plan: kinopath.Plan, start: tuple[float, ...], goal: tuple[float, ...]) -> None:
    for pose, expected in ((plan.path[0], start), (plan.path[-1], goal)):
        np.testing.assert_allclose(pose[:2], expected[:2], rtol=0.0, atol=1e-9)
        assert _angle_diff(pose[2], expected[2]) <= 1e-9


@pytest.fixture(scope="module")
def robot() -> kinopath.Vehicle:
    return kinopath.Vehicle("delivery_robot")


@pytest.fixture(scope="module")
def planner(robot: kinopath.Vehicle) -> kinopath.Planner:
    return kinopath.Planner(_room(), RES, origin=(0.0, 0.0), vehicle=robot)


@pytest.fixture(scope="module")
def plan(planner: kinopath.Planner) -> kinopath.Plan:
    return planner.plan(START, GOAL)


def test_planner_properties(planner: kinopath.Planner, robot: kinopath.Vehicle) -> None:
    assert planner.shape == (ROWS, COLS)
    assert planner.resolution == RES
    assert planner.origin == (0.0, 0.0)
    assert planner.vehicle.spec == robot.spec
    assert planner.field_time_s >= 0.0


def test_footprint_corners(robot: kinopath.Vehicle) -> None:
    # Rear axle at the origin heading +x: 0.5 m wheelbase, 0.15 m overhangs, 0.5 m wide.
    expected = [[-0.15, -0.25], [0.65, -0.25], [0.65, 0.25], [-0.15, 0.25]]
    np.testing.assert_allclose(robot.footprint((0.0, 0.0, 0.0)), expected, atol=1e-12)
    poses = np.array([[1.0, 2.0, 0.3], [-4.0, 0.5, -2.0]])
    stacked = np.stack([robot.footprint(p) for p in poses])
    np.testing.assert_allclose(robot.footprints(poses), stacked, atol=1e-12)


def test_found_with_exact_ends(plan: kinopath.Plan) -> None:
    assert plan.status == "found"
    assert plan.found
    assert plan.path.shape[1] == 4 and plan.path.shape[0] > 2
    _assert_ends(plan, START, GOAL)


def test_path_goes_through_the_gap(plan: kinopath.Plan) -> None:
    x, y = plan.path[:, 0], plan.path[:, 1]
    in_wall = (x >= WALL_COLS.start * RES) & (x <= WALL_COLS.stop * RES)
    assert in_wall.any(), "the path never crosses the wall's columns"
    assert np.all((y[in_wall] >= GAP_ROWS.start * RES) & (y[in_wall] <= GAP_ROWS.stop * RES))


def test_footprints_on_free_cells(plan: kinopath.Plan, robot: kinopath.Vehicle) -> None:
    occ = _room()
    corners = robot.footprints(plan.path)  # N × 4 × 2
    assert corners.shape == (plan.path.shape[0], 4, 2)
    t = np.linspace(0.0, 1.0, 10)[None, None, :, None]
    a, b = corners[:, :, None, :], np.roll(corners, -1, axis=1)[:, :, None, :]
    points = (a + t * (b - a)).reshape(-1, 2)
    ix = np.floor(points[:, 0] / RES).astype(int)
    iy = np.floor(points[:, 1] / RES).astype(int)
    assert np.all((ix >= 0) & (ix < COLS) & (iy >= 0) & (iy < ROWS))
    assert not occ[iy, ix].any(), "a footprint edge lies on an occupied cell"


def test_outputs_in_the_input_frame(plan: kinopath.Plan, robot: kinopath.Vehicle) -> None:
    offset = np.array([1000.0, -500.0])
    shifted = kinopath.Planner(_room(), RES, origin=tuple(offset), vehicle=robot)
    start = (START[0] + offset[0], START[1] + offset[1], START[2])
    goal = (GOAL[0] + offset[0], GOAL[1] + offset[1], GOAL[2])
    moved = shifted.plan(start, goal)
    assert moved.status == "found"
    assert moved.path.shape == plan.path.shape
    np.testing.assert_allclose(moved.path[:, :2] - offset, plan.path[:, :2], rtol=0.0, atol=1e-6)
    assert np.all(_angle_diff(moved.path[:, 2], plan.path[:, 2]) <= 1e-6)
    np.testing.assert_array_equal(moved.path[:, 3], plan.path[:, 3])
    _assert_ends(moved, start, goal)
    assert shifted.origin == (1000.0, -500.0)


@pytest.mark.parametrize(
    "convert",
    [
        pytest.param(lambda occ: occ.astype(np.uint8) * np.uint8(100), id="uint8"),
        pytest.param(np.asfortranarray, id="fortran-order"),
        pytest.param(lambda occ: np.flipud(np.flipud(occ).copy()), id="negative-stride-view"),
        pytest.param(lambda occ: np.repeat(occ, 2, axis=1)[:, ::2], id="strided-view"),
    ],
)
def test_same_plan_from_other_layouts(plan: kinopath.Plan, robot: kinopath.Vehicle, convert) -> None:
    occ = convert(_room())
    np.testing.assert_array_equal(occ != 0, _room())
    other = kinopath.Planner(occ, RES, vehicle=robot).plan(START, GOAL)
    np.testing.assert_array_equal(other.path, plan.path)
    np.testing.assert_array_equal(other.smoothed, plan.smoothed)


@pytest.mark.parametrize(
    "build",
    [
        pytest.param(lambda occ, res: kinopath.field(occ, res), id="field"),
        pytest.param(lambda occ, res: kinopath.Planner(occ, res, vehicle="delivery_robot").field(), id="planner"),
    ],
)
def test_rows_are_y(build) -> None:
    res = 0.1
    occ = np.zeros((20, 20), dtype=bool)
    occ[2, 5] = True  # row 2 (y), column 5 (x)
    d = build(occ, res).obstacle_distance
    assert d.shape == (20, 20)
    assert d[2, 5] == 0.0
    assert d[2, 8] == pytest.approx(3 * res, rel=1e-6)
    assert d[5, 2] == pytest.approx(math.hypot(3, 3) * res, rel=1e-6)


def test_update_closes_and_reopens_the_gap(robot: kinopath.Vehicle, plan: kinopath.Plan) -> None:
    planner = kinopath.Planner(_room(), RES, vehicle=robot)
    closed = _room(gap_open=False)
    changed = int(np.count_nonzero(closed != _room()))

    assert planner.update(closed) == changed > 0
    fresh = kinopath.Planner(closed, RES, vehicle=robot).field()
    after = planner.field()
    for name in ("obstacle_distance", "voronoi_distance", "gvd", "values"):
        np.testing.assert_array_equal(getattr(after, name), getattr(fresh, name), err_msg=name)

    blocked = planner.plan(START, GOAL)
    assert blocked.status != "found"
    assert blocked.found is False
    assert blocked.path.shape == (0, 4)
    with pytest.raises(kinopath.NoPathError):
        blocked.raise_for_status()

    assert planner.update(_room()) == changed
    np.testing.assert_array_equal(planner.plan(START, GOAL).path, plan.path)


def test_update_without_change(robot: kinopath.Vehicle) -> None:
    planner = kinopath.Planner(_room(), RES, vehicle=robot)
    assert planner.update(_room()) == 0


def test_setting_as_keyword_or_dict(robot: kinopath.Vehicle) -> None:
    by_keyword = kinopath.Planner(_room(), RES, vehicle=robot, margin_m=0.02)
    by_dict = kinopath.Planner(_room(), RES, vehicle=robot, settings={"margin_m": 0.02})
    assert by_keyword.settings["margin_m"] == by_dict.settings["margin_m"] == 0.02
    a, b = by_keyword.plan(START, GOAL), by_dict.plan(START, GOAL)
    assert a.status == "found"
    np.testing.assert_array_equal(a.path, b.path)


def test_keyword_wins_over_dict(robot: kinopath.Vehicle) -> None:
    planner = kinopath.Planner(_room(), RES, vehicle=robot, settings={"margin_m": 0.1}, margin_m=0.02)
    assert planner.settings["margin_m"] == 0.02


def test_nested_setting(robot: kinopath.Vehicle) -> None:
    # `planner.search.steer_headroom` (docs/scenario-format.md); the rest of `search` keeps its defaults.
    default = kinopath.Planner(_room(), RES, vehicle=robot).settings["search"]
    by_keyword = kinopath.Planner(_room(), RES, vehicle=robot, search={"steer_headroom": 0.05})
    by_dict = kinopath.Planner(_room(), RES, vehicle=robot, settings={"search": {"steer_headroom": 0.05}})
    assert by_keyword.settings["search"] == by_dict.settings["search"] == {**default, "steer_headroom": 0.05}
    assert default["steer_headroom"] == 0.03
    a, b = by_keyword.plan(START, GOAL), by_dict.plan(START, GOAL)
    assert a.status == "found"
    np.testing.assert_array_equal(a.path, b.path)


def _ros_message(rng: np.random.Generator) -> np.ndarray:
    """A ROS `nav_msgs/OccupancyGrid`'s data as int8: percent occupied, -1 unknown."""
    return rng.choice(np.array([-1, 0, 10, 19, 20, 50, 65, 66, 100], dtype=np.int8), size=(30, 40))


def test_int8_is_a_ros_occupancy_grid() -> None:
    data = _ros_message(np.random.default_rng(3))
    # As map_server reads a pixel: free below 0.196, occupied above 0.65, unknown between or at -1.
    blocked = kinopath.field(data, 0.1)
    np.testing.assert_array_equal(blocked.obstacle_distance, kinopath.field((data < 0) | (data >= 20), 0.1).obstacle_distance)
    free = kinopath.field(data, 0.1, unknown_space="Free")
    np.testing.assert_array_equal(free.obstacle_distance, kinopath.field(data > 65, 0.1).obstacle_distance)
    with pytest.raises(kinopath.ScenarioError, match="unknown_space"):
        kinopath.field(data, 0.1, unknown_space="Maybe")


def test_a_planner_plans_through_unknown_space_only_when_told(robot: kinopath.Vehicle) -> None:
    occ = _room().astype(np.int8) * 100
    gap = occ[:, 148:152] == 0
    unknown = occ.copy()
    unknown[:, 148:152][gap] = -1  # the gap not seen yet
    assert not kinopath.Planner(unknown, RES, vehicle=robot).plan(START, GOAL).found
    through = kinopath.Planner(unknown, RES, vehicle=robot, unknown_space="Free").plan(START, GOAL)
    seen = kinopath.Planner(occ, RES, vehicle=robot).plan(START, GOAL)
    assert through.found and seen.found
    np.testing.assert_array_equal(through.path, seen.path)
