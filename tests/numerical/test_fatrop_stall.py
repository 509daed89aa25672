"""A fatrop solve that stops iterating inside its first iteration is left behind and solved on
IPOPT (`codesign.solvers.fatrop.stall`): arm6, task 6 of the bundled arm6_paper session, cold,
at the design where the outer step of its single-task co-design took the elbow's gear ratio to
1 (before the guard, the compare stage of the default run waited on it for ever)."""

from __future__ import annotations

import time

import pytest

from codesign.model.design import Design
from codesign.ocp.results import SolveStatus
from codesign.solvers.branches import branch_starts
from codesign.solvers.decomposed.inner import TaskShare
from codesign.solvers.fatrop import stall
from codesign.solvers.fatrop.fixed import StageTrajectories
from codesign.solvers.solve import prepare_tasks
from sessions import default_session
from sessions.runs.inputs import problem_inputs

pytestmark = [pytest.mark.numerical, pytest.mark.slow]

ELBOW_AT_RATIO_ONE = [1.0, 1.0, 0.1, 0.1, 0.1, 0.1301]
ELBOW_AT_RATIO_ONE += [18.4635, 14.1284, 1.0, 13.2381, 25.3979, 1.6618]


def test_a_fatrop_call_stalled_in_its_first_iteration_fails_over_to_ipopt(monkeypatch) -> None:
    monkeypatch.setattr(stall, "STALL_FLOOR_SECONDS", 2.0)
    problem = problem_inputs(default_session("arm6_paper")).problem
    robot, setup = problem.robot, problem.setup
    task = prepare_tasks(robot, (problem.tasks[5],), setup)[0]
    start = branch_starts(robot, task)[0]
    design = Design.from_vector(ELBOW_AT_RATIO_ONE)
    actuators = problem.actuation.for_design(design)
    chain = StageTrajectories(robot, (start,), setup, actuators)
    chain.compiled_solver()  # the build is not the solve

    began = time.perf_counter()
    fatrop = chain.solve(actuators, design, None, None, None)
    assert fatrop.status is SolveStatus.FAILED
    assert "no iteration for" in fatrop.return_code
    assert time.perf_counter() - began < 2.0 + 3.0
    assert not chain.is_built(), "the stalled call's solver is not used again"

    # The decomposed co-design's inner solve of the task there (cold, from each IK branch).
    share = TaskShare(problem.with_tasks((task,)), [0])
    (outcome,) = share.evaluate(design.vector)
    assert outcome.usable and outcome.status is SolveStatus.CONVERGED
    assert outcome.violation < 1e-6
