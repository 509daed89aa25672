"""Diagnostic: where the monolithic chain's iteration growth comes from (issue 23).

The paper session's tasks (arm3, N_p 35) solved three ways, iterations counted:
- the monolithic co-design chain with gamma free;
- the same chain with gamma pinned at the initial design (design bounds 1e-9 wide), for
  5, 10, 20 and 50 tasks;
- each task alone on the fixed-design fatrop chain at the same design.
If the pinned chain needs about the iterations of its hardest task alone, the growth comes from
the shared design; if it grows with the tasks anyway, from the long chain itself.

    python bench/diagnose_pinned_chain.py [--tasks 5 10 20 50] [--points 35]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import time

import numpy as np
from machine_info import cpu_model


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, nargs="+", default=[5, 10, 20, 50])
    parser.add_argument("--points", type=int, default=35)
    args = parser.parse_args()

    from codesign.model.design import DesignBounds
    from codesign.solvers.fatrop.fixed import StageTrajectories
    from codesign.solvers.solve import solve_problem
    from sessions import default_session, with_overrides
    from sessions.runs.inputs import problem_inputs

    print(f"{os.cpu_count()} cores, {cpu_model()}, load {os.getloadavg()[0]:.1f}")
    spec = with_overrides(default_session(), tasks=max(args.tasks), points=args.points)
    problem = problem_inputs(spec).problem
    design = problem.initial_design
    actuators = problem.actuation.for_design(design)
    alone = []
    for task in problem.tasks:
        chain = StageTrajectories(problem.robot, (task,), problem.setup, actuators)
        alone.append(chain.solve(actuators, design, None, None, None).iterations)
    rows = {"alone": {"median": float(np.median(alone)), "max": int(max(alone))}}
    print(f"each task alone at the initial design: median {np.median(alone)}, max {max(alone)}")
    mass, ratio = float(design.motor_mass[0]), float(design.gear_ratio[0])
    width = 1.0 + 1e-9
    pinned = DesignBounds(motor_mass=(mass, mass * width), gear_ratio=(ratio, ratio * width))
    for count in args.tasks:
        subset = problem.with_tasks(problem.tasks[:count])
        for label, bounds in (("pinned", pinned), ("free", problem.bounds)):
            started = time.perf_counter()
            result = solve_problem(dataclasses.replace(subset, bounds=bounds))
            wall = time.perf_counter() - started
            worst_alone = max(alone[:count])
            rows[f"{label} {count}"] = {"iterations": result.iterations, "wall_s": round(wall, 2)}
            print(
                f"{count:3d} tasks, gamma {label:6s}: {result.iterations:4d} iterations, "
                f"{wall:6.1f} s (hardest task alone: {worst_alone})",
                flush=True,
            )
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
