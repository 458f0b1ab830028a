"""The bindings' overhead on `parking`: Python wall time of `kinopath.plan` against the
Rust pipeline's own `timings["total"]`, per run.

    python crates/python/benches/overhead.py [RUNS] [--json [--samples]]

`cargo xtask python` runs it in blocks beside the pipeline run natively.

RUNS defaults to 21. With `--json` the JSON summary is printed on stdout and
the table on stderr. Nothing is asserted: the machine may be shared.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from time import perf_counter

import kinopath


def measure(runs: int) -> list[tuple[float, float]]:
    """(Python wall time, Rust total) of each of `runs` plans, s, after one warm-up."""
    sc = kinopath.load("parking")
    kinopath.plan(sc).raise_for_status()
    samples = []
    for _ in range(runs):
        t0 = perf_counter()
        plan = kinopath.plan(sc)
        t1 = perf_counter()
        samples.append((t1 - t0, plan.timings["total"]))
    return samples


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="?", type=int, default=21, help="timed runs (default 21)")
    parser.add_argument("--json", action="store_true", help="print a JSON summary on stdout")
    parser.add_argument("--samples", action="store_true", help="with --json, add every run's times")
    args = parser.parse_args(argv)
    if args.runs < 1:
        parser.error("runs must be at least 1")

    samples = measure(args.runs)
    python_s = [p for p, _ in samples]
    rust_s = [r for _, r in samples]
    python_median, rust_median = statistics.median(python_s), statistics.median(rust_s)
    summary = {
        "runs": args.runs,
        "python_median_s": python_median,
        "rust_median_s": rust_median,
        "ratio": python_median / rust_median if rust_median > 0 else float("nan"),
        "overhead_median_s": statistics.median(p - r for p, r in samples),
    }

    table = sys.stderr if args.json else sys.stdout
    print(f"kinopath {kinopath.__version__}: kinopath.plan(parking), {args.runs} runs", file=table)
    print(f"{'run':>4}  {'python ms':>10}  {'rust ms':>10}  {'overhead ms':>11}", file=table)
    for i, (p, r) in enumerate(samples, 1):
        print(f"{i:>4}  {p * 1e3:>10.3f}  {r * 1e3:>10.3f}  {(p - r) * 1e3:>11.3f}", file=table)
    print(
        f"{'med':>4}  {python_median * 1e3:>10.3f}  {rust_median * 1e3:>10.3f}  "
        f"{summary['overhead_median_s'] * 1e3:>11.3f}   ratio {summary['ratio']:.3f}",
        file=table,
    )
    if args.json:
        if args.samples:
            summary["python_s"], summary["rust_s"] = python_s, rust_s
        print(json.dumps(summary))
    return 0


if __name__ == "__main__":
    sys.exit(main())
