"""A sparse matrix that is banded but for a few dense rows and columns, solved by LAPACK's
banded LU and the Schur complement of the dense part.

An inner problem's KKT system couples each interval only with its neighbours, except through
the task's duration, which every interval's rows use: without its row and column, the reverse
Cuthill-McKee order leaves a bandwidth of 28 on arm3 at N_p 35 (712 rows). SuperLU spends
most of its time there on set-up; the banded LU took 1.08 ms per system against its 2.21
(docs/decisions.md, "The inner KKT systems by bordered banded LU").

`bordered_band_solve` says None, and the caller takes its general path, where this shape does
not hold (too many dense columns, too wide a band) or where the banded block or the Schur
complement is singular to working precision (a degenerate active set).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy import sparse
from scipy.linalg import lapack
from scipy.sparse.csgraph import reverse_cuthill_mckee

Matrix = npt.NDArray[np.float64]

DENSE_COLUMN = 64
"""A column with more entries than this is part of the border (an interval's own columns have
at most 16 on a 6-DoF arm; the duration's has one per interval row)."""
MAX_BORDER = 4
"""More dense columns than this and the matrix is not of this shape (a many-task system)."""
MAX_BANDWIDTH_SHARE = 0.1
"""A band wider than this share of the rows is not worth a banded LU."""
PIVOT_FLOOR = 1e-13
"""A pivot below this share of the largest is a singular block."""
RESIDUAL_TOLERANCE = 1e-9
"""The largest residual accepted, relative to |matrix| |solution| + |right|."""


def bordered_band_solve(matrix: sparse.spmatrix, right: Matrix) -> Matrix | None:
    """matrix^-1 right for a structurally symmetric, banded-but-bordered `matrix`; None where
    that shape does not hold or a block is singular (see the module)."""
    entries = sparse.coo_matrix(matrix)
    entries.sum_duplicates()  # one entry per place: the blocks below are filled by assignment
    size = entries.shape[0]
    border = np.flatnonzero(np.bincount(entries.col, minlength=size) > DENSE_COLUMN)
    if border.size > MAX_BORDER:
        return None
    inner = np.ones(size, dtype=bool)
    inner[border] = False
    kept = np.flatnonzero(inner)
    position = np.full(size, -1, dtype=np.int64)
    position[kept] = np.arange(kept.size)
    rows, columns, values = entries.row, entries.col, entries.data
    both = inner[rows] & inner[columns]
    block = sparse.csr_matrix(
        (values[both], (position[rows[both]], position[columns[both]])),
        shape=(kept.size, kept.size),
    )
    order = reverse_cuthill_mckee(block, symmetric_mode=True)
    rank = np.empty(kept.size, dtype=np.int64)
    rank[order] = np.arange(kept.size)
    row_rank, column_rank = rank[position[rows[both]]], rank[position[columns[both]]]
    width = int(np.abs(row_rank - column_rank).max(initial=0))
    if width > MAX_BANDWIDTH_SHARE * size:
        return None
    band = np.zeros((3 * width + 1, kept.size))  # LAPACK's storage, with room for the fill
    band[2 * width + row_rank - column_rank, column_rank] = values[both]
    slot = np.full(size, -1, dtype=np.int64)
    slot[border] = np.arange(border.size)
    to_border = inner[rows] & ~inner[columns]
    from_border = ~inner[rows] & inner[columns]
    within = ~inner[rows] & ~inner[columns]
    right_of = np.zeros((kept.size, border.size))
    right_of[rank[position[rows[to_border]]], slot[columns[to_border]]] = values[to_border]
    below = np.zeros((border.size, kept.size))
    below[slot[rows[from_border]], rank[position[columns[from_border]]]] = values[from_border]
    corner = np.zeros((border.size, border.size))
    corner[slot[rows[within]], slot[columns[within]]] = values[within]
    stacked = np.hstack([right[kept][order], right_of])
    factors, _, solved, info = lapack.dgbsv(width, width, band, stacked)
    pivots = np.abs(factors[2 * width])
    if info != 0 or pivots.min(initial=np.inf) <= PIVOT_FLOOR * pivots.max(initial=0.0):
        return None
    columns_right = right.shape[1]
    kept_part, border_part = solved[:, :columns_right], solved[:, columns_right:]
    solution = np.empty((size, columns_right))
    if border.size:
        schur = corner - below @ border_part
        if np.linalg.cond(schur) > 1.0 / PIVOT_FLOOR:
            return None
        border_solution = np.linalg.solve(schur, right[border] - below @ kept_part)
        kept_part = kept_part - border_part @ border_solution
        solution[border] = border_solution
    solution[kept[order]] = kept_part
    return solution if _accurate(matrix, solution, right) else None


def _accurate(matrix: sparse.spmatrix, solution: Matrix, right: Matrix) -> bool:
    if not np.isfinite(solution).all():
        return False
    residual = np.abs(matrix @ solution - right).max(initial=0.0)
    scale = abs(matrix).max() * np.abs(solution).max(initial=0.0) + np.abs(right).max(initial=0.0)
    return bool(residual <= RESIDUAL_TOLERANCE * scale)
