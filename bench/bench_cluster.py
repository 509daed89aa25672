"""Benchmark: the decomposed co-design on a Dask LocalCluster over loopback (issue 23).

Each worker process holds one share of the tasks as a Dask actor; per outer iteration only
gamma goes out and (V_i, gradient, Hessian) per task comes back. Reported per worker count:
wall time, outer and inner iterations, the median time of an outer iteration after the first
(the first solves every task cold), and the Dask round trip of an empty actor call. From them,
the time of an outer iteration on W workers is predicted as

    t(W) = ceil(N_t / W) * c + r,     c = the measured cost of one task's solve and sensitivity,

with r the measured round trip (larger clusters: the round trip measured here, a lower bound).

    python bench/bench_cluster.py [--tasks 1000] [--points 35] [--workers 2] [--probe 1]

`--probe W` also runs W workers for `--probe-iterations` outer iterations only (the per
iteration time without the full run); the full run goes to convergence.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import statistics
import time

from machine_info import cpu_model


class _Echo:
    """An empty actor: its calls measure the Dask round trip."""

    def ping(self, payload: object) -> object:
        return payload


def round_trip(client: object, calls: int = 20) -> float:
    """Median wall time of an actor call carrying a gamma-sized payload, s."""
    future = client.submit(_Echo, actor=True)  # type: ignore[attr-defined]
    actor = future.result()  # the future is held: the actor lives while it is
    times = []
    for _ in range(calls):
        started = time.perf_counter()
        actor.ping([0.0] * 12).result()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def run(tasks: int, points: int, workers: int, iterations: int | None) -> dict[str, object]:
    import dataclasses

    from dask.distributed import Client, LocalCluster

    from codesign.parallel import WorkerPool
    from codesign.solvers.decomposed.outer import OuterSettings
    from codesign.solvers.methods import Decomposed
    from sessions import default_session, with_overrides
    from sessions.runs.inputs import problem_inputs

    spec = with_overrides(default_session(), tasks=tasks, points=points)
    # The co-design alone: the session's selection (256 designs x N_t re-optimised) would be
    # refused as too much work at 1,000 tasks, and it does not run here.
    spec = dataclasses.replace(spec, selection=dataclasses.replace(spec.selection, max_designs=1))
    problem = problem_inputs(spec).problem
    settings = OuterSettings() if iterations is None else OuterSettings(max_iterations=iterations)
    method = Decomposed(settings)
    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as cluster,
        Client(cluster) as client,
    ):
        trip = round_trip(client)
        started = time.perf_counter()
        with WorkerPool(workers, cluster=cluster.scheduler_address) as pool:
            result = method.solve(problem, problem.initial_design, pool=pool)
        wall = time.perf_counter() - started
    log = result.iteration_log
    steps = [b.elapsed - a.elapsed for a, b in itertools.pairwise(log[1:])]
    per_iteration = statistics.median(steps) if steps else math.nan
    assert result.design is not None
    return {
        "workers": workers,
        "tasks": tasks,
        "wall_s": round(wall, 1),
        "first_iteration_s": round(log[0].elapsed, 1) if log else math.nan,
        "outer_iterations": result.iterations,
        "s_per_outer_iteration": round(per_iteration, 3),
        "task_cost_s": per_iteration * workers / tasks,
        "round_trip_s": trip,
        "objective": result.objective,
        "status": result.status.value,
        "return_code": result.return_code,
        "motor_mass_kg": result.design.motor_mass.round(3).tolist(),
        "gear_ratio": result.design.gear_ratio.round(2).tolist(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=1000)
    parser.add_argument("--points", type=int, default=35)
    parser.add_argument("--workers", type=int, default=2, help="the full run's workers")
    parser.add_argument("--probe", type=int, nargs="*", default=[1], help="probed workers")
    parser.add_argument("--probe-iterations", type=int, default=3)
    args = parser.parse_args()
    print(
        f"{os.cpu_count()} cores, {cpu_model()}; load {os.getloadavg()[0]:.1f}; "
        f"{args.tasks} tasks x {args.points} points; Dask LocalCluster over 127.0.0.1"
    )
    rows = [run(args.tasks, args.points, w, args.probe_iterations) for w in args.probe]
    rows.append(run(args.tasks, args.points, args.workers, None))
    for row in rows:
        print(json.dumps(row), flush=True)
    full = rows[-1]
    cost, trip = float(full["task_cost_s"]), float(full["round_trip_s"])
    print("\n| workers | s per outer iteration | how |\n|---|---|---|")
    measured = {int(r["workers"]): float(r["s_per_outer_iteration"]) for r in rows}
    for workers in sorted({*measured, 8, 32, 128}):
        if workers in measured:
            print(f"| {workers} | {measured[workers]:.2f} | measured |")
        else:
            predicted = math.ceil(args.tasks / workers) * cost + trip
            print(f"| {workers} | {predicted:.2f} | predicted: ceil(N/W) c + r |")
    print(
        f"\nc = {cost * 1e3:.1f} ms per task, r = {trip * 1e3:.1f} ms; machine load at end "
        f"{os.getloadavg()[0]:.1f}"
    )


if __name__ == "__main__":
    main()
