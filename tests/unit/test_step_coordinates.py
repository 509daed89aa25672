"""The outer step's coordinates (masses relative, ratios in log) against finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from codesign.solvers.decomposed.outer import StepCoordinates

GAMMA = np.array([0.8, 0.3, 12.0, 44.0])
"""Two motor masses, then two gear ratios."""


def _value(gamma: np.ndarray) -> float:
    """A smooth, non-quadratic V: ratios act through n^2 and 1/n, as a gearhead's do."""
    mass, ratio = gamma[:2], gamma[2:]
    return float(
        np.sum(3.0 * mass**2 - mass[::-1] * mass)
        + np.sum(0.02 * ratio**2 + 40.0 / ratio)
        + mass[0] * np.log(ratio[1])
    )


def _gradient_and_hessian(gamma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """`_value`'s derivatives, by hand."""
    (m0, m1), (n0, n1) = gamma[:2], gamma[2:]
    gradient = np.array(
        [
            6 * m0 - 2 * m1 + np.log(n1),
            6 * m1 - 2 * m0,
            0.04 * n0 - 40 / n0**2,
            0.04 * n1 - 40 / n1**2 + m0 / n1,
        ]
    )
    hessian = np.zeros((4, 4))
    hessian[:2, :2] = [[6, -2], [-2, 6]]
    hessian[2, 2] = 0.04 + 80 / n0**3
    hessian[3, 3] = 0.04 + 80 / n1**3 - m0 / n1**2
    hessian[0, 3] = hessian[3, 0] = 1 / n1
    return gradient, hessian


def test_the_model_in_step_coordinates_is_the_chain_rule_of_the_one_in_gamma() -> None:
    coordinates = StepCoordinates(GAMMA)
    gradient, hessian = coordinates.model(*_gradient_and_hessian(GAMMA))

    def in_s(s: np.ndarray) -> float:
        return _value(coordinates.design(s))

    expected_gradient, expected_hessian = np.zeros(GAMMA.size), np.zeros((GAMMA.size,) * 2)
    h = 1e-4
    for i in range(GAMMA.size):
        e = np.zeros(GAMMA.size)
        e[i] = h
        expected_gradient[i] = (in_s(e) - in_s(-e)) / (2 * h)
        for j in range(GAMMA.size):
            f = np.zeros(GAMMA.size)
            f[j] = h
            expected_hessian[i, j] = (in_s(e + f) - in_s(e - f) - in_s(f - e) + in_s(-e - f)) / (
                4 * h**2
            )
    assert gradient == pytest.approx(expected_gradient, rel=1e-6, abs=1e-6)
    assert hessian == pytest.approx(expected_hessian, rel=1e-4, abs=1e-4)


def test_masses_move_by_their_share_and_ratios_by_a_factor() -> None:
    coordinates = StepCoordinates(GAMMA)
    moved = coordinates.design(np.array([0.5, -0.5, np.log(2.0), -np.log(4.0)]))
    assert moved == pytest.approx([1.2, 0.15, 24.0, 11.0])
    bounds = np.array([1.0, 0.1, 100.0, 1.0])
    assert coordinates.design(coordinates.of(bounds)) == pytest.approx(bounds)
    assert coordinates.of(GAMMA) == pytest.approx(np.zeros(GAMMA.size))
