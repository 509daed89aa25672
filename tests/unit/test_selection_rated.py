"""Selection beyond the co-design's own motion, on one real co-design (arm3, 3 tasks, N_p 12):

- a pair the co-design's motion overloads within the margin is re-optimised under its ratings,
  ranks feasible, and the result (and its summary row) names it with what it cost;
- a pair that cannot hold the static load is rejected before any solve, whatever the margin;
- the best-first search with its stopping rule picks the full enumeration's winner.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import FrictionModel, fit_friction
from catalogues.records import Catalogue
from codesign.model.design import Design, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveResult
from codesign.ocp.setup import ProblemSetup
from codesign.ocp.transcription import Transcription
from codesign.selection.margins import Check, PairMargins
from codesign.selection.ranking import SelectionResult, SelectionSettings, select_components
from codesign.solvers.solve import solve_problem
from sessions.runs.report import candidate_rows, selection_row

SETUP = ProblemSetup(transcription=Transcription(points=12))
SHOULDER = 1

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def friction(catalogue: Catalogue) -> FrictionModel:
    return fit_friction(catalogue, kind="conservative")


@pytest.fixture(scope="module")
def codesign(
    arm3: RobotModel, catalogue: Catalogue, friction: FrictionModel
) -> tuple[CodesignProblem, SolveResult]:
    actuation = ParametricActuation(
        fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue)
    )
    tasks = tuple(random_tasks(arm3, 3, seed=1))
    problem = CodesignProblem(
        arm3, tasks, actuation, initial_design=Design.uniform(3, 0.8, 15), setup=SETUP
    )
    result = solve_problem(problem)
    assert result.status.usable and result.design is not None
    return problem, result


def _select(
    arm3: RobotModel,
    codesign: tuple[CodesignProblem, SolveResult],
    catalogue: Catalogue,
    friction: FrictionModel,
    **settings: float,
) -> SelectionResult:
    problem, result = codesign
    return select_components(
        problem, result, catalogue, friction,
        settings=SelectionSettings(neighbours=1, workers=1, **settings),  # type: ignore[arg-type]
    )  # fmt: skip


@pytest.fixture(scope="module")
def full(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    codesign: tuple[CodesignProblem, SolveResult],
) -> SelectionResult:
    """Every design re-optimised (estimate_error 1: the stopping rule never fires)."""
    return _select(arm3, codesign, catalogue, friction, estimate_error=1.0)


def _shoulder_pair(full: SelectionResult) -> PairMargins:
    """The screen's margins of the full enumeration winner's shoulder pair."""
    assert full.winner is not None
    motor, gearhead = full.winner.part_numbers[SHOULDER]
    return next(
        m
        for m in full.screened
        if (m.joint, m.motor_part, m.gearhead_part) == (SHOULDER, motor, gearhead)
    )


def _weakened(catalogue: Catalogue, part: str, rating: float) -> Catalogue:
    weak = dataclasses.replace(catalogue.gearhead(part), intermittent_torque=rating)
    gearheads = tuple(weak if g.part_number == part else g for g in catalogue.gearheads)
    return dataclasses.replace(catalogue, gearheads=gearheads)


def _uses(selection: SelectionResult, motor: str, gearhead: str) -> list:  # type: ignore[type-arg]
    return [
        c
        for c in (*selection.candidates, *selection.failed)
        if c.part_numbers[SHOULDER] == (motor, gearhead)
    ]


def test_best_first_search_picks_the_full_enumeration_winner(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    codesign: tuple[CodesignProblem, SolveResult],
    full: SelectionResult,
) -> None:
    best_first = _select(arm3, codesign, catalogue, friction)  # the default stopping rule
    assert full.solved == full.estimated and full.search_stop.startswith("every design")
    assert full.winner is not None and best_first.winner is not None
    assert best_first.winner.part_numbers == full.winner.part_numbers
    assert best_first.winner.total_cost == pytest.approx(full.winner.total_cost, rel=1e-6)
    assert best_first.solved < full.solved, best_first.search_stop
    assert "cannot beat the best cost" in best_first.search_stop
    # The rule's premise, measured: no exact cost lies further below its estimate than the
    # bound the search used (5 %, or the largest share it saw).
    shares = [
        (c.estimate.cost - c.total_cost) / c.estimate.cost
        for c in full.candidates
        if c.estimate is not None
    ]
    assert shares and max(shares) < 0.10, max(shares)
    # every design the search left unsolved is, re-optimised, no better than its winner
    solved = {c.part_numbers for c in (*best_first.candidates, *best_first.failed)}
    skipped = [c for c in full.candidates if c.part_numbers not in solved]
    assert skipped and all(c.total_cost >= best_first.winner.total_cost for c in skipped)


def test_a_pair_overloaded_within_the_margin_is_reoptimised_under_its_ratings(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    codesign: tuple[CodesignProblem, SolveResult],
    full: SelectionResult,
) -> None:
    pair = _shoulder_pair(full)
    peak = pair.margin(Check.GEARHEAD_PEAK_TORQUE)
    static = pair.margin(Check.STATIC_LOAD)
    assert peak is not None and static is not None
    rating = 0.85 * peak.value  # the co-design's motion is 18 % over it
    assert rating > 1.2 * static.value, "the weakened gearhead must still hold the arm"
    weak = _weakened(catalogue, pair.gearhead_part, rating)
    selection = _select(arm3, codesign, weak, friction, estimate_error=1.0)
    assert not any(r.gearhead_part == pair.gearhead_part for r in selection.rejections)
    using = _uses(selection, pair.motor_part, pair.gearhead_part)
    ranked = [c for c in using if c.rank is not None]
    assert ranked, [c.limit_violations for c in using]
    for candidate in ranked:
        assert candidate.result is not None and not candidate.limit_violations
        ratio = candidate.parts[SHOULDER].gearhead.ratio
        held = max(
            float(np.max(np.abs(ratio * t.tau_m[:, SHOULDER]))) for t in candidate.result.tasks
        )
        assert held <= rating * (1.0 + 1e-6)
        assert any("max intermittent torque" in r for r in candidate.reoptimised_under_ratings)
    (named,) = (
        p
        for p in selection.reoptimised_under_ratings
        if (p.joint, p.motor_part, p.gearhead_part)
        == (SHOULDER, pair.motor_part, pair.gearhead_part)
    )
    assert named.best_rank == min(c.rank for c in ranked)
    assert math.isfinite(named.energy_change) and math.isfinite(named.duration_change)
    best = next(c for c in ranked if c.rank == named.best_rank)
    assert (named.energy_change, named.duration_change) == best.cost_of_ratings
    # Against the same parts re-optimised without the lowered rating the cost moves little:
    # measured -0.24 % (the constrained solve found a slightly better local optimum).
    unconstrained = next(c for c in full.candidates if c.part_numbers == best.part_numbers)
    assert best.total_cost == pytest.approx(unconstrained.total_cost, rel=0.02)
    rows = candidate_rows(selection.candidates, arm3.joint_names)
    (row,) = (r for r in rows if r["rank"] == best.rank)
    assert row["reoptimised_under_ratings"] == list(best.reoptimised_under_ratings)
    assert row["ratings_energy_change_J"] == pytest.approx(named.energy_change)
    stored = selection_row(selection, arm3.joint_names)
    assert f"shoulder_pitch: {named.describe()}" in stored["reoptimised_under_ratings"]
    assert stored["estimated"] == selection.estimated and stored["solved"] == selection.solved
    # without the margin (the previous behaviour) the same pair is rejected unsolved
    strict = _select(arm3, codesign, weak, friction, limit_tolerance=0.0, max_designs=1)
    assert any(
        (r.joint, r.gearhead_part) == (SHOULDER, pair.gearhead_part) for r in strict.rejections
    )


def test_a_pair_that_cannot_hold_the_static_load_is_rejected_before_any_solve(
    arm3: RobotModel,
    catalogue: Catalogue,
    friction: FrictionModel,
    codesign: tuple[CodesignProblem, SolveResult],
    full: SelectionResult,
) -> None:
    pair = _shoulder_pair(full)
    static = pair.margin(Check.STATIC_LOAD)
    assert static is not None and static.value > 0.0
    weak = _weakened(catalogue, pair.gearhead_part, 0.9 * static.value)
    # a margin of 1000 % forgives every dynamic overload; the static load is never forgiven
    selection = _select(arm3, codesign, weak, friction, limit_tolerance=10.0, max_designs=1)
    reasons = [
        r.reason
        for r in selection.rejections
        if (r.joint, r.motor_part, r.gearhead_part)
        == (SHOULDER, pair.motor_part, pair.gearhead_part)
    ]
    assert any("no motion can avoid it" in r for r in reasons), reasons
    assert all(
        (p.motor.part_number, p.gearhead.part_number) != (pair.motor_part, pair.gearhead_part)
        for p in selection.options_per_joint[SHOULDER]
    )
    assert _uses(selection, pair.motor_part, pair.gearhead_part) == []
    assert not any(
        p.gearhead_part == pair.gearhead_part for p in selection.reoptimised_under_ratings
    )
