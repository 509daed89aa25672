"""The engine names its own fields; a session's errors name the session keys that set them."""

from __future__ import annotations

import dataclasses

import pytest

from codesign.errors import EnvironmentProblem, TaskError
from codesign.ocp.setup import ProblemSetup
from codesign.ocp.size import ProblemSize, check_size
from codesign.studies.multistart import MultistartSettings
from sessions import default_session
from sessions.engine_names import CLI_OPTIONS, SESSION_KEYS, SIZE_KNOBS, session_terms
from sessions.runs.inputs import problem_inputs


def test_the_engine_speaks_its_own_field_names() -> None:
    with pytest.raises(TaskError, match=r"^ProblemSetup\.payload_mass must be >= 0 kg"):
        ProblemSetup(payload_mass=-1.0).validate()
    with pytest.raises(TaskError, match=r"^MultistartSettings\.starts must be >= 1"):
        MultistartSettings(starts=0).validate()


def test_a_session_names_its_keys_for_the_same_errors() -> None:
    spec = default_session("quick")
    light = dataclasses.replace(spec, robot=dataclasses.replace(spec.robot, payload_mass=-1.0))
    with pytest.raises(TaskError, match=r"^robot\.payload_mass must be >= 0 kg, got -1") as bad:
        problem_inputs(light)
    assert "ProblemSetup" not in str(bad.value)
    once = dataclasses.replace(spec, solver=dataclasses.replace(spec.solver, multistart=0))
    with pytest.raises(TaskError, match=r"^solver\.multistart must be >= 1, got 0"):
        problem_inputs(once)


def test_session_terms_renames_message_and_hint_and_keeps_the_rest() -> None:
    error = TaskError(
        "MultistartSettings.screen_points must be 0 or >= 3, got 2",
        hint="or set MultistartSettings.starts to 1",
    )
    renamed = session_terms(error)
    assert type(renamed) is TaskError and renamed is not error
    assert renamed.message == "solver.multistart_points must be 0 or >= 3, got 2"
    assert renamed.hint == "or set solver.multistart to 1"
    assert str(renamed) == f"{renamed.message} ({renamed.hint})"
    plain = TaskError("nothing to rename")
    assert session_terms(plain) is plain
    assert all("." in engine and "." in key for engine, key in SESSION_KEYS.items())


def test_the_size_advice_names_the_cli_options_in_a_session() -> None:
    huge = ProblemSize(tasks=5000, points=35, joints=3)
    with pytest.raises(TaskError) as raised:
        check_size(huge, available=1e9, knobs=SIZE_KNOBS)
    assert "--tasks/tasks.generate.count" in raised.value.hint


def test_the_worker_pool_messages_name_the_cli_options_in_a_session() -> None:
    missing = EnvironmentProblem(
        "WorkerPool(cluster=...) needs dask.distributed, which is not installed",
        hint="pip install 'codesign-tui[cluster]'",
    )
    assert session_terms(missing).message == (
        "--cluster needs dask.distributed, which is not installed"
    )
    died = EnvironmentProblem("a worker process died", hint="rerun with WorkerPool(workers=1)")
    assert session_terms(died).hint == "rerun with --workers 1"
    assert set(CLI_OPTIONS.values()) == {"--cluster", "--workers 1"}
