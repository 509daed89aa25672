"""Benchmark: the co-design started from Table I case 2's trajectories against the trapezoid start.

    python bench/bench_warm_start.py --tasks 20 50 --points 35 [--seed S] [--restart]

Case 2 (every task's trajectory optimised at the initial design, which the batch run computes
anyway) gives each task's q, v, a, tau_m and duration; the co-design then starts from them at the
initial design (`solve_problem(..., warm_start=case2)`). Each start runs in a fresh process (warm
C cache). Printed per N_t and start: iterations, co-design wall time, case 2's wall time (serial,
in process), objective, mean task cost, the design, the result's own residuals, and the relative
change of the objective, mean cost and design against the trapezoid start. `--restart` also
re-solves each end point from itself: a start that stays put (few iterations, same objective) is
a local optimum, not a point the solver left early.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np
from machine_info import cpu_model

STARTS = ("trapezoid", "trajectories")


def run_one(tasks: int, points: int, start: str, seed: int | None, restart: bool) -> dict:
    """One co-design from `start` in this process; its timings, outcome and design."""
    started = time.perf_counter()
    from codesign.solvers.solve import optimise_trajectories, solve_problem
    from sessions import default_session, with_overrides
    from sessions.runs.inputs import problem_inputs

    spec = with_overrides(default_session(), tasks=tasks, points=points, seed=seed)
    problem = problem_inputs(spec).problem
    warm, case2_wall = None, 0.0
    if start == "trajectories":
        initial = problem.initial_design
        case2_started = time.perf_counter()
        warm = optimise_trajectories(problem, problem.actuation.for_design(initial), design=initial)
        case2_wall = time.perf_counter() - case2_started
    codesign_started = time.perf_counter()
    result = solve_problem(problem, warm_start=warm)
    codesign_wall = time.perf_counter() - codesign_started
    assert result.design is not None
    row = {
        "status": result.status.value,
        "iterations": result.iterations,
        "codesign_s": codesign_wall,
        "case2_s": case2_wall,
        "process_s": time.perf_counter() - started,
        "objective": result.objective,
        "mean_cost": float(np.mean([task.cost for task in result.tasks])),
        "design": [*result.design.motor_mass.tolist(), *result.design.gear_ratio.tolist()],
        "dynamics_residual": result.max_dynamics_residual,
        "constraint_violation": result.max_constraint_violation,
        "task_cost": [task.cost for task in result.tasks],
    }
    if restart:
        again = solve_problem(problem, warm_start=result)
        row["restart"] = {"iterations": again.iterations, "objective": again.objective}
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, nargs="+", default=[20, 50])
    parser.add_argument("--points", type=int, default=35)
    parser.add_argument("--seed", type=int, help="task seed (default: the session's)")
    parser.add_argument("--restart", action="store_true", help="re-solve each end point")
    parser.add_argument("--one", nargs=2, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one is not None:
        row = run_one(int(args.one[0]), args.points, args.one[1], args.seed, args.restart)
        print(json.dumps(row))
        return
    print(
        f"machine: {os.cpu_count()} cores, {cpu_model()}, Python {platform.python_version()}; "
        f"N_p = {args.points}; task seed: {args.seed if args.seed is not None else 'session'}"
    )
    for tasks in args.tasks:
        rows = {start: _child(tasks, start, args) for start in STARTS}
        base = rows["trapezoid"]
        for start, row in rows.items():
            print(_line(tasks, start, row, base), flush=True)
        print(_task_changes(base, rows["trajectories"]))


def _line(tasks: int, start: str, row: dict, base: dict) -> str:
    design = np.array(row["design"])
    change = np.abs(design / np.array(base["design"]) - 1.0).max()
    text = (
        f"N_t {tasks:>3} {start:<12} {row['status']} {row['iterations']:>4} it, "
        f"co-design {row['codesign_s']:5.1f} s (+ case 2 {row['case2_s']:4.1f} s), "
        f"objective {row['objective']:.4f} ({_rel(row, base, 'objective')}), "
        f"mean cost {row['mean_cost']:.4f} ({_rel(row, base, 'mean_cost')}), "
        f"design {[round(x, 4) for x in row['design']]} (max {100 * change:.2f} %), "
        f"residuals {row['dynamics_residual']:.1e} / {row['constraint_violation']:.1e}"
    )
    if "restart" in row:
        again = row["restart"]
        text += f"; restarted: {again['iterations']} it, objective {again['objective']:.4f}"
    return text


def _rel(row: dict, base: dict, key: str) -> str:
    return f"{100 * (row[key] / base[key] - 1.0):+.3f} %"


def _task_changes(base: dict, other: dict) -> str:
    """The tasks whose cost moved by more than 1 % between the two starts."""
    change = np.array(other["task_cost"]) / np.array(base["task_cost"]) - 1.0
    moved = [f"{i}: {100 * change[i]:+.2f} %" for i in np.flatnonzero(np.abs(change) > 0.01)]
    median = 100 * float(np.median(np.abs(change)))
    listed = ", ".join(moved) or "none"
    return f"    task costs moved > 1 %: {listed}; median |change| {median:.3f} %"


def _child(tasks: int, start: str, args: argparse.Namespace) -> dict:
    command = [sys.executable, __file__, "--one", str(tasks), start, "--points", str(args.points)]
    command += ["--seed", str(args.seed)] if args.seed is not None else []
    command += ["--restart"] if args.restart else []
    done = subprocess.run(command, capture_output=True, text=True, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


if __name__ == "__main__":
    main()
