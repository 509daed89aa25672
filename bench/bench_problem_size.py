"""Calibration of `codesign.ocp.size`: peak memory and wall time of co-designs by size.

    python bench/bench_problem_size.py --robot arm3 --tasks 5 20 50 --points 12 35 70
    python bench/bench_problem_size.py --robot arm6 --tasks 20 --points 35
    python bench/bench_problem_size.py --solver ipopt --tasks 5 20 --points 12 35 --max-iter 30

Each size runs as a fresh child process (`--one`): load the bundled arm3 session with the robot,
N_t and N_p replaced, and solve its co-design. The parent reads the child's peak resident set
(`os.wait4`'s ru_maxrss) and its wall time, then prints one row per size, the least-squares fits
`peak = a + b * N_t * N_p` and `wall = c0 + c1 x + c2 x^2` (x = N_t * N_p) per robot and solver,
and the estimate `codesign.ocp.size` gives for the
same size, so the module's coefficients can be checked against a fresh measurement.
`--max-iter` caps the iterations: memory peaks in the first ones (the solver allocates its work
space before iterating), so a capped run measures memory at a fraction of the time. `--rows
FILE` prints the table and fits again from the JSON rows a run printed on stderr.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time

import numpy as np
from machine_info import cpu_model


def run_one(robot: str, tasks: int, points: int, solver: str, max_iter: int | None) -> dict:
    """One co-design in this process; returns its outcome (the parent adds memory and time)."""
    from codesign.model.bundled import BUNDLED_ROBOTS_DIR
    from codesign.solvers.solve import solve_problem
    from sessions import default_session, with_overrides
    from sessions.runs.inputs import problem_inputs

    spec = with_overrides(default_session(), tasks=tasks, points=points)
    robot_spec = dataclasses.replace(
        spec.robot, urdf=robot, urdf_path=BUNDLED_ROBOTS_DIR / f"{robot}.urdf"
    )
    solver_spec = dataclasses.replace(
        spec.solver, codesign_solver=solver, max_iter=max_iter or spec.solver.max_iter
    )
    spec = dataclasses.replace(spec, robot=robot_spec, solver=solver_spec)
    inputs = problem_inputs(spec)
    result = solve_problem(inputs.problem)
    return {"nv": inputs.robot.nv, "status": result.status.value, "iterations": result.iterations}


def measure(robot: str, tasks: int, points: int, solver: str, max_iter: int | None) -> dict:
    """Run one size in a child process; its row with peak RSS (bytes) and wall time (s)."""
    command = [sys.executable, __file__, "--one", robot, str(tasks), str(points), solver]
    command.append(str(max_iter or 0))
    started = time.perf_counter()
    child = subprocess.Popen(command, stdout=subprocess.PIPE, text=True)
    assert child.stdout is not None
    output = child.stdout.read()
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - started
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise SystemExit(f"child failed for {robot} N_t={tasks} N_p={points} {solver}")
    row = json.loads(output.strip().splitlines()[-1])
    row.update(
        robot=robot,
        solver=solver,
        tasks=tasks,
        points=points,
        max_iter=max_iter,
        peak_bytes=usage.ru_maxrss * 1024,  # Linux reports KiB
        wall_s=wall,
    )
    return row


def fit_memory(rows: list[dict]) -> tuple[float, float]:
    """Least-squares (a, b) of peak_bytes = a + b * N_t * N_p (one robot and solver)."""
    x = np.array([r["tasks"] * r["points"] for r in rows], dtype=float)
    y = np.array([r["peak_bytes"] for r in rows], dtype=float)
    (a, b), *_ = np.linalg.lstsq(np.column_stack([np.ones_like(x), x]), y, rcond=None)
    return float(a), float(b)


def fit_time(rows: list[dict]) -> tuple[float, float, float]:
    """Relative least-squares (c0, c1, c2) of wall_s = c0 + c1 x + c2 x^2, x = N_t * N_p."""
    x = np.array([r["tasks"] * r["points"] for r in rows], dtype=float)
    t = np.array([r["wall_s"] for r in rows], dtype=float)
    design = np.column_stack([np.ones_like(x), x, x**2]) / t[:, None]
    (c0, c1, c2), *_ = np.linalg.lstsq(design, np.ones_like(t), rcond=None)
    return float(c0), float(c1), float(c2)


def print_rows(rows: list[dict]) -> None:
    from codesign.ocp.size import ProblemSize, estimate_size

    print(
        "| robot | nv | solver | N_t | N_p | iterations | status | peak MB | wall s "
        "| estimate MB | estimate s |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        size = ProblemSize(r["tasks"], r["points"], r["nv"], r["solver"])
        guess = estimate_size(size)
        print(
            f"| {r['robot']} | {r['nv']} | {r['solver']} | {r['tasks']} | {r['points']} "
            f"| {r['iterations']} | {r['status']} | {r['peak_bytes'] / 1e6:.0f} "
            f"| {r['wall_s']:.1f} | {guess.memory / 1e6:.0f} | {guess.wall_time:.0f} |"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default="arm3")
    parser.add_argument("--tasks", type=int, nargs="+", default=[5, 20, 50])
    parser.add_argument("--points", type=int, nargs="+", default=[12, 35, 70])
    parser.add_argument("--solver", choices=["fatrop", "ipopt"], default="fatrop")
    parser.add_argument("--max-iter", type=int, default=None)
    parser.add_argument("--one", nargs=5, metavar=("ROBOT", "N_T", "N_P", "SOLVER", "MAX_ITER"))
    parser.add_argument("--rows", help="print the table and fits of rows saved from stderr")
    args = parser.parse_args()
    if args.rows:
        with open(args.rows, encoding="utf-8") as saved:
            report([json.loads(line) for line in saved if line.startswith("{")])
        return
    if args.one:
        robot, tasks, points, solver, max_iter = args.one
        row = run_one(robot, int(tasks), int(points), solver, int(max_iter) or None)
        print(json.dumps(row))
        return
    print(f"# {os.cpu_count()} cores, {cpu_model()}")
    rows = []
    for tasks in args.tasks:
        for points in args.points:
            rows.append(measure(args.robot, tasks, points, args.solver, args.max_iter))
            print(json.dumps(rows[-1]), file=sys.stderr, flush=True)
    report(rows)


def report(rows: list[dict]) -> None:
    """The table, and per robot and solver the fits of memory and time on N_t * N_p."""
    print_rows(rows)
    for robot, solver in sorted({(r["robot"], r["solver"]) for r in rows}):
        group = [r for r in rows if (r["robot"], r["solver"]) == (robot, solver)]
        if len({r["tasks"] * r["points"] for r in group}) < 2:
            continue
        a, b = fit_memory(group)
        print(f"{robot} {solver}: peak = {a / 1e6:.0f} MB + {b / 1e3:.1f} kB * N_t * N_p")
        if len(group) >= 3 and all(r["max_iter"] is None for r in group):
            c0, c1, c2 = fit_time(group)
            print(f"{robot} {solver}: wall = {c0:.3g} + {c1:.3g} x + {c2:.3g} x^2 s, x = N_t N_p")


if __name__ == "__main__":
    main()
