"""`kinopath.reeds_shepp`: words, lengths and sampled poses, checked against geometry and the CLI."""

from __future__ import annotations

import math
import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

import kinopath

ORIGIN = (0.0, 0.0, 0.0)
RADIUS = 2.0
WORD = re.compile(r"^([LSR][+-]){1,5}$")
# Goals from the origin covering forward, reverse and mixed words.
GOALS = [
    (5.0, 3.0, 1.2),
    (-4.0, 0.0, 0.0),
    (10.0, 0.0, 0.0),
    (0.0, 2.0, 0.0),  # sideways: a parallel-parking manoeuvre
    (1.0, 1.0, 3.0),
    (-3.0, 1.0, 0.5),
]


def _angle_diff(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    return np.abs(np.remainder(np.asarray(a) - np.asarray(b) + math.pi, math.tau) - math.pi)


def _gear_runs(reverse: np.ndarray) -> list[bool]:
    """The gears of the runs of equal `reverse` values, in order."""
    flags = reverse.astype(bool)
    return [bool(flags[0])] + [bool(f) for prev, f in zip(flags, flags[1:]) if f != prev]


def _word_gears(word: str) -> list[bool]:
    gears = [sign == "-" for sign in word[1::2]]
    return [gears[0]] + [g for prev, g in zip(gears, gears[1:]) if g != prev]


@pytest.mark.parametrize("goal", GOALS)
def test_word_lengths_and_ends(goal: tuple[float, float, float]) -> None:
    rs = kinopath.reeds_shepp(ORIGIN, goal, RADIUS)
    assert WORD.match(rs.word), rs.word
    assert rs.radius_m == RADIUS
    assert rs.lengths.shape == (len(rs.word) // 2,)
    assert np.all(rs.lengths >= 0.0)
    assert rs.lengths.sum() == pytest.approx(rs.length_m, rel=1e-12)
    assert rs.length_m >= math.hypot(goal[0], goal[1]) - 1e-12

    poses = rs.poses
    assert poses.ndim == 2 and poses.shape[1] == 4 and poses.shape[0] >= 2
    np.testing.assert_array_equal(poses[0, :3], ORIGIN)
    np.testing.assert_allclose(poses[-1, :2], goal[:2], rtol=0.0, atol=1e-9)
    assert _angle_diff(poses[-1, 2], goal[2]) <= 1e-9


@pytest.mark.parametrize("goal", GOALS)
@pytest.mark.parametrize("step", [None, 0.37, 0.05])
def test_spacing(goal: tuple[float, float, float], step: float | None) -> None:
    rs = kinopath.reeds_shepp(ORIGIN, goal, RADIUS)
    poses, limit = (rs.poses, 0.1) if step is None else (rs.sample(step), step)
    gaps = np.hypot(np.diff(poses[:, 0]), np.diff(poses[:, 1]))
    assert np.all(gaps <= limit + 1e-9), gaps.max()
    np.testing.assert_allclose(poses[-1, :2], goal[:2], rtol=0.0, atol=1e-9)
    # Arc length is at least the sum of the chords, and the samples are not sparse.
    assert gaps.sum() <= rs.length_m + 1e-9
    assert len(poses) >= math.ceil(rs.length_m / limit)


@pytest.mark.parametrize("goal", GOALS)
def test_reverse_column_follows_the_gears(goal: tuple[float, float, float]) -> None:
    rs = kinopath.reeds_shepp(ORIGIN, goal, RADIUS, step_m=0.01)
    reverse = rs.poses[:, 3]
    assert set(np.unique(reverse)) <= {0.0, 1.0}
    assert _gear_runs(reverse) == _word_gears(rs.word)
    if "-" not in rs.word:
        assert np.all(reverse == 0.0)
    if "+" not in rs.word:
        assert np.all(reverse == 1.0)


def test_mixed_gears_are_covered() -> None:
    words = [kinopath.reeds_shepp(ORIGIN, g, RADIUS).word for g in GOALS]
    assert any("+" in w and "-" in w for w in words), words


@pytest.mark.parametrize(("goal", "word", "length"), [((-4.0, 0.0, 0.0), "S-", 4.0), ((10.0, 0.0, 0.0), "S+", 10.0)])
def test_straight_lines(goal: tuple[float, float, float], word: str, length: float) -> None:
    rs = kinopath.reeds_shepp(ORIGIN, goal, RADIUS)
    assert rs.word == word
    assert rs.length_m == pytest.approx(length, rel=1e-12)
    np.testing.assert_allclose(rs.lengths, [length], rtol=1e-12)
    np.testing.assert_allclose(rs.poses[:, 1:3], 0.0, atol=1e-12)
    assert np.all(rs.poses[:, 3] == (1.0 if word.endswith("-") else 0.0))


def _random_pairs(n: int, seed: int = 11) -> np.ndarray:
    rng = np.random.default_rng(seed)
    pairs = rng.uniform(-10.0, 10.0, size=(n, 6))
    pairs[:, [2, 5]] = rng.uniform(-math.pi, math.pi, size=(n, 2))
    return pairs


def test_symmetric() -> None:
    for pair in _random_pairs(8):
        a, b = pair[:3], pair[3:]
        there = kinopath.reeds_shepp(a, b, RADIUS).length_m
        back = kinopath.reeds_shepp(b, a, RADIUS).length_m
        assert there == pytest.approx(back, abs=1e-9)


@pytest.mark.parametrize("goal", GOALS)
def test_word_matches_cli(cli: Path, goal: tuple[float, float, float]) -> None:
    args = [str(v) for v in (*ORIGIN, *goal)]
    out = subprocess.run(
        [str(cli), "reeds-shepp", "--radius", str(RADIUS), "--", *args], check=True, capture_output=True, text=True
    ).stdout
    words = re.findall(r"^word\s+(\S+)", out, flags=re.MULTILINE)
    assert words, out
    assert kinopath.reeds_shepp(ORIGIN, goal, RADIUS).word == words[0]


def test_lengths_match_cli(cli: Path) -> None:
    pairs = _random_pairs(20, seed=5)
    lines = "".join(" ".join(repr(float(v)) for v in pair) + "\n" for pair in pairs)
    out = subprocess.run(
        [str(cli), "reeds-shepp", "--radius", str(RADIUS)], input=lines, check=True, capture_output=True, text=True
    ).stdout
    expected = [float(line) for line in out.split()]
    assert len(expected) == len(pairs)
    got = [kinopath.reeds_shepp(pair[:3], pair[3:], RADIUS).length_m for pair in pairs]
    np.testing.assert_allclose(got, expected, rtol=0.0, atol=1e-9)
