"""Held-out validation, screened multistart and the run's warnings, on small real runs."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from codesign.solvers.solve import optimise_trajectories
from codesign.studies.compare import Case
from codesign.studies.multistart import coarse_problem
from sessions import default_session, with_overrides
from sessions.runs.batch_outputs import build_summary
from sessions.runs.pipeline import Stage, run_pipeline
from tests.helpers import fixed_design_problem

LATER = {Stage.SELECT, Stage.SIMULATE, Stage.BOM}


@pytest.fixture(scope="module")
def spec():
    return with_overrides(default_session("quick"), tasks=1)


def test_held_out_validation_solves_unseen_tasks_for_each_design(spec) -> None:
    held = with_overrides(spec, validate_tasks=2)
    outcome = run_pipeline(held, skip=LATER, workers=1)
    validation = outcome.comparison.validation
    assert validation is not None and validation.seed == spec.tasks.generate.seed + 1
    assert [row.label for row in validation.rows] == ["baseline", "codesign", "single_task"]
    training = outcome.inputs.tasks
    for task in validation.tasks:  # unseen: no held-out task is a training task
        assert all(not np.allclose(task.start, seen.start) for seen in training)
    single = outcome.comparison.case(Case.SINGLE_TASK).designs[0]
    codesign = outcome.codesign.design
    inputs = outcome.inputs
    for row, design in zip(validation.rows, (inputs.initial_design, codesign, single), strict=True):
        assert np.allclose(row.design.vector, design.vector)
        again = optimise_trajectories(  # an independent solve of the same held-out tasks
            fixed_design_problem(inputs.robot, validation.tasks, inputs.setup),
            inputs.actuation.for_design(design),
            design=design,
        )
        assert row.mean_cost == pytest.approx(again.mean_cost, rel=1e-6)
        assert row.result.status.usable
    summary = build_summary(outcome)
    rows = summary["validation"]["designs"]
    assert set(rows) == {"baseline", "codesign", "single_task"}
    assert rows["codesign"]["cost"] == pytest.approx(validation.row("codesign").mean_cost)
    assert summary["validation"]["tasks"] == 2


def test_screened_multistart_refines_the_best_coarse_start(spec) -> None:
    """Four starts co-designed at 6 points, the cheapest refined at the session's 12."""
    solver = dataclasses.replace(spec.solver, multistart=4, multistart_points=6)
    screened = dataclasses.replace(spec, solver=solver)
    skip = {Stage.COMPARE, *LATER}
    outcome = run_pipeline(screened, skip=skip, workers=1)
    spread = outcome.multistart
    assert spread is not None and len(spread.starts) == 4 and spread.screen_points == 6
    costs = [c for c, ok in zip(spread.costs, spread.usable, strict=True) if ok]
    assert spread.costs[spread.best_start] == min(costs)
    assert spread.worst_over_best == pytest.approx(max(costs) / min(costs))
    assert outcome.codesign.tasks[0].timepts.size == 12, "the kept co-design is the full one"
    assert spread.refined_cost == pytest.approx(outcome.codesign.total_cost)
    coarse = coarse_problem(outcome.inputs.problem, 6)
    assert coarse.setup.transcription.points == 6 and coarse.tasks == outcome.inputs.tasks
    summary = build_summary(outcome)["multistart"]
    assert summary["starts"] == 4 and summary["screen_points"] == 6
    assert summary["best_cost"] == pytest.approx(min(costs))
    assert len(summary["designs"]) == 4 and summary["designs"][0]["final"]


def test_the_summary_counts_tasks_that_missed_their_target(spec) -> None:
    """A co-design task that ends 70 mm from its target (as a poor local optimum does while
    reporting `converged`) is counted in Table I and left out of its on-target mean."""
    two = with_overrides(spec, tasks=2)
    outcome = run_pipeline(two, skip={Case.SINGLE_TASK, *LATER}, workers=1)
    comparison = outcome.comparison
    case = comparison.case(Case.CODESIGN)
    solve = case.solves[0]
    first = solve.tasks[0]
    miss = dataclasses.replace(first, position_error=0.07, cost=first.cost + 4900.0)
    solve = dataclasses.replace(solve, tasks=(miss, *solve.tasks[1:]))
    cost = case.cost.copy()
    cost[0] = miss.cost
    case = dataclasses.replace(case, solves=(solve,), cost=cost)
    cases = tuple(case if c.case is Case.CODESIGN else c for c in comparison.cases)
    doctored = dataclasses.replace(
        outcome, codesign=solve, comparison=dataclasses.replace(comparison, cases=cases)
    )
    summary = build_summary(doctored)
    row = summary["cases"]["codesign"]
    assert row["missed"] == 1 and row["missed_tasks"][0]["distance_m"] == pytest.approx(0.07)
    assert row["cost_on_target"] == pytest.approx(float(cost[1]))
    assert row["cost"] == pytest.approx(float(np.mean(cost)))
    assert summary["cases"]["baseline_to"]["missed"] == 0
    assert any("missed its target by 70.0 mm" in line for line in summary["warnings"])
