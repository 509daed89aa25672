"""The trust-region subproblem against scipy's bounded minimiser and its own Cauchy point."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from codesign.solvers.decomposed.box_qp import cauchy_point, model_value, solve_box_qp


def _random_problem(seed: int, convex: bool) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    size = int(rng.integers(2, 13))
    basis = np.linalg.qr(rng.normal(size=(size, size)))[0]
    low = 0.1 if convex else -1.0
    eigenvalues = rng.uniform(low, 10.0, size)
    hessian = basis @ np.diag(eigenvalues) @ basis.T
    gradient = rng.normal(size=size) * 3.0
    lower, upper = -rng.uniform(0.05, 1.0, size), rng.uniform(0.05, 1.0, size)
    return gradient, hessian, lower, upper


def _scipy_best(gradient, hessian, lower, upper, starts: int) -> float:
    rng = np.random.default_rng(0)
    best = 0.0
    for _ in range(starts):
        start = rng.uniform(lower, upper)
        found = minimize(
            lambda s: model_value(gradient, hessian, s),
            start,
            jac=lambda s: gradient + hessian @ s,
            bounds=list(zip(lower, upper, strict=True)),
            method="L-BFGS-B",
            options={"ftol": 1e-15, "gtol": 1e-12},
        )
        best = min(best, float(found.fun))
    return best


@pytest.mark.parametrize("seed", range(8))
def test_convex_subproblem_reaches_the_minimum(seed: int) -> None:
    gradient, hessian, lower, upper = _random_problem(seed, convex=True)
    step = solve_box_qp(gradient, hessian, lower, upper)
    assert np.all(step >= lower) and np.all(step <= upper)
    reference = _scipy_best(gradient, hessian, lower, upper, starts=1)
    assert model_value(gradient, hessian, step) <= reference + 1e-9 * (1 + abs(reference))


def test_unconstrained_minimiser_inside_the_box_is_the_newton_step() -> None:
    hessian = np.array([[4.0, 1.0], [1.0, 3.0]])
    gradient = np.array([0.5, -0.2])
    step = solve_box_qp(gradient, hessian, np.full(2, -10.0), np.full(2, 10.0))
    np.testing.assert_allclose(step, -np.linalg.solve(hessian, gradient), rtol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_nonconvex_subproblem_beats_its_cauchy_point(seed: int) -> None:
    gradient, hessian, lower, upper = _random_problem(100 + seed, convex=False)
    step = solve_box_qp(gradient, hessian, lower, upper)
    assert np.all(step >= lower - 1e-15) and np.all(step <= upper + 1e-15)
    cauchy = model_value(gradient, hessian, cauchy_point(gradient, hessian, lower, upper))
    value = model_value(gradient, hessian, step)
    assert value <= cauchy + 1e-12
    # A local search of many starts finds at most a little more (a nonconvex box QP has
    # several local minima; the step is one of them or close).
    best = _scipy_best(gradient, hessian, lower, upper, starts=8)
    assert value <= 0.5 * best


def test_cauchy_point_decreases_along_steepest_descent() -> None:
    hessian = np.diag([1.0, -2.0])
    gradient = np.array([1.0, 1.0])
    lower, upper = np.full(2, -0.5), np.full(2, 0.5)
    point = cauchy_point(gradient, hessian, lower, upper)
    assert model_value(gradient, hessian, point) < 0.0
    assert np.all(point <= 0.0)
