"""The decomposed co-design's KKT solves on a degenerate active set (dependent rows)."""

import numpy as np
from scipy import sparse

from codesign.solvers.decomposed import kkt_solve
from codesign.solvers.decomposed.kkt_solve import solve_kkt


def _kkt(hessian: np.ndarray, constraint: np.ndarray) -> sparse.csc_matrix:
    rows = constraint.shape[0]
    return sparse.csc_matrix(
        np.block([[hessian, constraint.T], [constraint, np.zeros((rows, rows))]])
    )


def test_a_duplicated_active_row_gives_the_reduced_hessian_of_the_single_row(monkeypatch) -> None:
    rng = np.random.default_rng(3)
    hessian = np.diag([2.0, 3.0, 5.0])
    row = np.array([[1.0, -1.0, 0.5]])
    coupling = rng.normal(size=(3, 2))
    single = _kkt(hessian, row)
    right_single = np.vstack([coupling, [[0.7, -0.2]]])
    expected = right_single.T @ solve_kkt(single, right_single, 3)

    def dense(*_args: object, **_kwargs: object) -> None:
        raise AssertionError("a singular KKT matrix went to the dense least-squares solve")

    monkeypatch.setattr(kkt_solve.np.linalg, "lstsq", dense)
    doubled = _kkt(hessian, np.vstack([row, row]))  # exactly singular: the LU refuses it
    right_doubled = np.vstack([coupling, [[0.7, -0.2]], [[0.7, -0.2]]])
    got = right_doubled.T @ solve_kkt(doubled, right_doubled, 3)
    # The two copies share the single row's multiplier: the reduced quantity is the same.
    np.testing.assert_allclose(got, expected, rtol=1e-6, atol=1e-8)


def test_a_regular_kkt_system_is_solved_exactly() -> None:
    hessian = np.array([[4.0, 1.0], [1.0, 3.0]])
    matrix = _kkt(hessian, np.array([[1.0, 2.0]]))
    right = np.array([[1.0], [2.0], [3.0]])
    np.testing.assert_allclose(matrix @ solve_kkt(matrix, right, 2), right, atol=1e-12)
