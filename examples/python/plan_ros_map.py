"""Plan on a ROS `map_server` map from Python and draw the result.

The Python twin of `crates/kinopath/examples/ros_map.rs`: the TPCAP car up the
west aisle of `fixtures/ros/warehouse.yaml` and down the east one (the poses of
`fixtures/ros/warehouse.ron`). Writes a PNG (default `out/example-python/plan.png`
under the repository, or the path given as the first argument) and prints one
summary line; exits with 1 when no path is found.

    python examples/python/plan_ros_map.py [OUT.png]
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

import kinopath  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
MAP = REPO / "fixtures" / "ros" / "warehouse.yaml"
START = (2.5, 7.0, math.pi / 2)
GOAL = (21.5, 7.0, -math.pi / 2)
VEHICLE = "tpcap"
FOOTPRINT_EVERY_M = 2.0


def runs_by_gear(path: np.ndarray) -> list[tuple[bool, np.ndarray]]:
    """Splits an N × ≥4 path into runs of one gear. `reverse` on a pose is the gear
    driven into it, so each run starts at the pose before its first one."""
    reverse = path[:, 3] != 0.0
    changes = np.flatnonzero(reverse[1:] != reverse[:-1]) + 1
    bounds = [0, *changes.tolist(), len(path)]
    return [(bool(reverse[a]), path[max(a - 1, 0) : b]) for a, b in zip(bounds, bounds[1:])]


def footprint_poses(path: np.ndarray, every_m: float) -> np.ndarray:
    """The poses of `path` about every `every_m` metres along it, and its last one."""
    s = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(path[:, 0]), np.diff(path[:, 1])))])
    marks = np.arange(0.0, s[-1], every_m)
    picked = np.unique(np.append(np.searchsorted(s, marks), len(path) - 1))
    return path[picked]


def draw(sc: kinopath.Scenario, field: kinopath.Field, plan: kinopath.Plan, out: Path) -> None:
    occ = sc.occupancy
    (x0, y0), res = sc.origin, sc.resolution
    rows, cols = occ.shape
    extent = (x0, x0 + cols * res, y0, y0 + rows * res)

    fig, ax = plt.subplots(figsize=(10, 10 * rows / cols + 0.5), dpi=120)
    ax.imshow(occ, cmap="gray_r", origin="lower", extent=extent, interpolation="nearest")
    values = np.ma.masked_where(occ | (field.values <= 0.0), field.values)
    image = ax.imshow(values, cmap="viridis", alpha=0.45, origin="lower", extent=extent, vmin=0.0, vmax=1.0)
    fig.colorbar(image, ax=ax, shrink=0.7, label="Voronoi field ρ_V")
    iy, ix = np.nonzero(field.gvd)
    ax.scatter(x0 + (ix + 0.5) * res, y0 + (iy + 0.5) * res, s=0.3, c="white", marker="s", label="GVD")

    if plan.found:
        ax.plot(plan.path[:, 0], plan.path[:, 1], "--", color="0.3", lw=1.0, label="search path")
        for i, (reverse, run) in enumerate(runs_by_gear(plan.smoothed)):
            colour, gear = ("tab:orange", "reverse") if reverse else ("tab:blue", "forward")
            ax.plot(run[:, 0], run[:, 1], "-", color=colour, lw=2.0, label=f"smoothed, {gear}" if i < 2 else None)
        for corners in sc.vehicle.footprints(footprint_poses(plan.smoothed, FOOTPRINT_EVERY_M)):
            ax.add_patch(Polygon(corners, closed=True, fill=False, ec="tab:red", lw=0.6, alpha=0.8))

    for (x, y, theta), marker, name in ((sc.start, "o", "start"), (sc.goal, "*", "goal")):
        ax.plot(x, y, marker, color="tab:green", ms=10, label=name)
        ax.annotate("", xy=(x + math.cos(theta), y + math.sin(theta)), xytext=(x, y),
                    arrowprops={"arrowstyle": "->", "color": "tab:green"})

    ax.set(xlim=extent[:2], ylim=extent[2:], aspect="equal", xlabel="x (m)", ylabel="y (m)")
    ax.set_title(f"{sc.name}: {plan.status}")
    ax.legend(loc="upper right", fontsize="small", framealpha=0.8)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str]) -> int:
    out = Path(argv[1]) if len(argv) > 1 else REPO / "out" / "example-python" / "plan.png"
    sc = kinopath.load(MAP, start=START, goal=GOAL, vehicle=VEHICLE)
    planner = kinopath.Planner.from_scenario(sc)
    plan = planner.plan(sc.start, sc.goal)
    draw(sc, planner.field(), plan, out)

    length = f"{plan.length_m:.2f} m" if plan.length_m is not None else "-"
    print(
        f"{sc.name}: {plan.status}, length {length}, {len(plan.cusps)} cusps, "
        f"timings total {plan.timings['total'] * 1e3:.1f} ms "
        f"(field built once in {planner.field_time_s * 1e3:.1f} ms); wrote {out}"
    )
    return 0 if plan.found else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
