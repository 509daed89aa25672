"""The gearhead-strength row is in the co-design NLP and binds (`catalogue.gearhead_torque_model`).

With the `efficiency` friction model the default run's co-design put the shoulder's peak joint
torque 32 % above the fitted strength T_int(m, n) when nothing limited it (N_p 35, 50 tasks),
and selection then found no gearhead for it. Here a small problem that does the same: the paper
session's first 3 tasks at N_p 20 with w_t = 20 (faster motions, higher torques). The peak joint
torque is read from the returned trajectories (n tau_m at every node, which the torque defects
tie to Pinocchio's inverse dynamics) and the strength from the catalogue fit, not from the row.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from catalogues.friction import PAPER_PAIRINGS
from catalogues.gearhead_torque import fit_gearhead_torque
from catalogues.loading import load_catalogue
from codesign.ocp.results import SolveResult
from codesign.solvers.solve import optimise_trajectories, solve_problem
from sessions import default_session, with_overrides
from sessions.runs.inputs import problem_inputs

FEASIBILITY = 1e-6
"""Relative excess over T_int the solver's tolerance allows (tol 1e-6 on normalised rows)."""


def _solve(model: str, solver: str = "fatrop") -> SolveResult:
    spec = with_overrides(default_session(), tasks=3, points=20, w_t=20.0)
    catalogue = dataclasses.replace(
        spec.catalogue, friction_model="efficiency", gearhead_torque_model=model
    )
    options = dataclasses.replace(spec.solver, codesign_solver=solver)
    inputs = problem_inputs(dataclasses.replace(spec, catalogue=catalogue, solver=options))
    result = solve_problem(inputs.problem)
    assert result.converged, result.warnings
    assert result.max_dynamics_residual < 1e-5
    return result


def _peak_over_strength(result: SolveResult) -> np.ndarray:
    """max |n tau_m| / T_int(m, n) per joint over every node of every task."""
    law = fit_gearhead_torque(load_catalogue(), extra_pairings=PAPER_PAIRINGS)
    design = result.design
    motor_torque = np.vstack([task.tau_m for task in result.tasks])
    peak = np.max(np.abs(motor_torque), axis=0) * design.gear_ratio
    return peak / law(design.motor_mass, design.gear_ratio)


@pytest.fixture(scope="module")
def unlimited() -> SolveResult:
    return _solve("none")


def test_without_the_limit_the_shoulder_outgrows_its_gearhead(unlimited) -> None:
    assert _peak_over_strength(unlimited)[1] > 1.1  # 1.17 measured
    assert all(np.isinf(act.gearhead_peak_torque) for act in unlimited.actuators)


@pytest.mark.parametrize("solver", ["fatrop", "ipopt"])
def test_fitted_limit_holds_and_binds(unlimited, solver) -> None:
    limited = _solve("fitted", solver)
    ratio = _peak_over_strength(limited)
    assert np.all(ratio <= 1.0 + FEASIBILITY), ratio
    assert ratio[1] > 1.0 - 1e-4, ratio  # active at the shoulder: it is what moved the design
    # The limit costs something: the unlimited optimum is not feasible for it.
    assert limited.total_cost > unlimited.total_cost
    fitted = [float(act.gearhead_peak_torque) for act in limited.actuators]
    assert np.all(np.isfinite(fitted))


def test_fixed_design_solves_leave_the_law_out(unlimited) -> None:
    """Trajectory optimisation with a fixed continuous design (Table I case 2, validation)
    keeps the actuation model's own limits only (`codesign.solvers.solve.without_gearhead_law`)."""
    spec = with_overrides(default_session(), tasks=1, points=20)
    inputs = problem_inputs(spec)
    problem = inputs.problem
    actuators = problem.actuation.for_design(problem.initial_design)
    assert all(np.isfinite(float(act.gearhead_peak_torque)) for act in actuators)
    result = optimise_trajectories(problem, actuators, design=problem.initial_design)
    assert result.converged
    assert all(np.isinf(act.gearhead_peak_torque) for act in result.actuators)
