"""Whole-process benchmark of component selection on the bundled 3-DoF arm.

Runs one co-design (fixed seed, the paper's 0.8 kg / 15:1 start) and then times
`codesign.selection.ranking.select_components` over several repeats::

    python bench/bench_selection.py --tasks 50 --points 35 --repeats 3
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

from machine_info import cpu_model

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import fit_friction
from catalogues.loading import load_catalogue
from codesign.model.design import Design, ParametricActuation
from codesign.model.robot import load_robot
from codesign.model.tasks import random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.transcription import Transcription
from codesign.selection.ranking import SelectionResult, SelectionSettings, select_components
from codesign.solvers.solve import ProblemSetup, solve_problem

SEED = 1


def parse_args() -> argparse.Namespace:
    """Command-line options."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=50, help="random tasks (seed fixed)")
    parser.add_argument("--points", type=int, default=35, help="collocation points N_p")
    parser.add_argument("--repeats", type=int, default=3, help="timed selection runs")
    parser.add_argument("--neighbours", type=int, default=1, help="k per side")
    parser.add_argument("--workers", type=int, default=None, help="solver processes")
    parser.add_argument(
        "--estimate-error", type=float, default=None,
        help="stopping rule's bound (1: re-optimise every design, to measure the estimate)",
    )  # fmt: skip
    parser.add_argument("--families", default=None, help="motor families, comma-separated")
    return parser.parse_args()


def report(selection: SelectionResult, joint_names: tuple[str, ...]) -> None:
    """Print counts, the winner and the runners-up."""
    options = [len(found) for found in selection.options_per_joint]
    print(f"options per joint: {options}; rejected pairs/motors: {len(selection.rejections)}")
    print(f"designs estimated: {selection.estimated}; search: {selection.search_stop}")
    rated = selection.reoptimised_under_ratings
    print(f"pairs re-optimised under their ratings: {len(rated)}")
    for pair in rated[:8]:
        print(f"  {pair.describe()}")
    gaps = [
        (c.estimate.cost - c.total_cost) / c.estimate.cost
        for c in selection.candidates
        if c.estimate is not None
    ]
    if gaps:
        print(
            f"estimate - exact, share of the estimate: max {max(gaps):.4f}, min {min(gaps):.4f} "
            f"over {len(gaps)} ranked designs"
        )
    print(
        f"designs solved: {len(selection.candidates) + len(selection.failed)} "
        f"(usable {len(selection.candidates)}, failed {len(selection.failed)})"
    )
    for rejection in selection.rejections[:8]:
        print(f"  rejected: {rejection.reason}")
    winner = selection.winner
    if winner is None:
        print("no usable catalogue design")
        return
    for candidate in selection.candidates[:3]:
        parts = ", ".join(
            f"{joint_names[p.joint]}: {p.motor.part_number} + {p.gearhead.part_number}"
            for p in candidate.parts
        )
        print(
            f"  #{candidate.rank}: cost {candidate.total_cost:.4g}, energy "
            f"{candidate.mean_energy:.3g} J, duration {candidate.mean_duration:.3g} s, "
            f"mass {candidate.total_mass:.3f} kg | {parts}"
        )
        if candidate.estimate is not None:
            energy, duration = candidate.cost_of_ratings
            print(
                f"      estimate {candidate.estimate.cost:.4g}; vs the co-design's motion: "
                f"{energy:+.3g} J, {duration:+.3g} s"
            )
        for line in [a.describe() for a in candidate.active_constraints]:
            print(f"      {line}")
        for line in candidate.limit_violations:
            print(f"      exceeds: {line}")


def main() -> None:
    """Co-design once, then time component selection."""
    args = parse_args()
    print(f"machine: nproc {os.cpu_count()}, CPU {cpu_model()}, Python {platform.python_version()}")
    catalogue = load_catalogue()
    friction = fit_friction(catalogue)
    actuation = ParametricActuation(
        fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue)
    )
    robot = load_robot("arm3")
    tasks = random_tasks(robot, args.tasks, seed=SEED)
    setup = ProblemSetup(transcription=Transcription(points=args.points))
    started = time.perf_counter()
    problem = CodesignProblem(
        robot, tuple(tasks), actuation, Design.uniform(robot.nv, 0.8, 15), setup=setup
    )
    codesign = solve_problem(problem)
    print(
        f"co-design: {args.tasks} tasks, N_p {args.points}: {time.perf_counter() - started:.2f} s, "
        f"{codesign.status.value}, cost {codesign.total_cost:.4g}"
    )
    assert codesign.design is not None
    print(f"  motor mass {codesign.design.motor_mass.round(3)} kg")
    print(f"  gear ratio {codesign.design.gear_ratio.round(2)}")
    extra = {} if args.estimate_error is None else {"estimate_error": args.estimate_error}
    families = tuple(args.families.split(",")) if args.families else None
    settings = SelectionSettings(
        neighbours=args.neighbours, workers=args.workers, motor_families=families, **extra
    )
    times, selection = [], None
    for _ in range(args.repeats):
        selection = select_components(problem, codesign, catalogue, friction, settings=settings)
        times.append(selection.wall_time)
    assert selection is not None
    workers = settings.workers or os.cpu_count()
    print(
        f"select_components: median {statistics.median(times):.2f} s over {args.repeats} "
        f"repeats ({', '.join(f'{t:.2f}' for t in times)}), workers {workers}"
    )
    report(selection, robot.joint_names)


if __name__ == "__main__":
    main()
