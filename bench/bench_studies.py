"""Benchmark: speed-up of a study with 1 vs 2 local workers, each run a whole fresh process.

    python bench/bench_studies.py --points 10 --tasks 20 --repeats 3 [--workers 1,2]
        [--all-on-workers] [--reuse]

Runs a `--points`-value w_t sweep (log-spaced 1e-1 .. 1e4) of the bundled session cut to
`--tasks` tasks, with each `--workers` count in turn, and prints for each the median wall time
of the whole process (interpreter start to exit, as a user waits for `--batch --study`), the
study's own time inside it, the machine's load average as it ended, and the speed-up over the
first count. `--all-on-workers` solves every point on the workers with this process only
collecting (the app's study process); by default this process solves points beside them (the
batch CLI). `--reuse` times, in each child, a second study on the pool the first one started
(workers already up, solvers built), as a long-lived front end runs studies. `--one W` runs one
study and prints its wall time (what each child does).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np


def run_one(
    workers: int, points: int, tasks: int, *, reuse: bool = False, solve_here: bool = True
) -> dict[str, float]:
    """One study in this process (`reuse`: a second one on the first one's worker pool, timed
    alone, as a long-lived front end runs its studies)."""
    started = time.perf_counter()
    from sessions import default_session, with_overrides
    from sessions.runs.studies import StudyKind, run_study, study_pool

    spec = with_overrides(default_session(), tasks=tasks)
    values = tuple(float(v) for v in np.logspace(-1, 4, points))
    with study_pool(workers, solve_here=solve_here) as pool:  # the pool `run_study` opens
        if reuse:
            run_study(spec, StudyKind.W_T, values=values, pool=pool)
            started = time.perf_counter()
        result = run_study(spec, StudyKind.W_T, values=values, pool=pool)
    converged = sum(point.status == "converged" for point in result.points)
    costs = [point.mean_cost for point in result.points]
    return {"wall_s": time.perf_counter() - started, "converged": converged, "costs": costs}


def load_average() -> float:
    """The machine's 1-minute load average (the machine may be shared)."""
    return os.getloadavg()[0]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=10)
    parser.add_argument("--tasks", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--workers", default="1,2", help="comma-separated worker counts to time, first = base"
    )
    parser.add_argument(
        "--all-on-workers",
        action="store_true",
        help="every point on a worker, this process only collecting (the app's study process)",
    )
    parser.add_argument(
        "--reuse",
        action="store_true",
        help="time a second study on the first one's (already running) worker pool",
    )
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one is not None:
        measured = run_one(
            args.one,
            args.points,
            args.tasks,
            reuse=args.reuse,
            solve_here=not args.all_on_workers,
        )
        print(json.dumps(measured))
        return
    counts = [int(text) for text in args.workers.split(",")]
    medians: dict[int, float] = {}
    costs: dict[int, list[float]] = {}
    for workers in counts:
        walls, inside, loads = [], [], []
        for _ in range(args.repeats):
            command = [
                sys.executable,
                __file__,
                "--one",
                str(workers),
                "--points",
                str(args.points),
                "--tasks",
                str(args.tasks),
                *(["--reuse"] if args.reuse else []),
                *(["--all-on-workers"] if args.all_on_workers else []),
            ]
            started = time.perf_counter()
            done = subprocess.run(command, capture_output=True, text=True, check=True)
            walls.append(time.perf_counter() - started)
            loads.append(load_average())
            measured = json.loads(done.stdout.strip().splitlines()[-1])
            inside.append(measured["wall_s"])
            costs[workers] = measured["costs"]
        medians[workers] = statistics.median(walls)
        print(
            f"{workers} worker(s): median {medians[workers]:.1f} s whole process over "
            f"{args.repeats} runs ({', '.join(f'{w:.1f}' for w in walls)}; study alone "
            f"{', '.join(f'{w:.1f}' for w in inside)}; load "
            f"{', '.join(f'{x:.1f}' for x in loads)})",
            flush=True,
        )
    base = counts[0]
    for workers in counts[1:]:
        worst = max(
            abs(a - b) / max(abs(b), 1e-300)
            for a, b in zip(costs[workers], costs[base], strict=True)
        )
        print(
            f"speed-up {base} -> {workers} workers: {medians[base] / medians[workers]:.2f}x on "
            f"{os.cpu_count()} cores ({args.points} points, {args.tasks} tasks each; "
            f"{'all on workers' if args.all_on_workers else 'this process beside them'}); "
            f"largest relative difference in a point's mean cost: {worst:.1e}"
        )


if __name__ == "__main__":
    main()
