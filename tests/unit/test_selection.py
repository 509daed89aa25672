"""Component selection: neighbours, EC 90 flat, feasibility reasons, cap, ranking, workers."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import PAPER_PAIRINGS, FrictionModel, fit_friction
from catalogues.records import Catalogue, GearheadRecord, MotorRecord
from codesign.errors import SelectionError, TooManyDesignsError
from codesign.model.design import Design, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult, SolveStatus, TaskTrajectory
from codesign.ocp.transcription import Transcription
from codesign.selection.feasibility import pair_rejections
from codesign.selection.loads import JointLoads
from codesign.selection.options import (
    compatible_gearheads,
    joint_options,
    mass_levels,
    neighbours,
)
from codesign.selection.ranking import (
    Candidate,
    JointParts,
    SelectionResult,
    SelectionSettings,
    _rank,
    select_components,
)
from codesign.solvers.solve import ProblemSetup, solve_problem
from tests.helpers import fixed_design_problem

SETUP = ProblemSetup(transcription=Transcription(points=12))


@pytest.fixture(scope="module")
def friction(catalogue: Catalogue) -> FrictionModel:
    return fit_friction(catalogue, kind="conservative")


@pytest.fixture(scope="module")
def tiny(
    arm3: RobotModel, catalogue: Catalogue, friction: FrictionModel
) -> tuple[tuple[TaskSpec, ...], SolveResult]:
    """A real co-design: arm3, 2 tasks (seed 1), N_p 12."""
    actuation = ParametricActuation(
        fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue)
    )
    tasks = random_tasks(arm3, 2, seed=1)
    result = solve_problem(
        CodesignProblem(arm3, tuple(tasks), actuation, Design.uniform(3, 0.8, 15), setup=SETUP)
    )
    assert result.status.usable
    return tasks, result


@pytest.fixture(scope="module")
def selected(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    tiny: tuple[tuple[TaskSpec, ...], SolveResult],
) -> dict[int, SelectionResult]:
    """The tiny co-design's selection, solved in-process and with two worker processes."""
    tasks, codesign = tiny
    return {
        workers: select_components(
            fixed_design_problem(arm3, tasks, SETUP),
            codesign,
            catalogue,
            friction,
            settings=SelectionSettings(neighbours=1, workers=workers),
        )
        for workers in (1, 2)
    }


# -- neighbours ---------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("target", "count", "expected"),
    [
        (3.5, 1, (3.0, 4.0)),
        (3.5, 2, (2.0, 3.0, 4.0, 5.0)),
        (3.0, 1, (3.0, 4.0)),  # an exact match counts as "below"
        (0.5, 1, (1.0,)),  # below the catalogue: only the part above
        (0.5, 2, (1.0, 2.0)),
        (9.0, 1, (5.0,)),  # above the catalogue: only the part below
    ],
)
def test_neighbours_below_and_above(target: float, count: int, expected: tuple[float, ...]) -> None:
    values = [5.0, 1.0, 4.0, 2.0, 3.0]
    assert neighbours(values, float, target, count, lambda v: 0) == expected


def test_neighbours_break_ties_by_preference() -> None:
    items = [("b", 2.0), ("a", 2.0), ("c", 3.0)]
    chosen = neighbours(items, lambda i: i[1], 2.5, 1, lambda i: i[0])
    assert chosen == (("a", 2.0), ("c", 3.0))


def test_mass_levels_at_catalogue_edges(catalogue: Catalogue) -> None:
    motors = catalogue.filter_motors(selectable_only=True)
    top = mass_levels(motors, 1.0, 1)
    assert [[m.mass for m in level] for level in top] == [[0.98, 0.98, 0.98]]
    assert top[0][0].part_number == "597974"  # highest power rating at 0.98 kg
    bottom = mass_levels(motors, 0.001, 1)
    assert [[m.part_number for m in level] for level in bottom] == [["624163"]]
    middle = mass_levels(motors, 0.5, 1)
    assert [level[0].mass for level in middle] == [0.37, 0.62]


# -- EC 90 flat ---------------------------------------------------------------------------------


def _light_loads(joint: int = 1) -> JointLoads:
    return JointLoads.from_arrays(joint, "shoulder_pitch", [np.full(5, 2.0)], [np.zeros(5)], ["t"])


def test_ec90_flat_without_pairing_has_no_candidates(
    catalogue: Catalogue, friction: FrictionModel
) -> None:
    motor = catalogue.motor("500267")
    assert catalogue.gearheads_for("500267") == ()
    assert compatible_gearheads(catalogue, motor, {}) == ()
    options, rejections = joint_options(
        _light_loads(), (0.98, 15.0), [motor], catalogue, friction, count=1, pairings={}
    )
    assert options == []
    (rejection,) = rejections
    assert (rejection.joint, rejection.motor_part, rejection.gearhead_part) == (1, "500267", "")
    assert "no candidates" in rejection.reason
    assert "extra_pairings" in rejection.reason


def test_ec90_flat_with_paper_pairing_gets_gp52(
    catalogue: Catalogue, friction: FrictionModel
) -> None:
    motor = catalogue.motor("500267")
    options, rejections = joint_options(
        _light_loads(), (0.98, 15.0), [motor], catalogue, friction, count=1,
        pairings=PAPER_PAIRINGS,
    )  # fmt: skip
    assert rejections == []
    assert [parts.gearhead.part_number for parts, _ in options] == ["223083", "223084"]
    assert all(act.gear_ratio == parts.gearhead.ratio for parts, act in options)


# -- feasibility reasons ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def unlimited(catalogue: Catalogue) -> tuple[MotorRecord, GearheadRecord]:
    """500267 + 223084 (15.17:1) with every limit lifted, so a test can set exactly one."""
    motor = dataclasses.replace(
        catalogue.motor("500267"),
        max_speed=1e9, nominal_torque=1e9, nominal_power=1e12, stall_torque=1e12,
    )  # fmt: skip
    gearhead = dataclasses.replace(
        catalogue.gearhead("223084"),
        intermittent_torque=1e9, continuous_torque=1e9, max_input_speed_intermittent=1e9,
    )  # fmt: skip
    return motor, gearhead


def _loads(torque: list[float], speed: list[float] | None = None) -> JointLoads:
    speed = speed if speed is not None else [0.0] * len(torque)
    return JointLoads.from_arrays(2, "elbow_pitch", [torque], [speed], ["task 1"])


RATIO = 91 / 6  # 223084


@pytest.mark.parametrize(
    ("part", "limit", "loads", "phrase"),
    [
        ("gearhead", {"intermittent_torque": 22.5}, _loads([30.0] + [0.0] * 99),
         "peak joint torque 30 N·m exceeds GP 52 C 223084 (15.17:1) max intermittent "
         "torque 22.5 N·m"),
        ("gearhead", {"continuous_torque": 15.0}, _loads([16.0] * 10),
         "RMS joint torque 16 N·m (task 1) exceeds GP 52 C 223084 (15.17:1) max continuous "
         "torque 15 N·m"),
        ("gearhead", {"max_input_speed_intermittent": 628.0}, _loads([0.0] * 3, [0.0, 50.0, -1.0]),
         "peak motor speed 758.3 rad/s at 15.17:1 exceeds GP 52 C 223084 (15.17:1) max "
         "intermittent input speed 628 rad/s"),
        ("motor", {"max_speed": 523.6}, _loads([0.0] * 3, [40.0, 0.0, 0.0]),
         "peak motor speed 606.7 rad/s at 15.17:1 (223084) exceeds EC 90 flat 500267 (48 V) "
         "max speed 523.6 rad/s"),
        ("motor", {"nominal_torque": 0.964}, _loads([-50.0, 1.0]),
         "required motor torque 3.3 N·m at 15.17:1 (223084) exceeds 3 x nominal torque of "
         "EC 90 flat 500267 (48 V) (2.89 N·m)"),
        ("motor", {"nominal_power": 260.0}, _loads([20.0, 20.0], [20.0, 0.0]),
         "peak electrical power 427.5 W at 15.17:1 (223084) exceeds EC 90 flat 500267 (48 V) "
         "nominal power 260 W"),
        ("motor", {"stall_torque": 13.1}, _loads([0.0, 0.0], [-30.0, 0.0]),
         "motor voltage reaches 105 V at 15.17:1 (223084), above the 47.9 V at which "
         "EC 90 flat 500267 (48 V) gives its stall torque"),
    ],
)  # fmt: skip
def test_each_feasibility_check_names_joint_parts_and_numbers(
    unlimited: tuple[MotorRecord, GearheadRecord],
    part: str,
    limit: dict[str, float],
    loads: JointLoads,
    phrase: str,
) -> None:
    motor, gearhead = unlimited
    if part == "motor":
        motor = dataclasses.replace(motor, **limit)
    else:
        gearhead = dataclasses.replace(gearhead, **limit)
    (rejection,) = pair_rejections(loads, motor, gearhead)
    assert (rejection.joint, rejection.motor_part, rejection.gearhead_part) == (
        2,
        "500267",
        "223084",
    )
    assert rejection.reason == f"elbow_pitch: {phrase}"


def test_feasible_pair_and_unknown_limits_are_not_rejected(
    unlimited: tuple[MotorRecord, GearheadRecord],
) -> None:
    motor, gearhead = unlimited
    assert pair_rejections(_loads([10.0, -10.0], [1.0, 2.0]), motor, gearhead) == ()
    no_limit = dataclasses.replace(gearhead, intermittent_torque=math.nan)
    assert pair_rejections(_loads([1e6]), motor, no_limit) == ()


def test_rms_check_names_the_worst_task(unlimited: tuple[MotorRecord, GearheadRecord]) -> None:
    motor, gearhead = unlimited
    gearhead = dataclasses.replace(gearhead, continuous_torque=10.0)
    loads = JointLoads.from_arrays(
        0, "base_yaw", [[9.0, 9.0], [20.0, 0.0]], [[0.0, 0.0], [0.0, 0.0]], ["easy", "hard"]
    )
    (rejection,) = pair_rejections(loads, motor, gearhead)
    assert "RMS joint torque 14.1 N·m (hard)" in rejection.reason  # sqrt(20^2 / 2), not 9


# -- select_components --------------------------------------------------------------------------


@pytest.mark.numerical  # the tiny co-design (and its selection) solve
def test_combination_cap_suggests_fewer_neighbours(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    tiny: tuple[tuple[TaskSpec, ...], SolveResult],
) -> None:
    tasks, codesign = tiny
    settings = SelectionSettings(neighbours=2, max_estimated=3, workers=1)
    with pytest.raises(TooManyDesignsError, match="exceed the limit of 3 designs to") as raised:
        select_components(
            fixed_design_problem(arm3, tasks, SETUP),
            codesign,
            catalogue,
            friction,
            settings=settings,
        )
    assert "lower its neighbours (now 2 on each side" in raised.value.hint
    assert raised.value.limit == 3 and raised.value.count > 3
    assert isinstance(raised.value, SelectionError)  # callers catching the base still see it


@pytest.mark.numerical  # the tiny co-design (and its selection) solve
def test_selection_needs_a_continuous_design(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    tiny: tuple[tuple[TaskSpec, ...], SolveResult],
) -> None:
    tasks, codesign = tiny
    fixed = dataclasses.replace(codesign, design=None)
    with pytest.raises(SelectionError, match="no continuous design"):
        select_components(fixed_design_problem(arm3, tasks, SETUP), fixed, catalogue, friction)


@pytest.mark.numerical  # the tiny co-design (and its selection) solve
def test_cancel_before_any_solve(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    tiny: tuple[tuple[TaskSpec, ...], SolveResult],
) -> None:
    tasks, codesign = tiny
    progress: list[tuple[int, int]] = []
    result = select_components(
        fixed_design_problem(arm3, tasks, SETUP),
        codesign,
        catalogue,
        friction,
        settings=SelectionSettings(workers=1),
        on_progress=lambda *p: progress.append(p),
        cancel=lambda: True,
    )
    assert result.cancelled and result.candidates == () and result.winner is None
    designs = math.prod(map(len, result.options_per_joint))
    assert progress[0] == (0, min(designs, SelectionSettings().max_designs))


@pytest.mark.numerical  # the tiny co-design (and its selection) solve
def test_selection_ranks_by_total_cost(selected: dict[int, SelectionResult]) -> None:
    result = selected[1]
    assert result.winner is result.candidates[0]
    costs = [c.total_cost for c in result.candidates]
    assert costs == sorted(costs)
    assert [c.rank for c in result.candidates] == list(range(1, len(costs) + 1))
    assert all(c.rank is None and not c.result.status.usable for c in result.failed)  # type: ignore[union-attr]
    designs = math.prod(len(found) for found in result.options_per_joint)
    assert result.estimated == designs > 1 and 1 <= result.solved <= designs
    assert result.search_stop.startswith(("every design", f"{result.solved} of {designs}"))
    for candidate in result.candidates:
        assert [p.joint for p in candidate.parts] == [0, 1, 2]
        assert candidate.total_mass == pytest.approx(
            sum(float(a.actuator_mass) for a in candidate.actuators), rel=1e-12
        )
        assert all("limit active on" in a.describe() for a in candidate.active_constraints)


@pytest.mark.numerical  # the tiny co-design (and its selection) solve
def test_rejections_name_the_joint(selected: dict[int, SelectionResult], arm3: RobotModel) -> None:
    for rejection in selected[1].rejections:
        assert rejection.reason.startswith(f"{arm3.joint_names[rejection.joint]}: ")


@pytest.mark.numerical  # the tiny co-design (and its selection) solve
def test_workers_one_and_two_give_the_same_ranking(selected: dict[int, SelectionResult]) -> None:
    here, pool = selected[1], selected[2]
    assert [c.part_numbers for c in here.candidates] == [c.part_numbers for c in pool.candidates]
    assert [c.part_numbers for c in here.failed] == [c.part_numbers for c in pool.failed]
    for a, b in zip(here.candidates, pool.candidates, strict=True):
        assert a.total_cost == pytest.approx(b.total_cost, rel=1e-6)


# -- ranking with hand-made results ---------------------------------------------------------------


def _result(status: SolveStatus, cost: float) -> SolveResult:
    zeros = np.zeros((2, 3))
    task = TaskTrajectory(
        name="t", timepts=np.zeros(3), q=np.zeros((3, 3)), v=np.zeros((3, 3)), a=zeros,
        tau_m=zeros, motor_speed=zeros, power=zeros, duration=1.0, energy=0.0,
        position_error=0.0, cost=cost,
    )  # fmt: skip
    return SolveResult(
        status=status, return_code="", iterations=0, wall_time=0.0, solver_time=0.0,
        evaluation_time=0.0, design=None, actuators=(), tasks=(task,), objective=cost,
        max_dynamics_residual=0.0, max_constraint_violation=0.0, power_smoothing=1.0,
    )  # fmt: skip


def test_rank_orders_usable_and_lists_failed_after(
    catalogue: Catalogue, friction: FrictionModel
) -> None:
    from codesign.model.actuation import discrete_actuator

    motor, gearhead = catalogue.motor("500267"), catalogue.gearhead("223084")
    option = (JointParts(0, motor, gearhead), discrete_actuator(motor, gearhead, friction))
    designs = [(option,) * 3] * 4
    statuses = [SolveStatus.CONVERGED, SolveStatus.MAX_ITER, SolveStatus.ACCEPTABLE,
                SolveStatus.CONVERGED]  # fmt: skip
    results = [_result(s, c) for s, c in zip(statuses, [3.0, 0.5, 1.0, 2.0], strict=True)]
    ranked, failed = _rank(designs, results, ("a", "b", "c"))
    assert [c.total_cost for c in ranked] == [1.0, 2.0, 3.0]
    assert [c.rank for c in ranked] == [1, 2, 3]
    assert [(c.rank, c.status) for c in failed] == [(None, SolveStatus.MAX_ITER)]
    assert isinstance(ranked[0], Candidate)


@pytest.mark.numerical  # the tiny co-design (and its selection) solve
def test_cancel_stops_the_pool(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    tiny: tuple[tuple[TaskSpec, ...], SolveResult],
) -> None:
    tasks, codesign = tiny
    progress: list[int] = []
    result = select_components(
        fixed_design_problem(arm3, tasks, SETUP),
        codesign,
        catalogue,
        friction,
        settings=SelectionSettings(workers=2),
        on_progress=lambda done, _: progress.append(done),
        cancel=lambda: len(progress) > 1,
    )
    designs = math.prod(map(len, result.options_per_joint))
    assert result.cancelled
    assert 1 <= len(result.candidates) + len(result.failed) < designs


# -- estimate and best-first search ----------------------------------------------------------------


@pytest.mark.numerical  # the tiny co-design (and its selection) solve
def test_the_estimate_with_the_codesign_actuators_is_the_codesign_cost(
    arm3: RobotModel, tiny: tuple[tuple[TaskSpec, ...], SolveResult]
) -> None:
    from codesign.selection.estimate import CodesignMotion

    _, codesign = tiny
    estimate = CodesignMotion(arm3, codesign, SETUP).evaluate(codesign.actuators)
    energies = [task.energy for task in codesign.tasks]
    assert estimate.mean_energy == pytest.approx(float(np.mean(energies)), rel=1e-4)
    assert estimate.cost == pytest.approx(codesign.total_cost, rel=1e-4)


def test_the_search_stops_once_no_estimate_can_beat_the_best() -> None:
    from codesign.selection.search import SearchPlan, _stop_reason

    plan = SearchPlan(estimate_error=0.05, max_solved=3, wave=2)
    estimates, order = [10.0, 10.4, 10.6, 12.0], [0, 1, 2, 3]
    assert _stop_reason(order, 2, 10.1, estimates, plan) == ""  # 10.6 x 0.95 < 10.1
    stop = _stop_reason(order, 2, 10.0, estimates, plan)  # 10.6 x 0.95 = 10.07 >= 10
    assert stop.startswith("2 of 4 designs re-optimised: the next estimate 10.6 less 5.0%")
    assert _stop_reason(order, 3, 9.0, estimates, plan).startswith("3 of 4")  # 11.4 >= 9
    assert _stop_reason(order, 3, 12.0, estimates, plan).startswith("work limit: 3 of 4")
    assert _stop_reason(order, 4, 12.0, estimates, plan) == "every design re-optimised (4)"
    # a wider error (a solved design lay 20 % below its estimate) keeps the search going
    assert _stop_reason(order, 2, 10.0, estimates, plan, 0.2) == ""


def test_the_bound_assumes_one_and_a_half_times_the_largest_share_seen() -> None:
    from codesign.selection.search import SearchPlan, _stop_reason, assumed_share

    plan = SearchPlan(estimate_error=0.02, max_solved=10, wave=2)
    assert assumed_share(plan, 0.0) == 0.02  # the floor before any share is measured
    error = assumed_share(plan, 0.02)  # the best two lay 2 % below their estimates
    assert error == pytest.approx(0.03)
    estimates, order = [100.0, 101.0, 102.5, 104.0], [0, 1, 2, 3]
    assert _stop_reason(order, 2, 99.5, estimates, plan, error) == ""  # 102.5 x 0.97 < 99.5
    assert _stop_reason(order, 3, 99.5, estimates, plan, error).startswith("3 of 4")  # 100.9
    assert _stop_reason(order, 2, 99.0, estimates, plan, error).startswith("2 of 4")  # 99.4


def test_a_design_starts_from_the_cheapest_solved_one_a_joint_away() -> None:
    from codesign.selection.search import neighbour

    far, near, cheaper = object(), object(), object()
    found = [(("a", "b", "c"), 5.0, far), (("x", "b", "c"), 9.0, near)]
    assert neighbour(("x", "y", "c"), found) is near  # one joint away from it, two from far
    found.append((("x", "y", "z"), 8.0, cheaper))
    assert neighbour(("x", "y", "c"), found) is cheaper  # also one away, and cheaper
    assert neighbour(("x", "b", "c"), found) is near  # the same parts: no joint away
    assert neighbour(("q", "r", "s"), found) is None  # none close: the co-design's motion


@pytest.mark.slow
@pytest.mark.numerical
def test_the_best_first_winner_is_the_full_enumeration_winner(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    tiny: tuple[tuple[TaskSpec, ...], SolveResult],
    selected: dict[int, SelectionResult],
) -> None:
    tasks, codesign = tiny
    full = select_components(
        fixed_design_problem(arm3, tasks, SETUP), codesign, catalogue, friction,
        settings=SelectionSettings(neighbours=1, workers=1, estimate_error=1.0),
    )  # fmt: skip
    best_first = selected[1]
    assert full.solved == full.estimated and full.search_stop.startswith("every design")
    assert full.winner is not None and best_first.winner is not None
    assert full.winner.part_numbers == best_first.winner.part_numbers
    # Every design the search left unsolved is, re-optimised, no better than its winner.
    solved = {c.part_numbers for c in (*best_first.candidates, *best_first.failed)}
    skipped = [c for c in full.candidates if c.part_numbers not in solved]
    assert all(c.total_cost >= best_first.winner.total_cost for c in skipped)
    assert best_first.solved < full.solved, "the search should have stopped early"
