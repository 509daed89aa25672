"""Fixed-design trajectory optimisations spread over a worker pool, one task per unit, give what
the serial task-by-task loop gives: the same solves, iterations and trajectories."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import PAPER_PAIRINGS, fit_friction
from catalogues.loading import load_catalogue
from codesign.model.design import Design, ParametricActuation
from codesign.model.tasks import random_tasks
from codesign.ocp.results import SolveStatus
from codesign.ocp.transcription import Transcription
from codesign.parallel import WorkerPool
from codesign.selection.reoptimise import FixedDesign, optimise_fixed_designs
from codesign.solvers.solve import ProblemSetup, optimise_trajectories
from tests.helpers import fixed_design_problem


@pytest.fixture(scope="module")
def problem(arm3):
    catalogue = load_catalogue()
    friction = fit_friction(catalogue, extra_pairings=PAPER_PAIRINGS)
    actuation = ParametricActuation(
        fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue)
    )
    tasks = random_tasks(arm3, 3, seed=5)
    setup = ProblemSetup(transcription=Transcription(points=10))
    designs = [Design.uniform(3, 0.8, 15.0), Design.uniform(3, 0.5, 30.0)]
    return tasks, setup, [(d, tuple(actuation.for_design(d))) for d in designs]


@pytest.fixture(scope="module")
def serial(arm3, problem):
    tasks, setup, designs = problem
    return [
        optimise_trajectories(fixed_design_problem(arm3, tasks, setup), actuators, design=design)
        for design, actuators in designs
    ]


def test_two_workers_reproduce_the_serial_loop(arm3, problem, serial) -> None:
    tasks, setup, designs = problem
    iterations, done = [], []
    with WorkerPool(2) as pool:
        spread = optimise_fixed_designs(
            arm3, tasks, [FixedDesign(actuators, design=d) for d, actuators in designs],
            setup=setup, pool=pool, on_iteration=iterations.append,
            on_design_done=lambda index, result: done.append(index),
        )  # fmt: skip
    assert sorted(done) == [0, 1]
    for ours, theirs in zip(spread, serial, strict=True):
        assert ours is not None and ours.status is theirs.status is SolveStatus.CONVERGED
        assert ours.iterations == theirs.iterations
        assert ours.total_cost == pytest.approx(theirs.total_cost, rel=1e-12)
        for mine, reference in zip(ours.tasks, theirs.tasks, strict=True):
            np.testing.assert_allclose(mine.tau_m, reference.tau_m, rtol=1e-10, atol=1e-12)
    # every iteration relayed once, numbered on across units as the serial loop numbers them
    assert len(iterations) == sum(len(r.iteration_log) for r in serial)
    numbers = [report.iteration for report in iterations]
    assert len(set(numbers)) == len(numbers)


def test_warm_starts_are_cut_to_each_task(arm3, problem, serial) -> None:
    tasks, setup, designs = problem
    design, actuators = designs[1]
    finer = dataclasses.replace(setup, transcription=Transcription(points=19))
    reference = optimise_trajectories(
        fixed_design_problem(arm3, tasks, finer), actuators, design=design, warm_start=serial[1]
    )
    (ours,) = optimise_fixed_designs(
        arm3, tasks, [FixedDesign(actuators, design, serial[1])], setup=finer, workers=2
    )
    assert ours is not None and ours.iterations == reference.iterations
    assert ours.total_cost == pytest.approx(reference.total_cost, rel=1e-12)


def test_a_cancel_keeps_the_tasks_before_the_first_missing_one(arm3, problem) -> None:
    tasks, setup, designs = problem
    design, actuators = designs[0]
    calls = []

    def cancel() -> bool:
        calls.append(True)
        return len(calls) > 1  # the first task starts, the rest are dropped

    (ours,) = optimise_fixed_designs(
        arm3, tasks, [FixedDesign(actuators, design)], setup=setup, workers=1, cancel=cancel
    )
    assert ours is not None and ours.status is SolveStatus.CANCELLED
    assert 1 <= len(ours.tasks) < len(tasks)
