"""Benchmark: multi-task co-design on arm3 (paper settings), each run a whole fresh process.

    python bench/bench_codesign.py --tasks 5 20 50 --points 35 --repeats 3 [--solver ipopt]
        [--friction-model conservative|paper|efficiency]
        [--method monolithic|decomposed|auto] [--workers N] [--robot arm6]

Prints, per task count, the median over repeats of wall time (process start to result, NLP
construction included), solver iterations (outer ones for the decomposed method, with the last
repeat's inner iterations beside them), time inside the solver itself and time in function
evaluations, plus the machine it ran on, and the last repeat's status, objective (the solver's,
unscaled) and design. `--solver fatrop` (default) is the stage chain
(`codesign.solvers.fatrop.builder`), `--solver ipopt` the sparse NLP
(`codesign.solvers.ipopt.builder`).

fatrop's stage functions are compiled to C once per machine and cached (`codesign.solvers.native`);
`--cold-cache` gives every run an empty cache, so each pays that compilation too.
`--friction-model` sets the session's `catalogue.friction_model` (default: the session's).
`--method` sets `solver.codesign_method` (default: monolithic); the decomposed method runs its
task solves on a pool of `--workers` (default: one per core; 1 = this process), this process
one of them (`WorkerPool(participate=True)`, the pool for a caller with nothing else to do: it
saves a worker's start, 0.5-0.6 s of the first outer iteration at 50 tasks). The batch run's
pool does not participate: its own core solves the comparison's cases meanwhile.
`--robot arm6` puts the session on the bundled 6-DoF arm (payload frame `payload`).
`--one N` runs a single solve and prints JSON (that is what each child process does).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

from machine_info import cpu_model


def run_one(
    tasks: int,
    points: int,
    lifted: bool,
    solver_name: str,
    seed: int | None,
    threads: int | None = None,
    friction_model: str | None = None,
    method: str = "monolithic",
    workers: int | None = None,
    robot: str | None = None,
) -> dict[str, object]:
    """One co-design in this process; returns its timings and outcome."""
    started, started_cpu = time.perf_counter(), time.process_time()
    import dataclasses

    from codesign.parallel import WorkerPool
    from codesign.solvers.solve import solve_problem
    from sessions import default_session, with_overrides
    from sessions.runs.inputs import problem_inputs

    spec = default_session()
    if robot is not None:
        from codesign.model.bundled import resolve_robot_source

        urdf = dataclasses.replace(spec.robot, urdf=robot, urdf_path=resolve_robot_source(robot))
        spec = dataclasses.replace(spec, robot=urdf)
    spec = with_overrides(spec, tasks=tasks, points=points, seed=seed)
    if friction_model is not None:
        catalogue = dataclasses.replace(spec.catalogue, friction_model=friction_model)
        spec = dataclasses.replace(spec, catalogue=catalogue)
    inputs = problem_inputs(spec)
    solver = dataclasses.replace(
        inputs.setup.solver, lift_shared=lifted, codesign_solver=solver_name, codesign_method=method
    )
    if threads is not None:
        solver = dataclasses.replace(solver, evaluation_threads=threads)
    setup = dataclasses.replace(inputs.setup, solver=solver)
    with WorkerPool(workers, participate=True) as pool:
        result = solve_problem(dataclasses.replace(inputs.problem, setup=setup), pool=pool)
    assert result.design is not None
    return {
        "tasks": tasks,
        "status": result.status.value,
        "iterations": result.iterations,
        "objective": result.objective,
        "wall_s": time.perf_counter() - started,
        "cpu_s": time.process_time() - started_cpu,
        "ipopt_s": result.solver_time,
        "evaluation_s": result.evaluation_time,
        "mean_energy_J": result.mean_energy,
        "mean_duration_s": result.mean_duration,
        "motor_mass_kg": result.design.motor_mass.round(3).tolist(),
        "gear_ratio": result.design.gear_ratio.round(2).tolist(),
        "max_dynamics_residual": result.max_dynamics_residual,
        "return_code": result.return_code,
    }


def machine() -> str:
    """Cores and CPU model of this machine."""
    return f"{os.cpu_count()} cores, {cpu_model()}, Python {platform.python_version()}"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, nargs="+", default=[5, 20, 50])
    parser.add_argument("--points", type=int, default=35)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--plain", action="store_true", help="ipopt: no per-interval copies")
    parser.add_argument("--solver", choices=("fatrop", "ipopt"), default="fatrop")
    parser.add_argument("--cold-cache", action="store_true", help="an empty C cache per run")
    parser.add_argument("--seed", type=int, help="task seed (default: the session's, 7)")
    parser.add_argument("--threads", type=int, help="fatrop evaluation threads (default: option)")
    parser.add_argument(
        "--friction-model",
        choices=("conservative", "paper", "efficiency"),
        help="catalogue.friction_model (default: the session's)",
    )
    parser.add_argument(
        "--method", choices=("monolithic", "decomposed", "auto"), default="monolithic"
    )
    parser.add_argument("--workers", type=int, help="decomposed: pool size (default: cores)")
    parser.add_argument("--robot", help="a bundled robot instead of the session's (arm6)")
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one is not None:
        result = run_one(
            args.one,
            args.points,
            not args.plain,
            args.solver,
            args.seed,
            args.threads,
            args.friction_model,
            args.method,
            args.workers,
            args.robot,
        )
        print(json.dumps(result))
        return
    layout = "stage chain" if args.solver == "fatrop" else ("plain" if args.plain else "lifted")
    cache = "empty per run" if args.cold_cache else "warm"
    print(
        f"machine: {machine()}; N_p = {args.points}; solver: {args.solver} ({layout}); "
        f"C cache: {cache}; task seed: {args.seed if args.seed is not None else 'session'}; "
        f"friction model: {args.friction_model or 'session'}; method: {args.method}; "
        f"workers: {args.workers or 'cores'}; robot: {args.robot or 'session'}"
    )
    print(
        f"{'N_t':>4} {'wall s':>8} {'cpu s':>7} {'iters':>6} {'inner':>7} {'solver s':>8} "
        f"{'eval s':>7}  status, objective, design"
    )
    for tasks in args.tasks:
        runs = [_child(tasks, args) for _ in range(args.repeats)]
        median = {
            key: statistics.median(run[key] for run in runs)
            for key in ("wall_s", "cpu_s", "iterations", "ipopt_s", "evaluation_s")
        }
        last = runs[-1]
        print(
            f"{tasks:>4} {median['wall_s']:>8.1f} {median['cpu_s']:>7.1f} "
            f"{median['iterations']:>6.0f} {_inner(last):>7} "
            f"{median['ipopt_s']:>8.1f} {median['evaluation_s']:>7.1f}  {last['status']}, "
            f"f={last['objective']:.3f} m={last['motor_mass_kg']} n={last['gear_ratio']}",
            flush=True,
        )


def _inner(run: dict) -> str:
    """The decomposed method's inner iterations (from its return code), "-" otherwise."""
    found = re.search(r"\((\d+) inner iterations\)", str(run["return_code"]))
    return found.group(1) if found else "-"


def _child(tasks: int, args: argparse.Namespace) -> dict:
    command = [sys.executable, __file__, "--one", str(tasks), "--points", str(args.points)]
    command += ["--solver", args.solver] + (["--plain"] if args.plain else [])
    command += ["--seed", str(args.seed)] if args.seed is not None else []
    command += ["--threads", str(args.threads)] if args.threads is not None else []
    command += ["--friction-model", args.friction_model] if args.friction_model else []
    command += ["--method", args.method] + (["--robot", args.robot] if args.robot else [])
    command += ["--workers", str(args.workers)] if args.workers else []
    with tempfile.TemporaryDirectory() as scratch:
        env = dict(os.environ)
        if args.cold_cache:
            env["CODESIGN_CACHE_DIR"] = scratch
        done = subprocess.run(command, capture_output=True, text=True, check=True, env=env)
    return json.loads(done.stdout.strip().splitlines()[-1])


if __name__ == "__main__":
    main()
