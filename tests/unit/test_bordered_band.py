"""The bordered banded LU of the inner KKT systems against SuperLU, and where it declines."""

import numpy as np
import pytest
from scipy import sparse
from scipy.sparse import linalg as sparse_linalg

from codesign.solvers.decomposed.bordered_band import bordered_band_solve


def _chain_kkt(stages: int, seed: int, border: int = 1) -> sparse.csc_matrix:
    """A KKT matrix of a chain: per stage 4 primal variables and 2 rows coupling it to the
    next stage, shuffled; `border` dense variables (a duration) that every row uses."""
    rng = np.random.default_rng(seed)
    primal, rows = 4 * stages + border, 2 * (stages - 1)
    hessian = np.zeros((primal, primal))
    for k in range(stages):
        block = rng.normal(size=(4, 4))
        hessian[4 * k : 4 * k + 4, 4 * k : 4 * k + 4] = block @ block.T + np.eye(4)
    hessian[-border:, -border:] += np.eye(border) * 3.0
    constraint = np.zeros((rows, primal))
    for k in range(stages - 1):
        constraint[2 * k : 2 * k + 2, 4 * k : 4 * k + 8] = rng.normal(size=(2, 8))
    constraint[:, -border:] = rng.normal(size=(rows, border))
    full = np.block([[hessian, constraint.T], [constraint, np.zeros((rows, rows))]])
    order = rng.permutation(full.shape[0])
    return sparse.csc_matrix(full[np.ix_(order, order)])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_bordered_chain_is_solved_as_superlu_solves_it(seed: int) -> None:
    matrix = _chain_kkt(120, seed)
    right = np.random.default_rng(seed + 10).normal(size=(matrix.shape[0], 6))
    solution = bordered_band_solve(matrix, right)
    assert solution is not None, "the chain's shape holds: banded but for the border"
    expected = sparse_linalg.splu(matrix).solve(right)
    np.testing.assert_allclose(solution, expected, rtol=1e-9, atol=1e-9 * np.abs(expected).max())


def test_a_singular_matrix_is_declined() -> None:
    matrix = _chain_kkt(120, 4).tolil()
    matrix[5, :] = matrix[7, :]  # two equal rows
    right = np.ones((matrix.shape[0], 1))
    assert bordered_band_solve(matrix.tocsc(), right) is None


def test_a_dense_matrix_is_declined() -> None:
    dense = np.random.default_rng(5).normal(size=(80, 80))
    assert bordered_band_solve(sparse.csc_matrix(dense), np.ones((80, 1))) is None


def test_a_pattern_seen_before_is_solved_with_its_new_values() -> None:
    """The second matrix has the first one's pattern (its plan is kept) but other values."""
    first = _chain_kkt(60, 7)
    second = first.copy()
    second.data = np.random.default_rng(8).normal(size=second.data.size) + 3.0 * np.sign(
        second.data
    )
    right = np.random.default_rng(9).normal(size=(first.shape[0], 3))
    for matrix in (first, second, first):
        solution = bordered_band_solve(matrix, right)
        assert solution is not None
        expected = sparse_linalg.splu(matrix).solve(right)
        np.testing.assert_allclose(
            solution, expected, rtol=1e-8, atol=1e-9 * np.abs(expected).max()
        )
