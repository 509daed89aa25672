"""A sparse matrix that is banded but for a few dense rows and columns, solved by LAPACK's
banded LU and the Schur complement of the dense part.

An inner problem's KKT system couples each interval only with its neighbours, except through
the task's duration, which every interval's rows use: without its row and column, the reverse
Cuthill-McKee order leaves a bandwidth of 28 on arm3 at N_p 35 (712 rows). SuperLU spends
most of its time there on set-up; the banded LU took 1.08 ms per system against its 2.21
(docs/decisions.md, "The inner KKT systems by bordered banded LU").

What depends only on the matrix's pattern (the border, the order, where each entry goes in the
banded storage) is worked out once per pattern and kept (`PLAN_CACHE` patterns per process, the
most recently used): a task's systems keep their pattern while its active set stays, which it
does over most outer iterations, so a solve is then the scatter of its values and LAPACK's.

`bordered_band_solve` says None, and the caller takes its general path, where this shape does
not hold (too many dense columns, too wide a band) or where the banded block or the Schur
complement is singular to working precision (a degenerate active set).
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import sparse
from scipy.linalg import lapack
from scipy.sparse.csgraph import reverse_cuthill_mckee

Matrix = npt.NDArray[np.float64]
Index = npt.NDArray[np.int64]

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
PLAN_CACHE = 256
"""Patterns whose plan a process keeps (about 100 kB each at arm3, N_p 35): two systems per task
for the 25 tasks of a worker's share at 50 tasks, with room for active sets that change. A
share larger than this cycles through the cache and plans every system, as without it."""


@dataclass(frozen=True, slots=True, eq=False)
class _Plan:
    """Where each stored entry of a matrix of one pattern goes (see the module)."""

    size: int
    border: Index
    """Rows and columns of the dense border."""
    ordered: Index
    """The other rows in banded order (the reverse Cuthill-McKee order of their block)."""
    width: int
    """Half-bandwidth of the banded block in that order."""
    band: tuple[Index, Index]
    """(entries, flat place in LAPACK's banded storage) of the banded block's entries."""
    right_of: tuple[Index, Index]
    """(entries, flat place) of the block's columns in the border."""
    below: tuple[Index, Index]
    """(entries, flat place) of the border's rows in the block."""
    corner: tuple[Index, Index]
    """(entries, flat place) of the border's own block."""


_plans: OrderedDict[bytes, _Plan | None] = OrderedDict()


def bordered_band_solve(matrix: sparse.spmatrix, right: Matrix) -> Matrix | None:
    """matrix^-1 right for a structurally symmetric, banded-but-bordered `matrix`; None where
    that shape does not hold or a block is singular (see the module)."""
    matrix = sparse.csc_matrix(matrix)
    matrix.sum_duplicates()  # one entry per place, sorted: the plan's order of the entries
    plan = _plan_for(matrix)
    if plan is None:
        return None
    values, kept, width = matrix.data, plan.ordered.size, plan.width
    band = _scattered((3 * width + 1, kept), values, plan.band)  # room for LAPACK's fill
    right_of = _scattered((kept, plan.border.size), values, plan.right_of)
    stacked = np.hstack([right[plan.ordered], right_of])
    factors, _, solved, info = lapack.dgbsv(width, width, band, stacked)
    pivots = np.abs(factors[2 * width])
    if info != 0 or pivots.min(initial=np.inf) <= PIVOT_FLOOR * pivots.max(initial=0.0):
        return None
    columns_right = right.shape[1]
    kept_part, border_part = solved[:, :columns_right], solved[:, columns_right:]
    solution = np.empty((plan.size, columns_right))
    if plan.border.size:
        below = _scattered((plan.border.size, kept), values, plan.below)
        corner = _scattered((plan.border.size, plan.border.size), values, plan.corner)
        schur = corner - below @ border_part
        if np.linalg.cond(schur) > 1.0 / PIVOT_FLOOR:
            return None
        border_solution = np.linalg.solve(schur, right[plan.border] - below @ kept_part)
        kept_part = kept_part - border_part @ border_solution
        solution[plan.border] = border_solution
    solution[plan.ordered] = kept_part
    return solution if _accurate(matrix, solution, right) else None


def _plan_for(matrix: sparse.csc_matrix) -> _Plan | None:
    """The kept plan of `matrix`'s pattern, made now if new (None: not of this shape)."""
    digest = hashlib.blake2b(digest_size=16)
    digest.update(np.int64(matrix.shape[0]).tobytes())
    digest.update(np.ascontiguousarray(matrix.indptr, dtype=np.int64).tobytes())
    digest.update(np.ascontiguousarray(matrix.indices, dtype=np.int64).tobytes())
    key = digest.digest()
    if key in _plans:
        _plans.move_to_end(key)
        return _plans[key]
    plan = _make_plan(matrix)
    _plans[key] = plan
    if len(_plans) > PLAN_CACHE:
        _plans.popitem(last=False)
    return plan


def _make_plan(matrix: sparse.csc_matrix) -> _Plan | None:
    size = matrix.shape[0]
    rows = matrix.indices.astype(np.int64)
    columns = np.repeat(np.arange(size, dtype=np.int64), np.diff(matrix.indptr))
    border = np.flatnonzero(np.diff(matrix.indptr) > DENSE_COLUMN)
    if border.size > MAX_BORDER:
        return None
    inner = np.ones(size, dtype=bool)
    inner[border] = False
    kept = np.flatnonzero(inner)
    position = np.full(size, -1, dtype=np.int64)
    position[kept] = np.arange(kept.size)
    both = np.flatnonzero(inner[rows] & inner[columns])
    block = sparse.csr_matrix(
        (np.ones(both.size), (position[rows[both]], position[columns[both]])),
        shape=(kept.size, kept.size),
    )
    order = reverse_cuthill_mckee(block, symmetric_mode=True)
    rank = np.full(size, -1, dtype=np.int64)  # a row's place in the banded order
    rank[kept[order]] = np.arange(kept.size)
    row_rank, column_rank = rank[rows[both]], rank[columns[both]]
    width = int(np.abs(row_rank - column_rank).max(initial=0))
    if width > MAX_BANDWIDTH_SHARE * size:
        return None
    slot = np.full(size, -1, dtype=np.int64)
    slot[border] = np.arange(border.size)
    to_border = np.flatnonzero(inner[rows] & ~inner[columns])
    from_border = np.flatnonzero(~inner[rows] & inner[columns])
    within = np.flatnonzero(~inner[rows] & ~inner[columns])
    count = border.size
    return _Plan(
        size=size,
        border=border,
        ordered=kept[order],
        width=width,
        band=(both, (2 * width + row_rank - column_rank) * kept.size + column_rank),
        right_of=(to_border, rank[rows[to_border]] * count + slot[columns[to_border]]),
        below=(from_border, slot[rows[from_border]] * kept.size + rank[columns[from_border]]),
        corner=(within, slot[rows[within]] * count + slot[columns[within]]),
    )


def _scattered(shape: tuple[int, int], values: Matrix, places: tuple[Index, Index]) -> Matrix:
    """A zero array of `shape` with `values[entries]` at their flat places."""
    entries, flat = places
    array = np.zeros(shape)
    array.flat[flat] = values[entries]
    return array


def _accurate(matrix: sparse.spmatrix, solution: Matrix, right: Matrix) -> bool:
    if not np.isfinite(solution).all():
        return False
    residual = np.abs(matrix @ solution - right).max(initial=0.0)
    scale = abs(matrix).max() * np.abs(solution).max(initial=0.0) + np.abs(right).max(initial=0.0)
    return bool(residual <= RESIDUAL_TOLERANCE * scale)
