"""Benchmark: speed-up of a study with 1 vs 2 local workers, each run a whole fresh process.

    python bench/bench_studies.py --points 10 --tasks 5 --repeats 3 [--reuse]

Runs a `--points`-value w_t sweep (log-spaced 1e-1 .. 1e4) of the bundled session cut to
`--tasks` tasks, with 1 and then 2 worker processes, and prints the median wall time of each and
the speed-up. `--reuse` times, in each child, a second study on the pool the first one started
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


def run_one(workers: int, points: int, tasks: int, *, reuse: bool = False) -> dict[str, float]:
    """One study in this process (`reuse`: a second one on the first one's worker pool, timed
    alone, as a long-lived front end runs its studies)."""
    started = time.perf_counter()
    from sessions import default_session, with_overrides
    from sessions.runs.studies import StudyKind, run_study, study_pool

    spec = with_overrides(default_session(), tasks=tasks)
    values = tuple(float(v) for v in np.logspace(-1, 4, points))
    with study_pool(workers) as pool:  # the pool `run_study` opens itself
        if reuse:
            run_study(spec, StudyKind.W_T, values=values, pool=pool)
            started = time.perf_counter()
        result = run_study(spec, StudyKind.W_T, values=values, pool=pool)
    converged = sum(point.status == "converged" for point in result.points)
    return {"wall_s": time.perf_counter() - started, "converged": converged}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--points", type=int, default=10)
    parser.add_argument("--tasks", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument(
        "--reuse",
        action="store_true",
        help="time a second study on the first one's (already running) worker pool",
    )
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(run_one(args.one, args.points, args.tasks, reuse=args.reuse)))
        return
    medians = {}
    for workers in (1, 2):
        walls = []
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
            ]
            done = subprocess.run(command, capture_output=True, text=True, check=True)
            walls.append(json.loads(done.stdout.strip().splitlines()[-1])["wall_s"])
        medians[workers] = statistics.median(walls)
        print(
            f"{workers} worker(s): median {medians[workers]:.1f} s over {args.repeats} runs "
            f"({', '.join(f'{w:.1f}' for w in walls)})",
            flush=True,
        )
    print(
        f"speed-up 1 -> 2 workers: {medians[1] / medians[2]:.2f}x on {os.cpu_count()} cores "
        f"({args.points} points, {args.tasks} tasks each)"
    )


if __name__ == "__main__":
    main()
