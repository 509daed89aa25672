"""Per-phase breakdown of one fatrop co-design on arm3, in a fresh process.

    python bench/bench_phases.py --tasks 50 [--points 35] [--seed S] [--threads N] [--json]

Wraps the solve's steps with timers (wall and this process's CPU time) and prints where the
time from process start to result goes:

- imports and session: Python, CasADi, Pinocchio, the session and its problem inputs;
- describe: the initial guess and scales (`codesign.solvers.description`);
- stage functions: the SX stage functions (`codesign.solvers.fatrop.stage_functions`);
- C code: code generation, hashing and loading (or compiling) the stage library;
- stage NLP: the MX graph of the whole NLP (`codesign.solvers.fatrop.stage_nlp`);
- solver set-up: CasADi's fatrop interface construction (`casadi.nlpsol`);
- saved solver: loading it from, or saving it to, the disk cache (`codesign.solvers.fatrop.saved`);
- start: the numeric problem and the start-point check;
- solver: split by fatrop's own statistics into evaluations (objective, constraints, gradient,
  Jacobian, Hessian), linear algebra (fatrop's `compute_sd_time`) and the rest of fatrop
  (line search, filter, bookkeeping);
- result: unpacking the solution and its numeric re-check (`codesign.ocp.assembly`).

Each run is one process (as the user's is); the phases are not exclusive of background load,
so CPU time is printed next to wall time.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
import time
from collections import defaultdict
from collections.abc import Callable
from typing import Any

_STARTED = time.perf_counter()
_STARTED_CPU = time.process_time()

PHASES = (
    "imports and session",
    "describe",
    "stage functions",
    "C code",
    "stage NLP",
    "solver set-up",
    "saved solver: load",
    "saved solver: save",
    "start",
    "solver: evaluations",
    "solver: linear algebra",
    "solver: rest of fatrop",
    "solver: outside fatrop",
    "result",
)


class Timers:
    """Accumulated (wall, cpu) seconds per phase name."""

    def __init__(self) -> None:
        self.wall: dict[str, float] = defaultdict(float)
        self.cpu: dict[str, float] = defaultdict(float)

    def wrap(self, owner: Any, name: str, phase: str) -> None:
        """Replace owner.name by a timed call of it (counted once when calls nest)."""
        original: Callable[..., Any] = getattr(owner, name)
        timers = self

        def timed(*args: Any, **kwargs: Any) -> Any:
            wall, cpu = time.perf_counter(), time.process_time()
            try:
                return original(*args, **kwargs)
            finally:
                timers.wall[phase] += time.perf_counter() - wall
                timers.cpu[phase] += time.process_time() - cpu

        setattr(owner, name, timed)


def run_one(tasks: int, points: int, seed: int | None, threads: int | None) -> dict[str, Any]:
    """One co-design in this process with timed phases; returns the phases and the outcome."""
    timers = Timers()
    import casadi as ca

    from codesign.solvers import template
    from codesign.solvers.fatrop import builder, chain, stage_nlp
    from codesign.solvers.solve import solve_problem
    from sessions import default_session, with_overrides
    from sessions.runs.inputs import problem_inputs

    spec = with_overrides(default_session(), tasks=tasks, points=points, seed=seed)
    inputs = problem_inputs(spec)
    problem = inputs.problem
    if threads is not None:
        solver = dataclasses.replace(problem.setup.solver, evaluation_threads=threads)
        problem = dataclasses.replace(
            problem, setup=dataclasses.replace(problem.setup, solver=solver)
        )
    timers.wall["imports and session"] = time.perf_counter() - _STARTED
    timers.cpu["imports and session"] = time.process_time() - _STARTED_CPU

    timers.wrap(template, "describe", "describe")
    timers.wrap(builder.StageCodesign, "stage_kinds", "stage functions")
    timers.wrap(chain, "compiled_library", "C code")
    timers.wrap(chain.saved, "load", "saved solver: load")
    timers.wrap(chain.saved, "save", "saved solver: save")
    timers.wrap(stage_nlp.StageNlp, "functions", "stage NLP")
    timers.wrap(chain.ca, "nlpsol", "solver set-up")
    timers.wrap(builder.StageCodesign, "numeric_problem", "start")
    timers.wrap(builder.StageCodesign, "check_start", "start")
    timers.wrap(template, "optimised_result", "result")
    solve_wall, solve_cpu = time.perf_counter(), time.process_time()
    result = solve_problem(problem)
    solve_wall, solve_cpu = time.perf_counter() - solve_wall, time.process_time() - solve_cpu
    del ca
    compiled = builder.StageCodesign.cache.values()[-1]
    stats = compiled.solver.stats().get("fatrop", {})
    evaluations = sum(v for k, v in stats.items() if k.startswith("eval_") and k.endswith("_time"))
    linear_algebra = float(stats.get("compute_sd_time", 0.0))
    fatrop_total = float(stats.get("time_total", 0.0))
    phases = dict(timers.wall)
    phases["solver: evaluations"] = evaluations
    phases["solver: linear algebra"] = linear_algebra
    phases["solver: rest of fatrop"] = fatrop_total - evaluations - linear_algebra
    accounted = sum(v for k, v in timers.wall.items() if k != "imports and session")
    # The solver call is what the solve spent outside the wrapped phases.
    phases["solver: outside fatrop"] = solve_wall - accounted - fatrop_total
    cpu = {k: timers.cpu.get(k, float("nan")) for k in PHASES}
    cpu["solver: outside fatrop"] = float("nan")
    # fatrop's statistics are wall times; the solver call's CPU time is what is left.
    solver_cpu = solve_cpu - sum(v for k, v in timers.cpu.items() if k != "imports and session")
    total_wall = time.perf_counter() - _STARTED
    return {
        "tasks": tasks,
        "iterations": result.iterations,
        "status": result.status.value,
        "wall_s": total_wall,
        "cpu_s": time.process_time() - _STARTED_CPU,
        "phases_wall_s": {k: phases.get(k, 0.0) for k in PHASES},
        "phases_cpu_s": cpu,
        "solver_cpu_s": solver_cpu,
        "evaluations_s": {
            k.removeprefix("eval_").removesuffix("_time"): v
            for k, v in stats.items()
            if k.startswith("eval_") and k.endswith("_time")
        },
        "motor_mass_kg": result.design.motor_mass.round(4).tolist() if result.design else None,
        "gear_ratio": result.design.gear_ratio.round(3).tolist() if result.design else None,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=50)
    parser.add_argument("--points", type=int, default=35)
    parser.add_argument("--seed", type=int)
    parser.add_argument("--threads", type=int, help="evaluation threads (default: the option's)")
    parser.add_argument("--json", action="store_true", help="print the raw JSON only")
    parser.add_argument("--one", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(run_one(args.tasks, args.points, args.seed, args.threads)))
        return
    command = [sys.executable, __file__, "--one", "--tasks", str(args.tasks)]
    command += ["--points", str(args.points)]
    command += ["--seed", str(args.seed)] if args.seed is not None else []
    command += ["--threads", str(args.threads)] if args.threads is not None else []
    started = time.perf_counter()
    done = subprocess.run(command, capture_output=True, text=True, check=True, env=os.environ)
    outer = time.perf_counter() - started
    run = json.loads(done.stdout.strip().splitlines()[-1])
    if args.json:
        print(json.dumps(run))
        return
    print(
        f"N_t = {run['tasks']}, N_p = {args.points}: {run['iterations']} iterations, "
        f"{run['status']}; process {outer:.2f} s wall (in-process {run['wall_s']:.2f} s, "
        f"CPU {run['cpu_s']:.2f} s)"
    )
    print(f"{'phase':<26} {'wall s':>7} {'cpu s':>7}")
    for phase in PHASES:
        cpu = run["phases_cpu_s"][phase]
        cpu_text = f"{cpu:>7.2f}" if cpu == cpu else f"{'':>7}"
        print(f"{phase:<26} {run['phases_wall_s'][phase]:>7.2f} {cpu_text}")
    print(f"{'solver call, CPU':<26} {'':>7} {run['solver_cpu_s']:>7.2f}")
    evaluations = ", ".join(f"{k} {v:.2f}" for k, v in run["evaluations_s"].items())
    print(f"evaluations by function (s): {evaluations}")
    print(f"design: m={run['motor_mass_kg']} n={run['gear_ratio']}")


if __name__ == "__main__":
    main()
