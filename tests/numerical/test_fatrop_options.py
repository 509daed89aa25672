"""An option the installed fatrop does not know is an error, not a quiet retry on IPOPT."""

from __future__ import annotations

import pytest

from codesign.errors import EnvironmentProblem
from codesign.model.tasks import random_tasks, validate_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.setup import SolverOptions
from codesign.ocp.transcription import Transcription
from codesign.solvers.cache import SolverCache
from codesign.solvers.fatrop.builder import StageCodesign
from codesign.solvers.fatrop.chain import CACHE_SIZE
from codesign.solvers.solve import ProblemSetup, solve_problem
from sessions import default_session
from sessions.runs.inputs import problem_inputs


def test_an_unknown_fatrop_option_is_an_environment_error(monkeypatch):
    inputs = problem_inputs(default_session("quick"))
    known = SolverOptions.fatrop_options

    def with_unknown(self: SolverOptions) -> dict[str, object]:
        return {**known(self), "no_such_fatrop_option": 1}

    monkeypatch.setattr(SolverOptions, "fatrop_options", with_unknown)
    # A solver of its own (interpreted, not saved): the bad option must not reach other tests.
    monkeypatch.setattr(StageCodesign, "cache", SolverCache(CACHE_SIZE))
    monkeypatch.setenv("CODESIGN_NATIVE", "0")
    setup = ProblemSetup(transcription=Transcription(points=8))
    tasks = validate_tasks(inputs.robot, random_tasks(inputs.robot, 1, seed=3))
    with pytest.raises(EnvironmentProblem, match="no_such_fatrop_option"):
        solve_problem(
            CodesignProblem(
                inputs.robot, tasks, inputs.actuation, inputs.initial_design, inputs.bounds, setup
            )
        )
