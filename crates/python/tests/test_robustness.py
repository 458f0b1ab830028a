"""Input at the edges: huge, odd and foreign values are refused with a message, never a
crash, and threads sharing a planner never lock each other out."""

from __future__ import annotations

import threading

import numpy as np
import pytest

import kinopath

ROBOT = "delivery_robot"


def _room(n: int = 200) -> np.ndarray:
    occ = np.zeros((n, n), dtype=bool)
    occ[:3, :] = occ[-3:, :] = True
    occ[:, :3] = occ[:, -3:] = True
    occ[n // 2, n // 5 : 4 * n // 5] = True
    return occ


def test_a_huge_array_is_refused_before_it_is_read() -> None:
    huge = np.broadcast_to(np.zeros((1, 1), dtype=bool), (2**31, 2**30))
    with pytest.raises(kinopath.ScenarioError, match="occupancy"):
        kinopath.field(huge, 1.0)
    with pytest.raises(kinopath.ScenarioError, match="occupancy"):
        kinopath.Planner(huge, 1.0, vehicle=ROBOT)


def test_footprints_of_too_many_or_bad_poses_are_refused() -> None:
    robot = kinopath.Vehicle(ROBOT)
    with pytest.raises(MemoryError):
        robot.footprints(np.broadcast_to(np.zeros(3), (2**40, 3)))
    with pytest.raises(kinopath.ScenarioError, match=r"poses\[1\]\.y"):
        robot.footprints([[0.0, 0.0, 0.0], [1.0, float("nan"), 0.0]])
    with pytest.raises(kinopath.ScenarioError, match="poses"):
        robot.footprints(np.zeros((4, 2)))


@pytest.mark.parametrize("resolution", [0.0, 1e-5, 1e4, float("inf")])
def test_a_resolution_out_of_range_is_refused(resolution: float) -> None:
    with pytest.raises(kinopath.ScenarioError, match="resolution"):
        kinopath.Planner(_room(), resolution, vehicle=ROBOT)


def test_an_origin_past_the_coordinate_limit_is_refused() -> None:
    with pytest.raises(kinopath.ScenarioError, match="origin"):
        kinopath.Planner(_room(), 0.05, (1e300, 0.0), vehicle=ROBOT)


@pytest.mark.parametrize("pose", [b"abc", "abc"])
def test_a_string_is_not_a_pose(pose: object) -> None:
    planner = kinopath.Planner(_room(), 0.05, vehicle=ROBOT)
    with pytest.raises(kinopath.ScenarioError, match="start"):
        planner.plan(pose, (5.0, 2.0, 0.0))  # type: ignore[arg-type]


def test_settings_take_numpy_scalars_and_name_a_bad_field() -> None:
    plain = kinopath.Planner(_room(), 0.05, vehicle=ROBOT, margin_m=0.02, search={"heading_bins": 48})
    numpy = kinopath.Planner(
        _room(), 0.05, vehicle=ROBOT, margin_m=np.float64(0.02), search={"heading_bins": np.int64(48)}
    )
    assert numpy.settings == plain.settings
    with pytest.raises(kinopath.ScenarioError, match=r"planner\.search\.heading_bins.*string"):
        kinopath.Planner(_room(), 0.05, vehicle=ROBOT, search={"heading_bins": "72"})
    with pytest.raises(kinopath.ScenarioError, match=r"planner\.search\.time_budget_s.*NaN"):
        kinopath.Planner(_room(), 0.05, vehicle=ROBOT, search={"time_budget_s": float("nan")})
    with pytest.raises(kinopath.ScenarioError, match=r"vehicle\.width_m.*inf"):
        kinopath.Vehicle("tpcap", width_m=float("inf"))


def test_any_nonzero_byte_of_a_bool_array_is_occupied() -> None:
    occ = np.array([[0, 2, 255, 1]], dtype=np.uint8).view(np.bool_)
    distance = kinopath.field(occ, 1.0).obstacle_distance
    np.testing.assert_array_equal(distance, [[1.0, 0.0, 0.0, 0.0]])


def test_a_list_of_rows_is_an_array() -> None:
    np.testing.assert_array_equal(
        kinopath.field([[False, True]], 1.0).obstacle_distance, kinopath.field(np.array([[False, True]]), 1.0).obstacle_distance
    )


def test_a_failure_far_out_is_told_in_the_callers_frame() -> None:
    origin = (1e6, -1e6)
    planner = kinopath.Planner(_room(), 0.05, origin, vehicle=ROBOT)
    # On the inner wall, at (5 m, 5.02 m) of the room.
    start = (origin[0] + 5.0, origin[1] + 5.02, 0.0)
    plan = planner.plan(start, (origin[0] + 5.0, origin[1] + 8.0, 0.0))
    assert plan.status == "start_in_collision"
    assert f"({start[0]}, {start[1]})".replace(".0,", ",") in plan.message, plan.message


def test_a_ros_map_without_poses_says_which_argument_to_give(repo_root: object) -> None:
    from pathlib import Path

    yaml = Path(str(repo_root)) / "fixtures" / "ros" / "warehouse.yaml"
    with pytest.raises(kinopath.LoadError, match="give one with start="):
        kinopath.load(yaml)


def test_threads_sharing_a_planner_never_lock_each_other_out() -> None:
    occ = _room(600)
    edited = occ.copy()
    edited[100:110, 100:110] = True
    planner = kinopath.Planner(occ, 0.05, vehicle=ROBOT)
    errors: list[BaseException] = []

    def fields() -> None:
        for _ in range(20):
            planner.field()

    def updates() -> None:
        for i in range(40):
            planner.update(edited if i % 2 else occ)

    def plans() -> None:
        for _ in range(10):
            planner.plan((3.0, 3.0, 0.0), (27.0, 27.0, 0.0))

    def guarded(work):  # type: ignore[no-untyped-def]
        def run() -> None:
            try:
                work()
            except BaseException as e:  # re-raised below
                errors.append(e)

        return run

    threads = [threading.Thread(target=guarded(w), daemon=True) for w in (fields, updates, plans)]
    for t in threads:
        t.start()
    while any(t.is_alive() for t in threads):
        planner.shape, planner.origin, planner.settings, repr(planner)  # the getters, with the GIL held
        for t in threads:
            t.join(0.001)
        if errors:
            break
    for t in threads:
        t.join(120.0)
    assert not any(t.is_alive() for t in threads), "a thread is stuck: the planner's lock and the GIL deadlocked"
    assert not errors, errors
