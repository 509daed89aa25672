"""Component selection: from a continuous co-design to ranked sets of real catalogue parts.

Paper Sec. III-C. For each joint, the catalogue motors at the k masses just below and the k just
above the optimal motor mass are taken (among motors of equal mass, the first by power rating with
a feasible gearhead), and for each of them the k compatible gearheads just below and above the
optimal ratio: k = 1 gives the paper's up to 4 combinations per joint
(`codesign.selection.options`). A pair that cannot hold the static load (gravity at a task's
pose, `codesign.selection.static_load`) or that the co-design's trajectories overload by more
than `SelectionSettings.limit_tolerance` is dropped (`codesign.selection.feasibility`); one
overloaded within it is kept and re-optimised under its ratings (`codesign.selection.rated`).
The surviving per-joint options combine into designs; each is estimated by running the
co-design's motion on its parts (`codesign.selection.estimate`), and the designs are
re-optimised best estimate first (design fixed, ratings as constraints, warm-started from the
co-design, one work unit per design and task on the run's pool) until no estimate left can beat
the best exact cost (`codesign.selection.search`). The solved designs are ranked by total cost.

The motors come from `SelectionSettings.motor_families` (families or groups such as
``brushless GP``), so the neighbours by mass and ratio are taken across lines. Motors with no
compatible gearhead are left out first (`codesign.selection.pairable`): the configurable DCX,
DC-max and ECX SPEED lines pair only with GPX gearheads, which the catalogue lacks; those that
would have been neighbours are reported as rejections saying so.

Compatibility is maxon's combination data (`Catalogue.gearheads_for`: the gearhead file's column
and the compatibility file's pairs) plus `SelectionSettings.extra_pairings`. maxon lists no
gearhead for the EC 90 flat, so without a pairing an EC 90 flat has no candidates. The default
pairing is the paper's (EC 90 flat with GP 52 C, `catalogues.friction.PAPER_PAIRINGS`).
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from collections.abc import Callable, Sequence

from catalogues.friction import FrictionModel
from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.errors import SelectionError, TooManyDesignsError
from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design
from codesign.model.ratings import DriveRatings
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.parallel import WorkerPool
from codesign.selection.candidates import Candidate, SelectionResult
from codesign.selection.estimate import CodesignMotion, MotionCost
from codesign.selection.feasibility import (
    ActiveConstraint,
    Rejection,
    active_constraints,
    rejections_of,
)
from codesign.selection.holding import (
    HeldPair,
    held_pairs,
    holding_design,
    holding_needs,
    reachable_pairs,
    strongest,
    tried_pairs,
)
from codesign.selection.loads import JointLoads, trajectory_loads
from codesign.selection.margins import DEFAULT_AMBIENT_TEMPERATURE, PairMargins, pair_margins
from codesign.selection.options import JointParts, joint_options
from codesign.selection.pairable import (
    split_pairable,
    unpairable_reason,
    unpairable_rejections,
)
from codesign.selection.rated import design_reasons, over_on_codesign, rated_pairs
from codesign.selection.relax import relaxation, static_sentence
from codesign.selection.reoptimise import SolveContext
from codesign.selection.search import SearchPlan, solve_best_first
from codesign.selection.settings import SelectionSettings

POST_SOLVE_TOLERANCE = 1e-3
"""Relative allowance when the re-optimised trajectories are checked against catalogue limits."""

__all__ = [
    "ActiveConstraint",
    "Candidate",
    "JointParts",
    "Rejection",
    "SelectionResult",
    "SelectionSettings",
    "select_components",
]


def select_components(
    problem: CodesignProblem,
    codesign_result: SolveResult,
    catalogue: Catalogue,
    friction: FrictionModel,
    *,
    settings: SelectionSettings | None = None,
    pool: WorkerPool | None = None,
    on_progress: Callable[[int, int], None] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> SelectionResult:
    """Choose catalogue motors and gearheads near a co-design and rank them by re-optimisation.

    Args:
        problem: The co-design's problem: its robot, its tasks (in the order of
            `codesign_result.tasks`) and its setup (points, weights and payload).
        codesign_result: A usable co-design (it must carry a `Design`); also the warm start.
        catalogue: Where the parts come from.
        friction: Friction model; supplies measured friction of a pair when it has one.
        settings: Neighbour count, families, pairings and workers.
        pool: The run's worker pool (its workers win over `settings.workers`); None opens one.
        on_progress: Called with (solves done, solves in total).
        cancel: Polled while solving; True stops the remaining solves.

    Raises:
        SelectionError: no design in the result, a result that is not usable, no motor in the
            chosen families, or more designs than `SelectionSettings.max_estimated`.
    """
    started = time.perf_counter()
    robot, tasks, setup = problem.robot, problem.tasks, problem.setup
    settings = settings or SelectionSettings()
    settings.validate()
    design = _checked_design(codesign_result, tasks, robot)
    loads = trajectory_loads(codesign_result.tasks, list(design.gear_ratio), robot.joint_names)
    motors = _motors(catalogue, settings)
    pairable, unpairable = split_pairable(catalogue, motors, settings.extra_pairings)
    loads, tried = _with_static_needs(
        loads, robot, tasks, design, pairable, catalogue, settings, setup.payload_mass
    )
    extra = _holding_extras(loads, tried, problem, pairable, catalogue, settings)
    if any(extra):
        loads, tried = _with_static_needs(
            loads, robot, tasks, design, pairable, catalogue, settings, setup.payload_mass,
            extra=extra,
        )  # fmt: skip
    if not pairable:
        raise SelectionError(
            f"no motor of families {', '.join(settings.motor_families or ('default',))} can be "
            f"selected: {unpairable_reason(unpairable[0])}",
            hint="choose families with GP gearheads in SelectionSettings.motor_families, e.g. "
            "'brushless GP' (`codesign-tui catalogue families` shows which have them)",
        )
    options, rejections, relaxations = [], [], []
    for j, joint_loads in enumerate(loads):
        target = (float(design.motor_mass[j]), float(design.gear_ratio[j]))
        rejections += unpairable_rejections(
            joint_loads, target[0], motors, unpairable, settings.neighbours
        )
        found, dropped = joint_options(
            joint_loads, target, pairable, catalogue, friction,
            count=settings.neighbours, pairings=settings.extra_pairings,
            tolerance=settings.limit_tolerance, ambient=settings.ambient_temperature,
            extra=extra[j],
        )  # fmt: skip
        options.append(found)
        rejections += dropped
        if not found:
            relaxations.append(
                static_sentence(
                    relaxation(
                        joint_loads,
                        dropped,
                        target,
                        pairable,
                        catalogue,
                        count=settings.neighbours,
                        pairings=settings.extra_pairings,
                        tolerance=settings.limit_tolerance,
                        ambient=settings.ambient_temperature,
                    ),
                    joint_loads,
                    strongest(tried[j]),
                    setup.payload_mass,
                )
            )
    designs = _designs(options, robot.joint_names, settings)
    over = over_on_codesign(loads, options, settings.ambient_temperature)
    jobs = [tuple(actuator for _, actuator in design) for design in designs]
    ratings = [tuple(DriveRatings.of_parts(p.motor, p.gearhead) for p, _ in d) for d in designs]
    motion = CodesignMotion(robot, codesign_result, setup)
    estimates = [motion.evaluate(job) for job in jobs]
    ambient = settings.ambient_temperature

    def exact_cost(index: int, result: SolveResult) -> float:
        ranked, _ = _rank([designs[index]], [result], robot.joint_names, ambient)
        return ranked[0].total_cost if ranked else math.inf

    search = solve_best_first(
        SolveContext(robot, tuple(tasks), setup, codesign_result), jobs, ratings,
        [e.cost for e in estimates], plan=SearchPlan(
            settings.estimate_error, settings.max_designs, max(2, settings.workers or 2)
        ), exact_cost=exact_cost, workers=settings.workers, pool=pool,
        on_progress=on_progress, cancel=cancel,
    )  # fmt: skip
    extras = [(e, design_reasons(d, over)) for e, d in zip(estimates, designs, strict=True)]
    ranked, failed = _rank(designs, search.results, robot.joint_names, ambient, extras)
    return SelectionResult(
        candidates=ranked,
        failed=failed,
        rejections=tuple(rejections),
        options_per_joint=tuple(tuple(parts for parts, _ in found) for found in options),
        wall_time=time.perf_counter() - started,
        cancelled=search.cancelled,
        screened=_screened(loads, options, rejections, ambient),
        relaxations=tuple(relaxations),
        reoptimised_under_ratings=rated_pairs(over, ranked),
        estimated=len(designs),
        search_stop=search.stop,
    )


def _with_static_needs(
    loads: Sequence[JointLoads],
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    design: Design,
    motors: Sequence[MotorRecord],
    catalogue: Catalogue,
    settings: SelectionSettings,
    payload_mass: float,
    *,
    extra: Sequence[Sequence[tuple[MotorRecord, GearheadRecord]]] | None = None,
) -> tuple[tuple[JointLoads, ...], list[tuple[HeldPair, ...]]]:
    """The loads with the gravity each joint must hold, and the pairs tried per joint: the
    computation of the run's check before the co-design (`codesign.selection.holding`), with
    the pairs tried at each joint (and `extra` pairs per joint beside them)."""
    tried = [
        tried_pairs(
            (float(mass), float(ratio)),
            motors,
            catalogue,
            count=settings.neighbours,
            pairings=settings.extra_pairings,
        )
        for mass, ratio in zip(design.motor_mass, design.gear_ratio, strict=True)
    ]
    if extra is not None:
        tried = [
            held_pairs([*((p.motor, p.gearhead) for p in near), *more])
            for near, more in zip(tried, extra, strict=True)
        ]
    needs = holding_needs(robot, tasks, tried, payload_mass)
    filled = tuple(
        dataclasses.replace(joint, static_torque=needs.torque[j], static_at=needs.at[j])
        for j, joint in enumerate(loads)
    )
    return filled, tried


def _holding_extras(
    loads: Sequence[JointLoads],
    tried: Sequence[Sequence[HeldPair]],
    problem: CodesignProblem,
    motors: Sequence[MotorRecord],
    catalogue: Catalogue,
    settings: SelectionSettings,
) -> list[tuple[tuple[MotorRecord, GearheadRecord], ...]]:
    """Per joint, pairs to try beside the optimum's neighbours: when no neighbour holds some
    joint's static load, the pairs of a catalogue design inside the design bounds that holds
    every joint (`holding.holding_design`), so that selection does not give up on a robot the
    catalogue can build (the xArm7: joint2 needs 48 N·m with the parts rounded up near the
    optimum, the strongest neighbour holds 45, a design with lighter parts beyond it holds);
    nothing when the neighbours hold every joint. A static refusal left after it means no
    catalogue design inside the bounds holds the joint (more mass beyond a joint never lowering
    its gravity torque, as `codesign.selection.holding` assumes)."""
    if all(any(p.holds(joint.static_torque) for p in tried[j]) for j, joint in enumerate(loads)):
        return [()] * len(loads)
    bounds = problem.bounds
    reachable = reachable_pairs(
        motors, catalogue, mass_bounds=bounds.motor_mass, ratio_bounds=bounds.gear_ratio,
        count=settings.neighbours, pairings=settings.extra_pairings,
    )  # fmt: skip
    design = holding_design(problem.robot, problem.tasks, reachable, problem.setup.payload_mass)
    return [((p.motor, p.gearhead),) if p is not None else () for p in design]


def _screened(
    loads: Sequence[JointLoads],
    options: Sequence[Sequence[tuple[JointParts, ActuatorParameters]]],
    rejections: Sequence[Rejection],
    ambient: float,
) -> tuple[PairMargins, ...]:
    """The margins of every pair checked: the passed ones, then the rejected ones."""
    passed = [
        pair_margins(loads[parts.joint], parts.motor, parts.gearhead, ambient=ambient)
        for found in options
        for parts, _ in found
    ]
    rejected = {(r.joint, r.motor_part, r.gearhead_part): r.margins for r in rejections}
    return (*passed, *(m for m in rejected.values() if m is not None))


def _checked_design(result: SolveResult, tasks: Sequence[TaskSpec], robot: RobotModel) -> Design:
    if result.design is None:
        raise SelectionError(
            "the result has no continuous design to select parts for",
            hint="select components from a co-design result",
        )
    if not result.status.usable:
        raise SelectionError(
            f"the co-design ended with status '{result.status.value}'",
            hint="select components only from a converged co-design",
        )
    if len(result.tasks) != len(tasks) or result.design.motor_mass.size != robot.nv:
        raise SelectionError(
            f"the co-design has {len(result.tasks)} tasks and {result.design.motor_mass.size} "
            f"joints, but {len(tasks)} tasks and {robot.nv} joints were given",
            hint="pass the robot and tasks the co-design was solved for",
        )
    return result.design


def _motors(catalogue: Catalogue, settings: SelectionSettings) -> tuple[MotorRecord, ...]:
    motors = catalogue.filter_motors(
        settings.motor_families, settings.voltages, bare_only=True, selectable_only=True
    )
    if not motors:
        raise SelectionError(
            f"no selectable bare motor in families {settings.motor_families or 'all'} "
            f"at voltages {settings.voltages or 'all'}",
            hint="widen SelectionSettings.motor_families or SelectionSettings.voltages",
        )
    return motors


def _designs(
    options: Sequence[Sequence[tuple[JointParts, ActuatorParameters]]],
    joint_names: Sequence[str],
    settings: SelectionSettings,
) -> list[tuple[tuple[JointParts, ActuatorParameters], ...]]:
    """Every combination of one option per joint, refusing more than `max_estimated`."""
    count = math.prod(len(found) for found in options)
    if count > settings.max_estimated:
        per_joint = ", ".join(f"{n}: {len(o)}" for n, o in zip(joint_names, options, strict=True))
        raise TooManyDesignsError(
            f"{count} catalogue designs ({per_joint} options per joint) exceed the limit of "
            f"{settings.max_estimated} designs to estimate",
            count=count,
            limit=settings.max_estimated,
            per_joint=per_joint,
            hint=f"restrict SelectionSettings.motor_families or voltages, lower its "
            f"neighbours (now {settings.neighbours} on each side of the optimum) or raise its "
            "max_estimated",
        )
    return list(itertools.product(*options))


def _rank(
    designs: Sequence[tuple[tuple[JointParts, ActuatorParameters], ...]],
    results: Sequence[SolveResult | None],
    joint_names: Sequence[str],
    ambient: float = DEFAULT_AMBIENT_TEMPERATURE,
    extras: Sequence[tuple[MotionCost | None, tuple[str, ...]]] | None = None,
) -> tuple[tuple[Candidate, ...], tuple[Candidate, ...]]:
    """Usable solves within every catalogue limit by total cost (ties: design order), then the
    failed or limit-breaking ones in design order. `extras` gives each design's estimate and
    the limits its parts exceed on the co-design's motion."""
    usable, failed = [], []
    extras = extras or [(None, ())] * len(designs)
    for index, (design, result) in enumerate(zip(designs, results, strict=True)):
        if result is None:
            continue  # not solved: cancelled, or its estimate could not win
        parts = tuple(parts for parts, _ in design)
        actuators = tuple(actuator for _, actuator in design)
        margins, violations = _post_solve_checks(result, parts, joint_names, ambient)
        candidate = Candidate(
            rank=None,
            parts=parts,
            actuators=actuators,
            result=result,
            active_constraints=active_constraints(result.tasks, actuators, joint_names),
            limit_violations=violations,
            margins=margins,
            estimate=extras[index][0],
            reoptimised_under_ratings=extras[index][1],
        )
        ok = result.status.usable and not violations
        (usable if ok else failed).append((index, candidate))
    usable.sort(key=lambda pair: (pair[1].total_cost, pair[0]))
    ranked = tuple(dataclasses.replace(c, rank=rank) for rank, (_, c) in enumerate(usable, 1))
    return ranked, tuple(candidate for _, candidate in failed)


def _post_solve_checks(
    result: SolveResult, parts: Sequence[JointParts], joint_names: Sequence[str], ambient: float
) -> tuple[tuple[PairMargins, ...], tuple[str, ...]]:
    """Every joint's margins on the re-optimised trajectories, and the limits they exceed.

    The NLP imposes the motor limits, the gearhead ratings and the max motor speed, so a
    converged solve exceeds at most the winding temperature, which is not a constraint.
    """
    ratios = [p.gearhead.ratio for p in parts]
    loads = trajectory_loads(result.tasks, ratios, joint_names)
    margins = tuple(
        pair_margins(joint_loads, p.motor, p.gearhead, ambient=ambient)
        for joint_loads, p in zip(loads, parts, strict=True)
    )
    violations = tuple(
        rejection.reason
        for joint_loads, p, joint_margins in zip(loads, parts, margins, strict=True)
        for rejection in rejections_of(
            joint_margins, joint_loads, p.motor, p.gearhead, tolerance=POST_SOLVE_TOLERANCE
        )
    )
    return margins, violations
