"""The "auto" co-design method: which method a session of a given size and robot gets."""

from __future__ import annotations

import dataclasses

import pytest

from codesign.ocp.setup import SolverOptions
from codesign.solvers.methods import Decomposed, Monolithic, auto_method, codesign_method
from sessions import default_session, with_overrides
from sessions.runs.inputs import problem_inputs


@pytest.mark.parametrize(
    ("tasks", "joints", "method"),
    [
        (1, 3, "monolithic"),
        (5, 3, "monolithic"),
        (9, 3, "monolithic"),
        (10, 3, "decomposed"),
        (200, 3, "decomposed"),
        (10, 5, "decomposed"),
        (1, 6, "monolithic"),
        (2, 6, "decomposed"),
        (50, 6, "decomposed"),
        (5, 7, "decomposed"),
    ],
)
def test_auto_picks_by_tasks_and_joints(tasks: int, joints: int, method: str) -> None:
    assert auto_method(tasks, joints) == method


def test_the_default_is_auto_and_the_paper_session_is_decomposed() -> None:
    assert SolverOptions().codesign_method == "auto"
    problem = problem_inputs(default_session()).problem
    assert len(problem.tasks) == 50
    assert isinstance(codesign_method(problem), Decomposed)
    small = problem_inputs(with_overrides(default_session(), tasks=3, points=12)).problem
    assert isinstance(codesign_method(small), Monolithic)


def test_a_named_method_is_taken_as_named() -> None:
    problem = problem_inputs(with_overrides(default_session(), tasks=3, points=12)).problem
    solver = dataclasses.replace(problem.setup.solver, codesign_method="decomposed")
    named = dataclasses.replace(problem, setup=dataclasses.replace(problem.setup, solver=solver))
    assert isinstance(codesign_method(named), Decomposed)
