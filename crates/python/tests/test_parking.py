"""The built-in `parking` scene through Python against the CLI's `plan.json`.

Both run the same computation, so everything but the wall times is equal bit for bit.
"""

from __future__ import annotations

import json
import math
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import kinopath


def _without_timings(doc: dict[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in doc.items() if k != "timings_s"}


def _angle_diff(a: float, b: float) -> float:
    return abs(math.remainder(a - b, math.tau))


def _columns(rows: list[dict[str, Any]], names: tuple[str, ...]) -> np.ndarray:
    """The JSON poses as an N × len(names) float array (booleans as 0.0 / 1.0)."""
    return np.array([[float(row[name]) for name in names] for row in rows], dtype=np.float64).reshape(
        len(rows), len(names)
    )


@pytest.fixture(scope="module")
def cli_doc(cli: Path, tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    out = tmp_path_factory.mktemp("cli-parking")
    subprocess.run([str(cli), "plan", "parking", "--out", str(out)], check=True, capture_output=True)
    return json.loads((out / "plan.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def scenario() -> kinopath.Scenario:
    return kinopath.load("parking")


@pytest.fixture(scope="module")
def plan() -> kinopath.Plan:
    return kinopath.plan("parking")


def test_column_names() -> None:
    assert kinopath.PATH_COLUMNS == ("x", "y", "theta", "reverse")
    assert kinopath.SMOOTHED_COLUMNS == ("x", "y", "theta", "reverse", "kappa")
    assert kinopath.TRAJECTORY_COLUMNS == ("t", "s", "x", "y", "theta", "kappa", "v", "reverse")
    assert kinopath.DRIVE_COLUMNS == ("t", "x", "y", "theta", "v", "steer", "cross_track")


def test_to_dict_matches_cli(plan: kinopath.Plan, cli_doc: dict[str, Any]) -> None:
    assert cli_doc["status"] == "found"
    assert _without_timings(plan.to_dict()) == _without_timings(cli_doc)
    assert json.loads(plan.to_json()) == plan.to_dict()


def test_timings(plan: kinopath.Plan, cli_doc: dict[str, Any]) -> None:
    assert set(plan.timings) == set(cli_doc["timings_s"])
    assert plan.to_dict()["timings_s"] == plan.timings
    assert all(t >= 0.0 for t in plan.timings.values())


@pytest.mark.parametrize(
    ("attribute", "key", "names"),
    [
        ("path", "path", kinopath.PATH_COLUMNS),
        ("smoothed", "smoothed", kinopath.SMOOTHED_COLUMNS),
        ("trajectory", "trajectory", kinopath.TRAJECTORY_COLUMNS),
    ],
)
def test_arrays_match_json(
    plan: kinopath.Plan, cli_doc: dict[str, Any], attribute: str, key: str, names: tuple[str, ...]
) -> None:
    array = getattr(plan, attribute)
    rows = cli_doc[key]
    assert array.dtype == np.float64
    assert array.shape == (len(rows), len(names))
    assert len(rows) > 1
    np.testing.assert_allclose(array, _columns(rows, names), rtol=0.0, atol=1e-12)
    assert set(np.unique(array[:, names.index("reverse")])) <= {0.0, 1.0}


def test_drive_matches_json(plan: kinopath.Plan, cli_doc: dict[str, Any]) -> None:
    for drive, key in ((plan.drive, "tracking"), (plan.polyline_drive, "polyline_tracking")):
        assert drive is not None
        rows = cli_doc[key]["driven"]
        assert drive.states.shape == (len(rows), len(kinopath.DRIVE_COLUMNS))
        np.testing.assert_allclose(drive.states, _columns(rows, kinopath.DRIVE_COLUMNS), rtol=0.0, atol=1e-12)
        assert drive.metrics == cli_doc[key]["metrics"]
        assert drive.reached_goal is cli_doc[key]["metrics"]["reached_goal"]


def test_found_and_summary(plan: kinopath.Plan, cli_doc: dict[str, Any]) -> None:
    assert plan.status == "found"
    assert plan.found is True
    assert plan.raise_for_status() is plan
    assert plan.message == cli_doc["message"]
    assert plan.drive is not None and plan.drive.reached_goal
    assert plan.search == cli_doc["search"]
    assert plan.cusps == cli_doc["search"]["cusps"]
    assert plan.length_m == cli_doc["search"]["length_m"]
    assert plan.vehicle.name == cli_doc["vehicle"]["name"] == "gaz_a65r32"


def test_path_ends_at_start_and_goal(plan: kinopath.Plan, scenario: kinopath.Scenario) -> None:
    for pose, expected in ((plan.path[0, :3], scenario.start), (plan.path[-1, :3], scenario.goal)):
        np.testing.assert_allclose(pose[:2], expected[:2], rtol=0.0, atol=1e-9)
        assert _angle_diff(pose[2], expected[2]) <= 1e-9


def test_plan_of_a_loaded_scenario(plan: kinopath.Plan, scenario: kinopath.Scenario) -> None:
    again = kinopath.plan(scenario)
    assert _without_timings(again.to_dict()) == _without_timings(plan.to_dict())


def test_planner_from_scenario(scenario: kinopath.Scenario) -> None:
    expected = kinopath.plan(scenario)
    planner = kinopath.Planner.from_scenario(scenario)
    got = planner.plan(scenario.start, scenario.goal)
    assert got.status == expected.status == "found"
    np.testing.assert_array_equal(got.path, expected.path)
    np.testing.assert_array_equal(got.smoothed, expected.smoothed)
    assert planner.vehicle.spec == scenario.vehicle.spec
    assert planner.resolution == scenario.resolution
    assert planner.origin == scenario.origin
    assert planner.shape == scenario.occupancy.shape
