"""Saved fatrop solvers: a later process loads the built solver instead of building it.

Real compiles, real fatrop solves on a small co-design (2 tasks, 8 points), each in the test's
own cache directory; "a later process" is the same process with the per-process solver cache
emptied, which is what a new process starts with.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from codesign.model.design import Design
from codesign.model.tasks import random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.results import SolveStatus
from codesign.ocp.transcription import Transcription
from codesign.solvers.cache import SolverCache
from codesign.solvers.fatrop import saved
from codesign.solvers.fatrop.builder import StageCodesign
from codesign.solvers.native import native_enabled
from codesign.solvers.solve import ProblemSetup, solve_problem
from sessions import default_session
from sessions.runs.inputs import problem_inputs
from tests.helpers import file_size_limit

pytestmark = pytest.mark.skipif(not native_enabled(), reason="no C compiler")


@pytest.fixture(scope="module")
def inputs():
    return problem_inputs(default_session("quick"))


@pytest.fixture(scope="module")
def libraries(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """One cache folder for the module: the stage library is compiled once."""
    return tmp_path_factory.mktemp("cache")


@pytest.fixture
def cache(libraries: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """The module's cache folder without saved solvers, and a fresh process's solver cache."""
    shutil.rmtree(libraries / saved.FOLDER, ignore_errors=True)
    monkeypatch.setenv("CODESIGN_CACHE_DIR", str(libraries))
    monkeypatch.delenv("CODESIGN_NATIVE", raising=False)
    _new_process(monkeypatch)
    return libraries


def _solve(inputs, **options):
    setup = ProblemSetup(transcription=Transcription(points=8))
    tasks = random_tasks(inputs.robot, 2, seed=11)
    return solve_problem(
        CodesignProblem(
            inputs.robot, tuple(tasks), inputs.actuation, Design.uniform(3, 0.8, 15.0), setup=setup
        ),
        **options,
    )


def _new_process(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(StageCodesign, "cache", SolverCache(4))


def test_a_loaded_solver_solves_as_the_built_one(inputs, cache, monkeypatch) -> None:
    built = _solve(inputs)
    files = list((cache / saved.FOLDER).glob(f"*{saved.SUFFIX}"))
    assert len(files) == 1, "the built solver is saved"
    loads = []
    original = saved.load
    monkeypatch.setattr(saved, "load", lambda key: loads.append(original(key)) or loads[-1])
    _new_process(monkeypatch)
    loaded = _solve(inputs)
    assert loads and loads[0] is not None, "the second process loads it"
    assert built.status is SolveStatus.CONVERGED and loaded.status is SolveStatus.CONVERGED
    assert loaded.iterations == built.iterations
    assert np.array_equal(loaded.design.vector, built.design.vector)
    assert loaded.objective == built.objective


def test_a_loaded_solver_reports_and_can_be_cancelled(inputs, cache, monkeypatch) -> None:
    _solve(inputs)
    _new_process(monkeypatch)
    seen = []
    result = _solve(inputs, on_iteration=seen.append, cancel=lambda: len(seen) >= 4)
    assert result.status is SolveStatus.CANCELLED
    assert [report.iteration for report in seen] == list(range(4))
    assert all(np.isfinite(report.objective) for report in seen)


def test_a_failing_report_callback_surfaces_from_a_loaded_solver(inputs, cache, monkeypatch):
    _solve(inputs)
    _new_process(monkeypatch)

    def broken(report) -> None:
        raise ValueError("plot went away")

    with pytest.raises(ValueError, match="plot went away"):
        _solve(inputs, on_iteration=broken)


def test_a_corrupt_saved_solver_is_removed_and_rebuilt(inputs, cache, monkeypatch) -> None:
    built = _solve(inputs)
    (path,) = (cache / saved.FOLDER).glob(f"*{saved.SUFFIX}")
    path.write_bytes(b"not a solver")
    _new_process(monkeypatch)
    rebuilt = _solve(inputs)
    assert rebuilt.iterations == built.iterations
    assert path.exists() and path.read_bytes() != b"not a solver", "saved afresh"


def test_without_a_compiler_nothing_is_saved(inputs, cache, monkeypatch) -> None:
    monkeypatch.setenv("CODESIGN_NATIVE", "0")
    seen = []
    result = _solve(inputs, on_iteration=seen.append, cancel=lambda: len(seen) >= 3)
    assert result.status is SolveStatus.CANCELLED, "the Python probe still stops the solve"
    assert not list(cache.glob(f"**/*{saved.SUFFIX}"))


def test_the_folder_keeps_the_most_recently_used_within_its_bounds(tmp_path: Path) -> None:
    now = time.time()
    for age, size in enumerate([10, 20, 30, 40]):
        path = tmp_path / f"fatrop_{age}{saved.SUFFIX}"
        path.write_bytes(b"x" * size)
        os.utime(path, (now - age, now - age))
    removed = saved.prune(tmp_path, max_files=3, max_bytes=45)
    kept = sorted(p.name for p in tmp_path.glob(f"*{saved.SUFFIX}"))
    assert kept == [f"fatrop_0{saved.SUFFIX}", f"fatrop_1{saved.SUFFIX}"]
    assert len(removed) == 2


def test_scratch_files_left_by_a_killed_process_are_removed(tmp_path: Path) -> None:
    now = time.time()
    stale, fresh = tmp_path / ".scratch-killed", tmp_path / ".scratch-in-use"
    for path in (stale, fresh):
        path.write_bytes(b"x" * 10)
    os.utime(stale, (now - 2 * saved.SCRATCH_STALE_S, now - 2 * saved.SCRATCH_STALE_S))
    saved.prune(tmp_path)
    assert not stale.exists() and fresh.exists()


def test_a_full_disk_neither_spoils_nor_removes_a_saved_solver(inputs, cache, monkeypatch):
    """Loading writes nothing (the old scratch copy failed on a full disk and the good file was
    removed), and a save that does not fit leaves no file, whole or half (CasADi's own save
    truncated silently and the stub was renamed into place)."""
    built = _solve(inputs)
    (path,) = (cache / saved.FOLDER).glob(f"*{saved.SUFFIX}")
    good = path.read_bytes()
    _new_process(monkeypatch)
    with file_size_limit(1024):
        loaded = _solve(inputs)
    assert path.read_bytes() == good, "kept as it was"
    assert loaded.iterations == built.iterations
    path.unlink()
    _new_process(monkeypatch)
    with file_size_limit(1024):
        rebuilt = _solve(inputs)
    assert rebuilt.iterations == built.iterations
    assert not list((cache / saved.FOLDER).iterdir()), "no half file, no scratch file"
