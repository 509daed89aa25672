"""The sparse linear algebra of the inner problems' KKT systems: matrices as (row, column,
value) triplets, the sparse LU solve that falls back to a quasi-definite shift on a singular
(degenerate) active set, and the least-squares multipliers and stationarity residual of an
active set (used by `codesign.solvers.decomposed.sensitivity`)."""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import sparse
from scipy.sparse import linalg as sparse_linalg

from codesign.solvers.decomposed.bordered_band import bordered_band_solve

Vector = npt.NDArray[np.float64]
Matrix = npt.NDArray[np.float64]


REGULARISATION = 1e-10
"""The quasi-definite shift of a singular KKT matrix, relative to its largest entry."""


@dataclass(frozen=True, slots=True, eq=False)
class Entries:
    """A sparse matrix as (row, column, value) arrays."""

    rows: npt.NDArray[np.int64]
    columns: npt.NDArray[np.int64]
    values: Vector

    def pick(self, keep: npt.NDArray[np.bool_], rows: npt.NDArray, columns: npt.NDArray):
        """The kept entries, renumbered by `rows` and `columns` (maps from old to new)."""
        return Entries(rows[self.rows[keep]], columns[self.columns[keep]], self.values[keep])

    def transposed(self) -> Entries:
        return Entries(self.columns, self.rows, self.values)

    def shifted(self, rows: int, columns: int) -> Entries:
        return Entries(self.rows + rows, self.columns + columns, self.values)


def square_matrix(parts: Sequence[Entries], size: int) -> sparse.csc_matrix:
    """The square matrix of the summed entries."""
    rows = np.concatenate([part.rows for part in parts])
    columns = np.concatenate([part.columns for part in parts])
    values = np.concatenate([part.values for part in parts])
    return sparse.csc_matrix((values, (rows, columns)), shape=(size, size))


def positions(indices: npt.NDArray[np.int64], size: int) -> npt.NDArray[np.int64]:
    """Each of `size` positions' place in `indices`, -1 where absent."""
    positions = np.full(size, -1, dtype=np.int64)
    positions[indices] = np.arange(indices.size)
    return positions


def solve_kkt(matrix: sparse.csc_matrix, right: Matrix, primal: int) -> Matrix:
    """matrix^-1 right by sparse LU, for a KKT-shaped matrix whose first `primal` rows are the
    primal block. A singular one (a degenerate active set: dependent rows, as on arm6) is solved
    quasi-definite, [[H + d I, C^T], [C, -d I]] with d `REGULARISATION` of its largest entry,
    which keeps the sparse LU (a dense least-squares solve took 0.4 s per task there); dense
    least squares only if that fails too. The usual inner system (banded but for the task's
    duration) goes to the bordered banded LU first (`bordered_band`), about twice as fast."""
    banded = bordered_band_solve(matrix, right)
    if banded is not None:
        return banded
    for shift in (0.0, REGULARISATION * float(abs(matrix).max())):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", sparse_linalg.MatrixRankWarning)
                shifted = (
                    matrix if shift == 0.0 else matrix + _quasi_definite(matrix, primal, shift)
                )
                solution = np.asarray(sparse_linalg.splu(shifted.tocsc()).solve(right))
            if np.isfinite(solution).all():
                return solution
        except (RuntimeError, sparse_linalg.MatrixRankWarning):
            continue
    return np.linalg.lstsq(matrix.toarray(), right, rcond=None)[0]


def _quasi_definite(matrix: sparse.csc_matrix, primal: int, shift: float) -> sparse.dia_matrix:
    signs = np.ones(matrix.shape[0])
    signs[primal:] = -1.0
    return sparse.diags(shift * signs)


def least_squares_multipliers(constraint: Entries, count: int, gradient: Vector) -> Vector:
    """lambda minimising |gradient + C^T lambda| (C: `count` rows), by the augmented system
    [[I, C^T], [C, 0]] [r; lambda] = [-gradient; 0]."""
    size = gradient.size
    diagonal = np.arange(size)
    identity = Entries(diagonal, diagonal, np.ones(size))
    below = constraint.shifted(size, 0)
    system = square_matrix([identity, below, below.transposed()], size + count)
    right = np.concatenate([-gradient, np.zeros(count)])[:, None]
    return solve_kkt(system, right, size)[size:, 0]


def stationarity(constraint: Entries, multipliers: Vector, gradient: Vector) -> float:
    """The largest entry of gradient + C^T lambda."""
    residual = gradient + np.bincount(
        constraint.columns,
        weights=constraint.values * multipliers[constraint.rows],
        minlength=gradient.size,
    )
    return float(np.abs(residual).max(initial=0.0))
