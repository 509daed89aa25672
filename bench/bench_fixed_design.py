"""Whole-process benchmark of the fixed-design trajectory optimisations, fatrop against IPOPT.

On the default session (arm3, 50 tasks, N_p 35) it times `optimise_trajectories` task by task in
this process for two cases and both `SolverOptions.fixed_design_solver` values:

- Table I case 2: the paper's initial design, from the trapezoids, unrated;
- a selection unit: a catalogue design with its drive ratings, warm-started from the co-design
  with the motion moved to its gear ratios (`rescaled_warm_start`), as selection solves it;
- the simulate stage's finer-grid check: the same parts and ratings on 2 (N_p - 1) + 1 points,
  warm-started from the selection unit's solution (fatrop's, for both solvers).

Each timed run follows one untimed solve (the solver is built or loaded, the C compiled)::

    python bench/bench_fixed_design.py --codesign /tmp/codesign.pkl --repeats 3

`--codesign` names a pickled co-design result to use (solved and written there when missing).
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import pickle
import platform
import statistics
import time
from pathlib import Path

from machine_info import cpu_model

from codesign.model.actuation import discrete_actuator
from codesign.model.ratings import DriveRatings
from codesign.ocp.results import SolveResult
from codesign.selection.reoptimise import rescaled_warm_start
from codesign.solvers.solve import optimise_trajectories, solve_problem
from sessions import default_session
from sessions.runs.inputs import problem_inputs

PARTS = (("597974", "223081"), ("597974", "223084"), ("251601", "203120"))
"""The default run's selection winner, (motor, gearhead) per joint."""


def parse_args() -> argparse.Namespace:
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--codesign", type=Path, default=None, help="pickled co-design result")
    parser.add_argument("--tasks", type=int, default=50, help="first N tasks of the session")
    parser.add_argument("--repeats", type=int, default=3, help="timed runs per case and solver")
    parser.add_argument("--solvers", default="fatrop,ipopt", help="comma-separated")
    return parser.parse_args()


def codesign_result(inputs, path: Path | None) -> SolveResult:
    """The default session's co-design: loaded from `path`, else solved (and saved there)."""
    if path is not None and path.exists():
        return pickle.loads(path.read_bytes())
    result = solve_problem(inputs.problem)
    if path is not None:
        path.write_bytes(pickle.dumps(result))
    return result


def main() -> None:
    """Time both cases on every solver asked for."""
    args = parse_args()
    print(f"machine: nproc {os.cpu_count()}, CPU {cpu_model()}, Python {platform.python_version()}")
    inputs = problem_inputs(default_session())
    tasks = inputs.tasks[: args.tasks]
    codesign = codesign_result(inputs, args.codesign)
    motors = {m.part_number: m for m in inputs.catalogue.motors}
    gearheads = {g.part_number: g for g in inputs.catalogue.gearheads}
    pairs = [(motors[m], gearheads[g]) for m, g in PARTS]
    parts = [discrete_actuator(m, g, inputs.friction) for m, g in pairs]
    ratings = [DriveRatings.of_parts(m, g) for m, g in pairs]
    warm = rescaled_warm_start(codesign, [float(a.gear_ratio) for a in parts])
    warm = dataclasses.replace(warm, tasks=warm.tasks[: args.tasks])
    baseline = inputs.actuation.for_design(inputs.problem.initial_design)
    points = inputs.setup.transcription.points
    fine = 2 * (points - 1) + 1
    cases = {
        "Table I case 2 (initial design, trapezoid start)": (baseline, None, None, points),
        "selection unit (winner's parts, rated, warm start)": (parts, ratings, warm, points),
        f"finer-grid check (same, N_p {fine}, warm start)": (parts, ratings, None, fine),
    }
    print(f"{len(tasks)} tasks, N_p {points}, one NLP per task")
    unit_result = None
    for label, (actuators, rated, start, grid) in cases.items():
        print(label)
        start = start if grid == points else unit_result
        for solver in args.solvers.split(","):
            options = dataclasses.replace(inputs.setup.solver, fixed_design_solver=solver)
            transcription = dataclasses.replace(inputs.setup.transcription, points=grid)
            setup = dataclasses.replace(inputs.setup, solver=options, transcription=transcription)

            def run(count: int, setup=setup, actuators=actuators, rated=rated, start=start):
                part = (
                    None if start is None else dataclasses.replace(start, tasks=start.tasks[:count])
                )
                return optimise_trajectories(
                    dataclasses.replace(inputs.problem, setup=setup), actuators,
                    tasks=tasks[:count], ratings=rated, warm_start=part,
                )  # fmt: skip

            run(1)  # build or load the solver
            walls, cpus = [], []
            for _ in range(args.repeats):
                wall, cpu = time.perf_counter(), time.process_time()
                result = run(len(tasks))
                walls.append(time.perf_counter() - wall)
                cpus.append(time.process_time() - cpu)
            cpu = statistics.median(cpus)
            if solver == "fatrop" and start is warm:
                unit_result = result
            failed = sum(1 for w in result.warnings if "solved again with IPOPT" in w)
            print(
                f"  {solver:6s}: wall {statistics.median(walls):6.2f} s, CPU {cpu:6.2f} s, "
                f"{result.iterations:5d} iterations, {1000 * cpu / result.iterations:5.2f} ms "
                f"CPU per iteration, status {result.status.name}, total cost "
                f"{result.total_cost:.4f}, fatrop failures retried on IPOPT {failed}"
            )


if __name__ == "__main__":
    main()
