"""Wall time of the 10 kHz closed-loop simulation check on arm3.

Run as a whole process::

    python bench/bench_simulation.py --tasks 50 --repeats 3

Trajectories are by default the trapezoidal initial guesses at N_p = 35 evaluated without a solve
(`evaluate_baseline`, T = 0.5 s each), because `optimise_trajectories` takes minutes at 50 tasks
(7 min measured on 2 cores); ``--trajectories optimised`` runs that solve first and times it
separately. Only `simulate_result` is timed over the repeats.
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import time

from machine_info import cpu_model

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import DEFAULT_FRICTION_MODEL, FRICTION_MODELS, fit_friction
from catalogues.loading import load_catalogue
from codesign.model.design import Design, ParametricActuation
from codesign.model.robot import RobotModel, load_robot
from codesign.model.tasks import TaskSpec, random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.ocp.transcription import Transcription
from codesign.parallel import default_workers
from codesign.simulation.closed_loop import SimulationSettings, simulate_result
from codesign.simulation.reports import SimulationReport
from codesign.solvers.solve import ProblemSetup, evaluate_baseline, optimise_trajectories

SEED = 20261213
PAYLOAD = 0.25


def trajectories(
    robot: RobotModel,
    tasks: tuple[TaskSpec, ...],
    source: str,
    points: int,
    friction_model: str = DEFAULT_FRICTION_MODEL,
) -> tuple[SolveResult, CodesignProblem, float]:
    """The result to simulate, its problem and the seconds it took to get."""
    catalogue = load_catalogue()
    friction = fit_friction(catalogue, kind=friction_model)
    gearhead_mass = nominal_gearhead_mass(catalogue)
    actuation = ParametricActuation(fit_motors(catalogue), friction, gearhead_mass)
    design = Design.uniform(robot.nv, 0.8, 15.0)
    setup = ProblemSetup(payload_mass=PAYLOAD, transcription=Transcription(points=points))
    problem = CodesignProblem(robot, tasks, actuation, design, setup=setup)
    started = time.perf_counter()
    if source == "optimised":
        result = optimise_trajectories(problem, actuation.for_design(design), design=design)
    else:
        result = evaluate_baseline(problem)
    return result, problem, time.perf_counter() - started


def cpu_seconds() -> float:
    """CPU time of this process and its finished children (the pool's workers), s."""
    own, children = (
        resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN)
    )
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def print_report(
    report: SimulationReport, times: list[float], cpu: list[float], steps: int
) -> None:
    """Timing and agreement figures of the last repeat."""
    median = statistics.median(times)
    print(f"simulate_result wall time: median {median:.2f} s over {len(times)} repeats")
    print("  repeats: " + ", ".join(f"{value:.2f} s" for value in times))
    print(f"  CPU time incl. workers: median {statistics.median(cpu):.2f} s")
    print(f"  load average before the last repeat: {os.getloadavg()[0]:.1f}")
    print(f"  {steps} plant steps, {steps / median / 1e3:.0f} k steps/s overall")
    worst_tracking = max(sim.max_tracking_error for sim in report.tasks)
    saturated = sum(sim.saturation_time > 0.0 for sim in report.tasks)
    print(
        f"energy |sim - pred| / pred: median {report.energy_rel_error_median:.3f}, "
        f"worst {report.energy_rel_error_max:.3f}"
    )
    print(
        f"cost   |sim - pred| / pred: median {report.cost_rel_error_median:.3f}, "
        f"worst {report.cost_rel_error_max:.3f}"
    )
    print(f"worst tracking error {worst_tracking:.2e} rad; {saturated} tasks saturated")


def main() -> None:
    """Parse the options, get the trajectories, time the simulation."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=50)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--points", type=int, default=35, help="collocation points N_p")
    parser.add_argument("--workers", type=int, default=None, help="default: one per core")
    parser.add_argument(
        "--trajectories",
        choices=("optimised", "baseline"),
        default="baseline",
        help="optimised: optimise_trajectories first (about 7 min at 50 tasks)",
    )
    parser.add_argument(
        "--friction-model",
        choices=FRICTION_MODELS,
        default=DEFAULT_FRICTION_MODEL,
        help="catalogue friction model of the drives (efficiency: the implicit gear-loss step)",
    )
    args = parser.parse_args()

    print(f"machine: nproc {default_workers()} (os.cpu_count {os.cpu_count()}), {cpu_model()}")
    robot = load_robot("arm3")
    tasks = random_tasks(robot, args.tasks, seed=SEED)
    result, problem, elapsed = trajectories(
        robot, tasks, args.trajectories, args.points, args.friction_model
    )
    print(
        f"{args.friction_model} friction, {args.trajectories} trajectories, "
        f"{args.tasks} tasks at N_p = {args.points}: "
        f"{elapsed:.1f} s ({result.status.value}, {result.iterations} iterations), "
        f"mean duration {result.mean_duration:.3f} s"
    )
    settings = SimulationSettings()
    times, cpu, report = [], [], None
    for _ in range(args.repeats):
        cpu_before = cpu_seconds()
        report = simulate_result(problem, result, settings=settings, workers=args.workers)
        times.append(report.wall_time)
        cpu.append(cpu_seconds() - cpu_before)
    assert report is not None
    steps = sum(round(sim.duration * settings.rate) for sim in report.tasks)
    print_report(report, times, cpu, steps)


if __name__ == "__main__":
    main()
