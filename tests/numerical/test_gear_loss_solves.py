"""Solves with the load-dependent gear loss (`efficiency` friction model): both transcriptions.

The co-design runs on fatrop's stage chain and on IPOPT's sparse NLP, which share the interval
physics; a fixed design (IPOPT, actuators as parameters) must build the graph with the loss too,
or Pinocchio's recomputed torques would disagree with the solution. Small problems (2 tasks,
12 points).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import PAPER_PAIRINGS, fit_friction
from catalogues.loading import load_catalogue
from codesign.model.actuation import discrete_actuator
from codesign.model.design import Design, ParametricActuation
from codesign.model.tasks import random_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.transcription import Transcription
from codesign.solvers.solve import ProblemSetup, optimise_trajectories, solve_problem
from tests.helpers import fixed_design_problem

RESIDUAL_TOLERANCE = 1e-5  # N·m, as in test_problem


@pytest.fixture(scope="module")
def friction():
    return fit_friction(load_catalogue(), extra_pairings=PAPER_PAIRINGS, kind="efficiency")


@pytest.fixture(scope="module")
def actuation(friction) -> ParametricActuation:
    catalogue = load_catalogue()
    return ParametricActuation(fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue))


@pytest.fixture(scope="module")
def small(arm3):
    return random_tasks(arm3, 2, seed=11), ProblemSetup(transcription=Transcription(points=12))


def test_both_transcriptions_find_the_same_design(arm3, actuation, small) -> None:
    tasks, setup = small
    results = {}
    for solver in ("fatrop", "ipopt"):
        options = dataclasses.replace(setup.solver, codesign_solver=solver)
        results[solver] = solve_problem(
            CodesignProblem(
                arm3,
                tuple(tasks),
                actuation,
                Design.uniform(3, 0.8, 15.0),
                setup=dataclasses.replace(setup, solver=options),
            )
        )
    fatrop, ipopt = results["fatrop"], results["ipopt"]
    assert fatrop.converged and ipopt.converged
    for result in (fatrop, ipopt):
        assert result.max_dynamics_residual < RESIDUAL_TOLERANCE
        assert result.max_constraint_violation < 1e-6
        assert all(act.gear_efficiency < 1.0 for act in result.actuators)
    # The tolerances of test_stage_nlp's lossless comparison (a flat optimum in the ratios).
    assert fatrop.total_cost == pytest.approx(ipopt.total_cost, rel=2e-3)
    np.testing.assert_allclose(fatrop.design.vector, ipopt.design.vector, rtol=0.05, atol=0.01)


def test_fixed_catalogue_parts_carry_the_gear_loss(arm3, friction, small) -> None:
    """Selection's path: real parts as NLP parameters, the gearhead's own efficiency."""
    catalogue = load_catalogue()
    tasks, setup = small
    motor, gearhead = catalogue.motor("500267"), catalogue.gearhead("223084")
    lossy = [discrete_actuator(motor, gearhead, friction) for _ in range(3)]
    plain = [discrete_actuator(motor, gearhead) for _ in range(3)]
    lossy_result = optimise_trajectories(fixed_design_problem(arm3, tasks, setup), lossy)
    plain_result = optimise_trajectories(fixed_design_problem(arm3, tasks, setup), plain)
    assert lossy_result.converged and plain_result.converged
    # Pinocchio's torques with the loss agree with the solution: the graph had the loss.
    assert lossy_result.max_dynamics_residual < RESIDUAL_TOLERANCE
    assert lossy_result.tasks[0].energy != pytest.approx(plain_result.tasks[0].energy, rel=1e-3)


def test_codesign_with_gear_loss_converges_without_wandering() -> None:
    """fatrop's second-order corrections made the `efficiency` co-design wander: on the paper
    session's first 5 tasks at N_p 20 it took 601 iterations with them, 60 without
    (`codesign.ocp.setup.SolverOptions.fatrop_options`, max_soc)."""
    from sessions import default_session, with_overrides
    from sessions.runs.inputs import problem_inputs

    spec = with_overrides(default_session(), tasks=5, points=20)
    catalogue = dataclasses.replace(spec.catalogue, friction_model="efficiency")
    inputs = problem_inputs(dataclasses.replace(spec, catalogue=catalogue))
    result = solve_problem(inputs.problem)
    assert result.converged
    assert result.return_code.startswith("fatrop"), result.warnings  # no IPOPT retry
    assert result.iterations < 200
