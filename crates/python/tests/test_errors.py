"""Bad input raises a named `InputError`; a query without a path is a `Plan`, not an exception."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

import kinopath

RES = 0.05
FREE_START = (1.0, 1.0, 0.0)
FREE_GOAL = (1.0, 4.0, 0.0)
# The delivery robot's own specification, as keywords: every field valid.
VALID_CUSTOM: dict[str, float] = {
    "wheelbase_m": 0.5,
    "front_overhang_m": 0.15,
    "rear_overhang_m": 0.15,
    "width_m": 0.5,
    "max_steer_rad": 0.5,
    "max_steer_rate_radps": 1.0,
    "max_forward_speed_mps": 1.5,
    "max_reverse_speed_mps": 0.5,
    "max_accel_mps2": 0.5,
    "max_decel_mps2": 1.0,
    "max_lat_accel_mps2": 1.0,
}


def _grid() -> np.ndarray:
    """5 m × 5 m, free but for a block over x, y in [2, 3) m."""
    occ = np.zeros((100, 100), dtype=bool)
    occ[40:60, 40:60] = True
    return occ


def _planner(occupancy: Any = None, resolution: float = RES, **settings: Any) -> kinopath.Planner:
    occupancy = _grid() if occupancy is None else occupancy
    return kinopath.Planner(occupancy, resolution, vehicle="delivery_robot", **settings)


def _field(occupancy: Any, resolution: float = RES) -> kinopath.Field:
    return kinopath.field(occupancy, resolution)


BUILDERS = [pytest.param(_planner, id="Planner"), pytest.param(_field, id="field")]


@pytest.mark.parametrize("error", [kinopath.InputError, kinopath.LoadError, kinopath.ScenarioError])
def test_input_errors_are_value_errors(error: type[Exception]) -> None:
    assert issubclass(error, ValueError)
    assert issubclass(error, kinopath.InputError)


def test_failures_are_runtime_errors() -> None:
    assert issubclass(kinopath.NoPathError, RuntimeError)
    assert issubclass(kinopath.PlanningError, RuntimeError)
    assert not issubclass(kinopath.NoPathError, ValueError)


@pytest.mark.parametrize(
    ("start", "goal", "words"),
    [
        ((math.nan, 1.0, 0.0), FREE_GOAL, ["start.x", "NaN"]),
        (FREE_START, (1.0, 4.0, math.inf), ["goal.theta"]),
        ((1.0, 1.0), FREE_GOAL, ["start"]),
        (FREE_START, (1.0, 4.0), ["goal"]),
    ],
)
def test_bad_poses(start: tuple[float, ...], goal: tuple[float, ...], words: list[str]) -> None:
    with pytest.raises(kinopath.ScenarioError) as err:
        _planner().plan(start, goal)
    for word in words:
        assert word in str(err.value)


@pytest.mark.parametrize("build", BUILDERS)
@pytest.mark.parametrize(
    ("occupancy", "words"),
    [
        pytest.param(np.zeros((20, 20), dtype=np.float64), ["occupancy", "float64"], id="float64"),
        pytest.param(np.zeros((4, 20, 20), dtype=bool), ["occupancy", "2-D"], id="3-D"),
        pytest.param(np.zeros(20, dtype=bool), ["occupancy", "2-D"], id="1-D"),
    ],
)
def test_bad_occupancy(build: Callable[..., Any], occupancy: np.ndarray, words: list[str]) -> None:
    with pytest.raises(kinopath.ScenarioError) as err:
        build(occupancy)
    for word in words:
        assert word in str(err.value)


@pytest.mark.parametrize("build", BUILDERS)
def test_empty_occupancy(build: Callable[..., Any]) -> None:
    with pytest.raises(kinopath.InputError):
        build(np.zeros((0, 5), dtype=bool))


@pytest.mark.parametrize("build", BUILDERS)
@pytest.mark.parametrize("resolution", [0.0, -1.0, math.nan])
def test_bad_resolution(build: Callable[..., Any], resolution: float) -> None:
    with pytest.raises(kinopath.ScenarioError, match="resolution"):
        build(_grid(), resolution)


def test_unknown_setting() -> None:
    with pytest.raises(kinopath.ScenarioError, match="no_such_setting"):
        _planner(no_such_setting=1)


def test_bad_setting_value() -> None:
    with pytest.raises(kinopath.ScenarioError, match="margin_m"):
        _planner(margin_m=-1)


def test_update_of_another_shape() -> None:
    with pytest.raises(kinopath.ScenarioError, match="occupancy"):
        _planner().update(np.zeros((50, 100), dtype=bool))


def test_missing_file() -> None:
    with pytest.raises(kinopath.LoadError):
        kinopath.load("/nonexistent/x.ron")


def test_unknown_vehicle_on_load() -> None:
    with pytest.raises(kinopath.InputError, match="no_such_bus"):
        kinopath.load("parking", vehicle="no_such_bus")


def test_unknown_preset_vehicle() -> None:
    with pytest.raises(kinopath.ScenarioError, match="no_such_bus"):
        kinopath.Vehicle("no_such_bus")


def test_custom_vehicle_is_valid() -> None:
    # The control for the two tests below: these keywords alone make a vehicle.
    vehicle = kinopath.Vehicle(**VALID_CUSTOM)
    assert vehicle.name == "custom"
    for key, value in VALID_CUSTOM.items():
        assert vehicle.spec[key] == value, key
    assert vehicle.length_m == pytest.approx(0.8)
    assert vehicle.width_m == 0.5
    assert vehicle.min_turning_radius_m == pytest.approx(0.5 / math.tan(0.5), rel=1e-9)
    replaced = kinopath.Vehicle("delivery_robot", width_m=0.6)
    assert replaced.spec["width_m"] == 0.6
    assert replaced.spec["wheelbase_m"] == 0.5


def test_custom_vehicle_bad_field() -> None:
    with pytest.raises(kinopath.ScenarioError, match="wheelbase_m"):
        kinopath.Vehicle(**{**VALID_CUSTOM, "wheelbase_m": -1.0})


def test_custom_vehicle_missing_fields() -> None:
    with pytest.raises(kinopath.ScenarioError) as err:
        kinopath.Vehicle(wheelbase_m=2.0)
    missing = [key for key in VALID_CUSTOM if key != "wheelbase_m"]
    assert any(key in str(err.value) for key in missing), str(err.value)


def test_start_in_collision_is_a_plan() -> None:
    plan = _planner().plan((2.5, 2.5, 0.0), FREE_GOAL)
    assert plan.status == "start_in_collision"
    assert plan.found is False
    assert plan.path.shape == (0, 4)
    assert plan.smoothed.shape[0] == 0
    assert plan.length_m is None
    with pytest.raises(kinopath.NoPathError) as err:
        plan.raise_for_status()
    assert err.value.plan is plan


@pytest.mark.parametrize("radius", [0.0, -1.0, math.nan])
def test_bad_reeds_shepp_radius(radius: float) -> None:
    with pytest.raises(kinopath.ScenarioError, match="radius"):
        kinopath.reeds_shepp((0.0, 0.0, 0.0), (5.0, 3.0, 1.2), radius)


def test_inputs_are_not_modified() -> None:
    occ = _grid()
    occ_before = occ.copy()
    edited = _grid()
    edited[10:12, 10:12] = True
    edited_before = edited.copy()
    start = np.array(FREE_START)
    goal = np.array(FREE_GOAL)

    planner = _planner(occ)
    planner.plan(start, goal)
    planner.update(edited)
    planner.plan(start, goal)
    kinopath.field(occ, RES)
    kinopath.Vehicle("delivery_robot").footprints(np.array([start, goal]))

    for array, before in ((occ, occ_before), (edited, edited_before)):
        np.testing.assert_array_equal(array, before)
        assert array.flags.writeable
    np.testing.assert_array_equal(start, FREE_START)
    np.testing.assert_array_equal(goal, FREE_GOAL)
