"""`Planner.plan` releases the GIL, and concurrent queries on one planner give the sequential answers.

No test asserts a duration: the GIL test only checks that another thread ran
while the native call was in progress.
"""

from __future__ import annotations

import threading
import time
from time import perf_counter
from typing import Any

import numpy as np
import pytest

import kinopath

RES = 0.05
N = 1500  # 75 m × 75 m
LANES = 8
# A serpentine: seven walls, open at alternate ends, so a query from the bottom lane to
# the top one drives some 600 m (about 0.4 s of planning and driving; the field is prebuilt).
LONG_QUERY = ((5.0, 4.5, 0.0), (70.0, 70.0, 0.0))
OTHER_QUERY = ((70.0, 4.5, np.pi), (5.0, 42.0, 0.0))
MIN_DURATION_S = 0.02


def _maze() -> np.ndarray:
    occ = np.zeros((N, N), dtype=bool)
    occ[:4, :] = occ[-4:, :] = True
    occ[:, :4] = occ[:, -4:] = True
    step = N // LANES
    for k in range(1, LANES):
        rows = slice(k * step - 2, k * step + 2)
        if k % 2:
            occ[rows, : N - 80] = True  # open at the east end
        else:
            occ[rows, 80:] = True  # open at the west end
    return occ


def _without_timings(plan: kinopath.Plan) -> dict[str, Any]:
    return {k: v for k, v in plan.to_dict().items() if k != "timings_s"}


@pytest.fixture(scope="module")
def planner() -> kinopath.Planner:
    return kinopath.Planner(_maze(), RES, vehicle="delivery_robot")


def test_gil_released_while_planning(planner: kinopath.Planner) -> None:
    stamps: list[float] = []
    started, done = threading.Event(), threading.Event()

    def ticker() -> None:
        started.set()
        while not done.is_set():
            stamps.append(perf_counter())
            time.sleep(1e-4)  # releases the GIL too; each stamp still needs it

    thread = threading.Thread(target=ticker, daemon=True)
    thread.start()
    assert started.wait(10.0)
    try:
        t0 = perf_counter()
        plan = planner.plan(*LONG_QUERY)
        t1 = perf_counter()
    finally:
        done.set()
        thread.join(10.0)

    if t1 - t0 < MIN_DURATION_S:
        pytest.fail(
            f"the query took only {(t1 - t0) * 1e3:.1f} ms (status {plan.status}): too short to tell "
            "whether the GIL was released; make LONG_QUERY longer"
        )
    # Only the middle half of the call counts: with the GIL held throughout, the ticker could
    # still run for a switch interval (5 ms) on either side of the native call.
    lo, hi = t0 + 0.25 * (t1 - t0), t0 + 0.75 * (t1 - t0)
    inside = [t for t in stamps if lo < t < hi]
    assert inside, (
        f"no other thread ran during the middle of a {(t1 - t0) * 1e3:.0f} ms plan(): the GIL was held"
    )


def test_concurrent_plans_match_sequential(planner: kinopath.Planner) -> None:
    queries = [LONG_QUERY, OTHER_QUERY]
    sequential = [_without_timings(planner.plan(*q)) for q in queries]
    assert sequential[0] != sequential[1]

    results: list[dict[str, Any] | None] = [None] * len(queries)
    errors: list[BaseException] = []
    barrier = threading.Barrier(len(queries))

    def run(i: int) -> None:
        try:
            barrier.wait(10.0)
            results[i] = _without_timings(planner.plan(*queries[i]))
        except BaseException as e:  # re-raised in the main thread below
            errors.append(e)

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(queries))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(120.0)
    assert not errors, errors
    assert results == sequential
