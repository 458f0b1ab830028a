"""`kinopath.field` against brute force on small random grids."""

from __future__ import annotations

import numpy as np
import pytest

import kinopath

RES = 0.25
ORIGIN = (3.0, -2.0)
SHAPE = (30, 40)


def _random_grid(seed: int) -> np.ndarray:
    occ = np.random.default_rng(seed).random(SHAPE) < 0.06
    assert occ.any()
    return occ


def _cells(mask: np.ndarray) -> np.ndarray:
    """(iy, ix) of the True cells, as floats: distances between centres are in cells."""
    return np.argwhere(mask).astype(np.float64)


def _brute_distance(targets: np.ndarray, shape: tuple[int, int], res: float) -> np.ndarray:
    """From each cell centre to the nearest target cell centre, m; inf without targets."""
    if not targets.any():
        return np.full(shape, np.inf)
    every = np.argwhere(np.ones(shape, dtype=bool)).astype(np.float64)
    d = np.sqrt(((every[:, None, :] - _cells(targets)[None, :, :]) ** 2).sum(axis=2)).min(axis=1)
    return d.reshape(shape) * res


def _rho(occ: np.ndarray, d_o: np.ndarray, d_v: np.ndarray, alpha: float, d_max: float) -> np.ndarray:
    """Dolgov's equation 1 as `FieldConfig::rho` computes it, in float64."""
    d_o, d_v = d_o.astype(np.float64), d_v.astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        share = np.where(np.isfinite(d_v), d_v / (d_o + d_v), 1.0)
        inside = alpha / (alpha + d_o) * share * ((d_o - d_max) / d_max) ** 2
    return np.where(occ, 1.0, np.where(d_o > d_max, 0.0, inside))


@pytest.fixture(scope="module", params=[0, 1, 2])
def grid(request: pytest.FixtureRequest) -> tuple[np.ndarray, kinopath.Field]:
    occ = _random_grid(request.param)
    return occ, kinopath.field(occ, RES, ORIGIN)


def test_geometry_and_defaults(grid: tuple[np.ndarray, kinopath.Field]) -> None:
    occ, f = grid
    assert f.resolution == RES
    assert f.origin == ORIGIN
    assert (f.alpha_m, f.d_o_max_m) == (2.0, 5.0)
    for name in ("obstacle_distance", "voronoi_distance", "values"):
        array = getattr(f, name)
        assert array.shape == SHAPE and array.dtype == np.float32, name
    assert f.gvd.shape == SHAPE and f.gvd.dtype == np.bool_


def test_obstacle_distance_is_exact(grid: tuple[np.ndarray, kinopath.Field]) -> None:
    occ, f = grid
    expected = _brute_distance(occ, SHAPE, RES)
    np.testing.assert_allclose(f.obstacle_distance, expected, rtol=1e-6, atol=1e-5)
    assert np.all(f.obstacle_distance[occ] == 0.0)
    assert np.all(f.obstacle_distance[~occ] > 0.0)


def test_gvd_and_voronoi_distance(grid: tuple[np.ndarray, kinopath.Field]) -> None:
    occ, f = grid
    assert f.gvd.any(), "a grid of scattered obstacles has a Voronoi diagram"
    assert not (f.gvd & occ).any(), "a GVD cell is occupied"
    expected = _brute_distance(f.gvd, SHAPE, RES)
    np.testing.assert_allclose(f.voronoi_distance, expected, rtol=1e-6, atol=1e-5)


@pytest.mark.parametrize(("alpha", "d_max"), [(None, None), (0.3, 0.6), (1.5, 3.0)])
def test_values_follow_the_formula(alpha: float | None, d_max: float | None) -> None:
    occ = _random_grid(7)
    f = kinopath.field(occ, RES, ORIGIN, alpha_m=alpha, d_o_max_m=d_max)
    if alpha is not None:
        assert (f.alpha_m, f.d_o_max_m) == (alpha, d_max)
    expected = _rho(occ, f.obstacle_distance, f.voronoi_distance, f.alpha_m, f.d_o_max_m)
    np.testing.assert_allclose(f.values, expected, rtol=0.0, atol=1e-6)
    assert np.all((f.values >= 0.0) & (f.values <= 1.0))
    assert np.all(f.values[occ] == 1.0)
    if d_max == 0.6:
        assert (f.obstacle_distance > d_max).any(), "the test should reach beyond the range"
        assert np.all(f.values[f.obstacle_distance > d_max] == 0.0)


def test_no_obstacles() -> None:
    f = kinopath.field(np.zeros(SHAPE, dtype=bool), RES, ORIGIN)
    assert np.all(np.isposinf(f.obstacle_distance))
    assert np.all(np.isposinf(f.voronoi_distance))
    assert not f.gvd.any()
    assert np.all(f.values == 0.0)


def test_uint8_same_as_bool() -> None:
    occ = _random_grid(3)
    a = kinopath.field(occ, RES, ORIGIN)
    b = kinopath.field(np.where(occ, 255, 0).astype(np.uint8), RES, ORIGIN)
    for name in ("obstacle_distance", "voronoi_distance", "gvd", "values"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)


def test_planner_field_equals_field() -> None:
    occ = _random_grid(4)
    planner = kinopath.Planner(
        occ, RES, ORIGIN, vehicle="delivery_robot", field={"alpha_m": 2.0, "d_o_max_m": 5.0}
    )
    got, expected = planner.field(), kinopath.field(occ, RES, ORIGIN, alpha_m=2.0, d_o_max_m=5.0)
    assert (got.alpha_m, got.d_o_max_m) == (2.0, 5.0)
    assert got.origin == expected.origin and got.resolution == expected.resolution
    for name in ("obstacle_distance", "voronoi_distance", "gvd", "values"):
        np.testing.assert_array_equal(getattr(got, name), getattr(expected, name), err_msg=name)


def test_planner_field_defaults_scale_with_width() -> None:
    # docs/scenario-format.md: the range is 2.5 vehicle widths (1.25 m for the 0.5 m robot), alpha 0.4 of it.
    f = kinopath.Planner(_random_grid(5), RES, ORIGIN, vehicle="delivery_robot").field()
    assert f.d_o_max_m == pytest.approx(1.25, rel=1e-12)
    assert f.alpha_m == pytest.approx(0.5, rel=1e-12)
