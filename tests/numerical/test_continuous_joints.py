"""Continuous joints: no position bound rows, both solvers on one NLP, NaN found before fatrop.

A continuous joint's limits are (-inf, inf); the fatrop stage functions once normalised every
joint's position by the centre of its range, which is NaN for such a joint, and fatrop then spun
for 600 s without calling back (no Ctrl-C, no cancel). The robot here is arm3 with its base yaw
made continuous (`tests/data/urdf/arm3_continuous.urdf`).
"""

from __future__ import annotations

import dataclasses
import time

import casadi as ca
import numpy as np
import pytest

import codesign.solvers.fatrop.stage_functions as stage_functions
from codesign.model.design import Design
from codesign.model.tasks import random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveStatus
from codesign.ocp.transcription import Transcription, position_bounds
from codesign.solvers.fatrop.builder import StageCodesign
from codesign.solvers.fatrop.layout import StageLayout
from codesign.solvers.fatrop.regularity import describe_row
from codesign.solvers.solve import ProblemSetup, SolverOptions, solve_problem
from sessions import default_session
from sessions.runs.inputs import problem_inputs
from tests.helpers import DATA_DIR

CONTINUOUS_URDF = DATA_DIR / "urdf" / "arm3_continuous.urdf"


@pytest.fixture(scope="module")
def inputs():
    spec = default_session("quick")
    robot = dataclasses.replace(spec.robot, urdf=str(CONTINUOUS_URDF), urdf_path=CONTINUOUS_URDF)
    spec = dataclasses.replace(spec, robot=robot)
    return problem_inputs(spec)


def _setup(solver: str, points: int = 12) -> ProblemSetup:
    # Tight tolerances: the comparison is of optima, not of where each solver chose to stop.
    options = SolverOptions(codesign_solver=solver, tol=1e-8, acceptable_tol=1e-8)
    return ProblemSetup(transcription=Transcription(points=points), solver=options)


def test_unbounded_joints_get_no_position_bound(inputs) -> None:
    robot = inputs.robot
    assert robot.limited_joints.tolist() == [1, 2]  # base_yaw (index 0) is continuous
    lower, upper = position_bounds(robot)
    assert lower[0] == -np.inf and upper[0] == np.inf
    assert np.isfinite(lower[1:]).all() and np.isfinite(upper[1:]).all()
    kind = stage_functions.interval_stage(robot, inputs.actuation, Transcription(), 2)
    layout = StageLayout(3, 1, 12, 2, limited=2)
    assert kind.rows == layout.nx + layout.path_rows(2)  # 2 position rows, not 3, per inner node
    rng = np.random.default_rng(1)
    x, u = rng.uniform(0.5, 1.5, 13), rng.uniform(-1.0, 1.0, 6)
    par = rng.uniform(0.5, 1.5, kind.parameters.size)
    rows, cost = kind.value(x, u, par)
    assert np.isfinite(np.asarray(rows)).all() and np.isfinite(float(cost))


def test_continuous_robot_codesigns_on_fatrop_and_ipopt_to_one_optimum(inputs) -> None:
    """Both converge without a fallback; each accepts the other's optimum as its own.

    With 2 tasks the co-design has several local optima a fraction of a per cent apart in cost
    (plain arm3 too), so from one start the two solvers may settle in neighbouring ones. That
    the two transcriptions are one NLP shows when IPOPT, started at fatrop's optimum, stays
    there: same design to 1 %, same cost to 0.1 %.
    """
    tasks = random_tasks(inputs.robot, 2, seed=11)
    start = Design.uniform(3, 0.8, 15.0)
    fatrop, ipopt = (
        solve_problem(
            CodesignProblem(
                inputs.robot, tuple(tasks), inputs.actuation, start, inputs.bounds, _setup(solver)
            )
        )
        for solver in ("fatrop", "ipopt")
    )
    assert fatrop.status is SolveStatus.CONVERGED and not fatrop.warnings  # no IPOPT fallback
    assert fatrop.return_code == "fatrop: Solve_Succeeded"
    assert ipopt.status is SolveStatus.CONVERGED
    assert fatrop.max_constraint_violation < 1e-6
    assert fatrop.total_cost == pytest.approx(ipopt.total_cost, rel=5e-3)
    confirmed = solve_problem(
        CodesignProblem(
            inputs.robot,
            tuple(tasks),
            inputs.actuation,
            fatrop.design,
            bounds=inputs.bounds,
            setup=_setup("ipopt"),
        ),
        warm_start=fatrop,
    )
    assert confirmed.status is SolveStatus.CONVERGED
    np.testing.assert_allclose(confirmed.design.vector, fatrop.design.vector, rtol=1e-2)
    assert confirmed.total_cost == pytest.approx(fatrop.total_cost, rel=1e-3)


def test_a_nan_in_a_stage_function_fails_fast_and_names_the_row(inputs, monkeypatch) -> None:
    """The bound rows as they were before the fix (NaN): a named failure, then IPOPT."""
    monkeypatch.setenv("CODESIGN_NATIVE", "0")  # a fresh, interpreted build of the bad rows
    real = stage_functions.position_bound_rows
    monkeypatch.setattr(
        stage_functions,
        "position_bound_rows",
        lambda robot, q: real(robot, q) * ca.DM.nan(),
    )
    setup = _setup("fatrop", points=9)  # a shape no other test compiled (own cache entry)
    tasks = random_tasks(inputs.robot, 2, seed=11)
    started = time.perf_counter()
    chain = StageCodesign(inputs.robot, tuple(tasks), setup, inputs.actuation, inputs.bounds)
    failed = chain.solve(
        inputs.actuation.for_design(Design.uniform(3, 0.8, 15.0)),
        Design.uniform(3, 0.8, 15.0),
        None,
        None,
        None,
    )
    assert time.perf_counter() - started < 30.0
    assert failed.status is SolveStatus.FAILED
    assert "nlp_g output g is NaN at row" in failed.return_code
    assert "inner-node position bound" in failed.return_code
    result = solve_problem(
        CodesignProblem(
            inputs.robot,
            tuple(tasks),
            inputs.actuation,
            Design.uniform(3, 0.8, 15.0),
            bounds=inputs.bounds,
            setup=setup,
        )
    )
    assert result.status is SolveStatus.CONVERGED  # IPOPT's transcription has no such row
    assert any("is NaN at row" in w and "solved again with IPOPT" in w for w in result.warnings)


def test_rows_are_described_in_the_words_of_the_stage_chain() -> None:
    layout = StageLayout(3, 2, 8, 2, limited=2)  # stages of 2, 2, 2, 1 intervals + boundary
    first_path = layout.nx
    assert describe_row(layout, 0) == "task 0, stage 0: dynamics gap"
    assert describe_row(layout, first_path) == "task 0, stage 0: actuator limit row"
    position = first_path + layout.limit_rows(2)  # 3 joints, 2 intervals
    assert describe_row(layout, position) == "task 0, stage 0: inner-node position bound"
    assert describe_row(layout, position + 2) == "task 0, stage 0: inner-node speed bound"
    assert describe_row(layout, int(layout.row_offsets[5])).startswith("task 1, stage 0")
