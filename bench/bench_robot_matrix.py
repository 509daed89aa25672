"""Benchmark: the public-arm matrix, a 2-task co-design per arm on fatrop and on IPOPT.

    python bench/bench_robot_matrix.py [--robots ur5 ...] [--timeout 120] [--cold-cache]
        [--markdown]

Each arm (`tests/robot_matrix.py`) is written as a session TOML a user would write (URDF path,
payload frame, `robot.lock_grippers = true`, generated tasks), loaded, and its symbolic RNEA
checked against `pin.rnea` on random states. Then every arm-solver cell runs the co-design in a
fresh process with a wall-clock limit: the cell shows process wall time in s (imports, NLP
construction and the solve) and solver iterations, or why there is no result ("timeout",
"crashed", or a solver status such as "infeasible"). fatrop's stage functions are compiled to C
once per robot and machine; that compile runs first, in its own process, and has its own column
("cached" when an earlier run built it), so the fatrop wall time is a warm-cache run.
`--markdown` prints the table as Markdown.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine_info import cpu_model

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # `tests.robot_matrix`

from tests.robot_matrix import MATRIX_BY_NAME, example_robot_data_dir, write_matrix_session

SOLVERS = ("fatrop", "ipopt")
RNEA_STATES = 25
COMPILE_LIMIT_S = 600.0
"""Wall-clock limit of the one-off C compile, s (it runs before the timed co-design)."""


def robots_dir() -> Path:
    """example-robot-data's robots folder, or exit with a one-line reason."""
    folder = example_robot_data_dir()
    if folder is None:
        sys.exit("error: example-robot-data is not installed (pip install example-robot-data)")
    return folder


def session_for(name: str, solver: str, folder: Path, args: argparse.Namespace) -> Path:
    return write_matrix_session(
        MATRIX_BY_NAME[name],
        folder,
        robots_dir=robots_dir(),
        tasks=args.tasks,
        seed=args.seed,
        points=args.points,
        payload_mass=args.payload_mass,
        solver=solver,
    )


def robot_facts(name: str, args: argparse.Namespace) -> dict[str, object]:
    """DoF, locked joints and the worst |symbolic RNEA - pin.rnea| over random states, N·m."""
    import numpy as np
    import pinocchio as pin

    from codesign.model.dynamics import inverse_dynamics_function
    from sessions import load_session
    from sessions.runs.inputs import load_session_robot

    with tempfile.TemporaryDirectory() as scratch:
        spec = load_session(session_for(name, "fatrop", Path(scratch), args))
    robot = load_session_robot(spec)
    torque = inverse_dynamics_function(robot)
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(RNEA_STATES):
        q = rng.uniform(-np.pi, np.pi, robot.nv)
        v, a = rng.uniform(-4.0, 4.0, robot.nv), rng.uniform(-20.0, 20.0, robot.nv)
        masses = rng.uniform(0.05, 1.5, robot.nv)
        model = robot.model_with_masses(masses, spec.robot.payload_mass)
        expected = pin.rnea(model, model.createData(), q, v, a)
        got = np.asarray(torque(q, v, a, masses, spec.robot.payload_mass)).ravel()
        worst = max(worst, float(np.max(np.abs(got - expected))))
    return {
        "dof": robot.nv,
        "locked": list(robot.locked_joints),
        "continuous": int(np.sum(~np.isfinite(robot.q_max))),
        "rnea_error": worst,
    }


def run_one(name: str, solver: str, args: argparse.Namespace) -> dict[str, object]:
    """One co-design of arm `name` on `solver` in this process; its outcome as a dict."""
    from codesign.solvers.solve import solve_problem
    from sessions import load_session
    from sessions.runs.inputs import problem_inputs

    with tempfile.TemporaryDirectory() as scratch:
        spec = load_session(session_for(name, solver, Path(scratch), args))
    inputs = problem_inputs(spec)
    result = solve_problem(inputs.problem)
    design = result.design
    return {
        "status": result.status.value,
        "converged": result.converged,
        "iterations": result.iterations,
        "solve_s": result.wall_time,
        "max_dynamics_residual": result.max_dynamics_residual,
        "motor_mass_kg": design.motor_mass.round(3).tolist() if design is not None else None,
        "gear_ratio": design.gear_ratio.round(2).tolist() if design is not None else None,
    }


def compile_stage_functions(name: str, args: argparse.Namespace) -> dict[str, object]:
    """Fill the C cache for arm `name`'s fatrop stage functions (what the first solve would do)."""
    from codesign.solvers.fatrop.builder import StageCodesign
    from codesign.solvers.fatrop.chain import STAGE_LIBRARY
    from codesign.solvers.native import compiled
    from sessions import load_session
    from sessions.runs.inputs import problem_inputs

    with tempfile.TemporaryDirectory() as scratch:
        spec = load_session(session_for(name, "fatrop", Path(scratch), args))
    inputs = problem_inputs(spec)
    chain = StageCodesign(
        inputs.robot, tuple(inputs.tasks), inputs.setup, inputs.actuation, inputs.bounds
    )
    if not chain.needs_compiling():
        return {"compile_s": None}
    started = time.perf_counter()
    compiled(chain.stage_kinds().functions(), STAGE_LIBRARY)
    return {"compile_s": time.perf_counter() - started}


def compile_cell(name: str, args: argparse.Namespace) -> str:
    """The one-off C compile of the arm's fatrop stage functions: seconds, or 'cached'."""
    command = [sys.executable, __file__, "--compile", name, *_problem_options(args)]
    try:
        done = subprocess.run(
            command, capture_output=True, text=True, timeout=COMPILE_LIMIT_S, env=args.env
        )
    except subprocess.TimeoutExpired:
        return f"timeout > {COMPILE_LIMIT_S:.0f} s"
    if done.returncode != 0:
        return "crashed"
    seconds = json.loads(done.stdout.strip().splitlines()[-1])["compile_s"]
    return "cached" if seconds is None else f"{seconds:.0f} s"


def _problem_options(args: argparse.Namespace) -> list[str]:
    return [
        *("--tasks", str(args.tasks), "--seed", str(args.seed), "--points", str(args.points)),
        *("--payload-mass", str(args.payload_mass)),
    ]


def run_cell(name: str, solver: str, args: argparse.Namespace) -> dict[str, object]:
    """The co-design in a fresh process under the time limit; a dict with 'cell' text."""
    command = [sys.executable, __file__, "--one", name, "--solver", solver]
    command += _problem_options(args)
    started = time.perf_counter()
    try:
        done = subprocess.run(
            command, capture_output=True, text=True, timeout=args.timeout, env=args.env
        )
    except subprocess.TimeoutExpired:
        return {"cell": f"timeout > {args.timeout:.0f} s", "status": "timeout"}
    wall = time.perf_counter() - started
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["no output"])[-1]
        return {"cell": f"crashed ({last[:60]})", "status": "crashed", "wall_s": wall}
    outcome: dict[str, object] = json.loads(done.stdout.strip().splitlines()[-1])
    outcome["wall_s"] = wall
    text = f"{wall:.1f} s / {outcome['iterations']} it"
    outcome["cell"] = text if outcome["status"] == "converged" else f"{text}, {outcome['status']}"
    return outcome


def machine() -> str:
    """Cores and CPU model of this machine."""
    return f"{os.cpu_count()} cores, {cpu_model()}, Python {platform.python_version()}"


def table_rows(names: list[str], args: argparse.Namespace) -> list[list[str]]:
    """One row per arm: facts, then one cell per solver (printed as they finish)."""
    rows = []
    for name in names:
        facts = robot_facts(name, args)
        locked = ", ".join(facts["locked"]) or "none"  # type: ignore[arg-type]
        continuous = f" ({facts['continuous']} continuous)" if facts["continuous"] else ""
        row = [name, f"{facts['dof']}{continuous}", locked, f"{facts['rnea_error']:.1e}"]
        row.append(compile_cell(name, args))
        for solver in SOLVERS:
            outcome = run_cell(name, solver, args)
            row.append(str(outcome["cell"]))
            print(f"# {name} {solver}: {json.dumps(outcome)}", file=sys.stderr, flush=True)
        rows.append(row)
        if not args.markdown:
            print(_plain(row), flush=True)
    return rows


HEADER = [
    "robot",
    "DoF",
    "locked joints",
    "max RNEA err, N·m",
    "fatrop C compile",
    *(f"{s} wall / iters" for s in SOLVERS),
]
WIDTHS = (16, 18, 40, 18, 16, 26, 26)


def _plain(row: list[str]) -> str:
    return " ".join(cell.ljust(width) for cell, width in zip(row, WIDTHS, strict=True)).rstrip()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", nargs="+", choices=sorted(MATRIX_BY_NAME))
    parser.add_argument("--tasks", type=int, default=2)
    parser.add_argument("--seed", type=int, default=4, help="task generator seed")
    parser.add_argument("--points", type=int, default=12)
    parser.add_argument("--payload-mass", type=float, default=0.1, help="kg")
    parser.add_argument("--timeout", type=float, default=120.0, help="s per co-design")
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--cold-cache", action="store_true", help="an empty C cache per run")
    parser.add_argument("--one", help=argparse.SUPPRESS)
    parser.add_argument("--compile", help=argparse.SUPPRESS)
    parser.add_argument("--solver", choices=SOLVERS, default="fatrop", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one is not None:
        print(json.dumps(run_one(args.one, args.solver, args)))
        return
    if args.compile is not None:
        print(json.dumps(compile_stage_functions(args.compile, args)))
        return
    names = args.robots or list(MATRIX_BY_NAME)
    scratch_cache = tempfile.TemporaryDirectory() if args.cold_cache else None
    args.env = dict(os.environ)
    if scratch_cache is not None:
        args.env["CODESIGN_CACHE_DIR"] = scratch_cache.name  # this bench's compiles only
    print(
        f"machine: {machine()}; N_t = {args.tasks} (seed {args.seed}); N_p = {args.points}; "
        f"payload {args.payload_mass} kg; limit {args.timeout:.0f} s per co-design; "
        f"C cache: {'empty at start' if args.cold_cache else 'as found'}",
        flush=True,
    )
    if not args.markdown:
        print(_plain(HEADER), flush=True)
    rows = table_rows(names, args)
    if args.markdown:
        print("| " + " | ".join(HEADER) + " |")
        print("|" + "---|" * len(HEADER))
        for row in rows:
            print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main()
