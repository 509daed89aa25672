"""The whole stage-chain NLP assembled from mapped stage functions.

Each NLP function (objective, constraints, their derivatives, the Lagrangian Hessian) is a
handful of MX nodes: gather the stage variables by index, call the mapped stage function, and
scatter the stage blocks into the global vector or sparse matrix through an index permutation
worked out once in numpy. Building it therefore does not grow with the number of tasks, and the
Hessian is block diagonal by construction (one block per stage, as fatrop requires). The blocks
hold their structural nonzeros only, so an evaluation copies no zeros.

Parameter vector p: [vec(P_interval) (columns = interval stages), vec(P_boundary), p_final].
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.solvers.fatrop.layout import IntArray, StageLayout
from codesign.solvers.fatrop.stage_functions import StageFunctions

MIN_STAGES_PER_THREAD = 16
"""Fewer stages than this per thread are evaluated serially (a thread's start costs more)."""


@dataclass(frozen=True, slots=True)
class StageKinds:
    """The stage functions: one per interval-stage length, the boundary and the final stage."""

    intervals: tuple[tuple[int, StageFunctions], ...]
    """(intervals per stage, functions), e.g. ((2, ...), (1, ...)) when N_p - 1 is odd."""
    boundary: StageFunctions
    final: StageFunctions

    def _kinds(self) -> list[StageFunctions]:
        return [kind for _, kind in self.intervals] + [self.boundary, self.final]

    def functions(self) -> list[ca.Function]:
        """Every function, in a fixed order (the order `with_functions` expects)."""
        return [
            f
            for kind in self._kinds()
            for f in (kind.value, kind.jacobian, kind.gradient, kind.hessian)
        ]

    def with_functions(self, functions: list[ca.Function]) -> StageKinds:
        """The same kinds with their functions replaced (e.g. by compiled ones)."""
        kinds = []
        for index, kind in enumerate(self._kinds()):
            value, jacobian, gradient, hessian = functions[4 * index : 4 * index + 4]
            kinds.append(
                StageFunctions(value, jacobian, gradient, hessian, kind.rows, kind.parameters)
            )
        count = len(self.intervals)
        steps = [s for s, _ in self.intervals]
        return StageKinds(tuple(zip(steps, kinds[:count], strict=True)), *kinds[count:])


@dataclass(frozen=True, slots=True)
class _Group:
    """Stages of one kind: where their variables and rows sit, and their mapped functions."""

    kind: StageFunctions
    stages: IntArray
    states: IntArray
    """(nx, count) variable indices."""
    controls: IntArray
    next_states: IntArray | None
    rows: IntArray
    """(rows, count) constraint rows."""
    parameters: slice
    """Where this group's parameter matrix sits in p."""

    @property
    def count(self) -> int:
        return int(self.stages.size)

    @property
    def columns(self) -> IntArray:
        """(nx + nu, count) variable indices of [x; u] per stage."""
        return np.vstack([self.states, self.controls])


def _take(vector: ca.MX, indices: IntArray) -> ca.MX:
    """vector[indices] as a matrix of the indices' shape (column-major)."""
    rows, cols = indices.shape
    return ca.reshape(vector[indices.ravel(order="F").tolist()], rows, cols)


def _scatter(size: int, pieces: list[tuple[ca.MX, IntArray]], complete: bool = True) -> ca.MX:
    """A length-`size` vector whose entry positions[i] is the i-th nonzero of the pieces.

    `complete`: the pieces must cover every entry exactly once; otherwise the rest are zero.
    """
    values = ca.vertcat(*[ca.vec(value) for value, _ in pieces])
    positions = np.concatenate([where.ravel(order="F") for _, where in pieces])
    if complete:
        order = np.argsort(positions, kind="stable")
        if not np.array_equal(positions[order], np.arange(size)):
            raise AssertionError("stage scatter does not cover the vector exactly once")
        return values[order.tolist()]
    source = np.full(size, positions.size, dtype=np.int64)  # the appended zero
    source[positions] = np.arange(positions.size)
    return ca.vertcat(values, ca.MX.zeros(1))[source.tolist()]


class _SparseAssembly:
    """Triplets (row, column, source) gathered block by block, then one sparse MX matrix."""

    def __init__(self, shape: tuple[int, int]) -> None:
        self.shape = shape
        self.rows: list[npt.NDArray[np.int64]] = []
        self.cols: list[npt.NDArray[np.int64]] = []
        self.sources: list[npt.NDArray[np.int64]] = []
        self.values: list[ca.MX] = []
        self._offset = 0

    def add_blocks(self, blocks: ca.MX, block: ca.Sparsity, rows: IntArray, cols: IntArray) -> None:
        """Blocks of one sparsity `block` side by side (one per column of rows and cols), as a
        mapped function returns them: stage m's nonzeros follow stage m - 1's."""
        nnz, count = block.nnz(), rows.shape[1]
        local_rows, local_cols = (np.asarray(v, dtype=np.int64) for v in block.get_triplet())
        m, k = np.meshgrid(np.arange(count), np.arange(nnz), indexing="ij")
        self.rows.append(rows[local_rows[k], m].ravel())
        self.cols.append(cols[local_cols[k], m].ravel())
        self.sources.append((self._offset + m * nnz + k).ravel())
        self.values.append(blocks.nz[:])  # the nonzeros as a dense column
        self._offset += nnz * count

    def add_constant(self, value: ca.MX, rows: IntArray, cols: IntArray) -> None:
        """The same scalar at every (rows[k], cols[k])."""
        self.rows.append(rows.ravel())
        self.cols.append(cols.ravel())
        self.sources.append(np.full(rows.size, self._offset, dtype=np.int64))
        self.values.append(value)
        self._offset += 1

    def matrix(self) -> ca.MX:
        rows, cols = np.concatenate(self.rows), np.concatenate(self.cols)
        sources = np.concatenate(self.sources)
        order = np.lexsort((rows, cols))
        counts = np.bincount(cols, minlength=self.shape[1])
        colind = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        sparsity = ca.Sparsity(*self.shape, colind.tolist(), rows[order].tolist())
        if sparsity.nnz() != rows.size:
            raise AssertionError("duplicate entries in a stage-assembled matrix")
        return ca.MX(sparsity, ca.vertcat(*self.values)[sources[order].tolist()])


class StageNlp:
    """Global NLP functions of one stage layout, for CasADi's fatrop interface."""

    def __init__(self, layout: StageLayout, kinds: StageKinds, threads: int = 1) -> None:
        self.layout, self.kinds, self.threads = layout, kinds, max(int(threads), 1)
        lay = layout
        final = np.array([lay.final_stage])
        # (kind, stages, control count, has a next stage)
        plan = [
            (kind, lay.interval_stages(steps), steps * lay.nv, True)
            for steps, kind in kinds.intervals
        ]
        plan += [(kinds.boundary, lay.boundary_stages, 1, True), (kinds.final, final, 0, False)]
        self.groups: list[_Group] = []
        offset = 0
        for kind, stages, controls, has_next in plan:
            if stages.size == 0:
                continue
            size = kind.parameters.size * int(stages.size)
            self.groups.append(
                _Group(
                    kind,
                    stages,
                    lay.state_indices(stages),
                    lay.control_indices(stages, controls),
                    lay.state_indices(stages + 1) if has_next else None,
                    lay.row_indices(stages, kind.rows),
                    slice(offset, offset + size),
                )
            )
            offset += size
        self.parameter_count = offset

    def pack_parameters(self, matrices: list[npt.NDArray[np.float64]]) -> npt.NDArray[np.float64]:
        """p from one parameter matrix per group (one column per stage), in group order."""
        return np.concatenate([matrix.ravel(order="F") for matrix in matrices])

    # -- symbolic pieces ------------------------------------------------------------------------

    def _inputs(self, group: _Group, x: ca.MX, p: ca.MX) -> list[ca.MX]:
        states = _take(x, group.states)
        controls = _take(x, group.controls) if group.controls.shape[0] else ca.MX(0, group.count)
        parameters = ca.reshape(p[group.parameters], group.kind.parameters.size, group.count)
        return [states, controls, parameters]

    def _mapped(self, function: ca.Function, count: int) -> ca.Function:
        """`function` over `count` stages side by side, on `threads` threads when worth it."""
        if count == 1:
            return function
        threads = min(self.threads, count // MIN_STAGES_PER_THREAD)
        return function.map(count, "thread", threads) if threads > 1 else function.map(count)

    def objective_and_constraints(self, x: ca.MX, p: ca.MX) -> tuple[ca.MX, ca.MX]:
        """(f, g) of the NLP."""
        costs, rows = [], []
        for group in self.groups:
            value = self._mapped(group.kind.value, group.count)
            group_rows, cost = value(*self._inputs(group, x, p))
            costs.append(ca.sum2(cost))
            if group.next_states is not None:
                gaps = _take(x, group.next_states)
                padding = ca.MX(group.kind.rows - self.layout.nx, group.count)
                rows.append((group_rows + ca.vertcat(gaps, padding), group.rows))
        return ca.sum1(ca.vertcat(*costs)), _scatter(self.layout.rows, rows)

    def gradient(self, x: ca.MX, p: ca.MX) -> ca.MX:
        """Objective gradient."""
        pieces = [
            (self._mapped(g.kind.gradient, g.count)(*self._inputs(g, x, p)), g.columns)
            for g in self.groups
        ]
        return _scatter(self.layout.size, pieces)

    def jacobian(self, x: ca.MX, p: ca.MX, identity: ca.MX | None = None) -> ca.MX:
        """Constraint Jacobian: stage blocks plus the identity of each gap on x_{k+1}.

        `identity` is the value of those entries, 1 unless a cancel gate changes it.
        """
        one = ca.MX(ca.DM(1.0)) if identity is None else identity
        assembly = _SparseAssembly((self.layout.rows, self.layout.size))
        for group in self.groups:
            if group.kind.rows == 0:
                continue
            blocks = self._mapped(group.kind.jacobian, group.count)(*self._inputs(group, x, p))
            block = group.kind.jacobian.sparsity_out(0)
            assembly.add_blocks(blocks, block, group.rows, group.columns)
            assert group.next_states is not None
            assembly.add_constant(one, group.rows[: self.layout.nx], group.next_states)
        return assembly.matrix()

    def lagrangian_derivatives(
        self, x: ca.MX, p: ca.MX, sigma: ca.MX, lam: ca.MX
    ) -> tuple[ca.MX, ca.MX]:
        """Gradient and Hessian of sigma f + lam' g; the Hessian one block per stage.

        Each stage gives the gradient of its own terms; the gap rows add lam on x_{k+1}.
        """
        assembly = _SparseAssembly((self.layout.size, self.layout.size))
        gradients, links = [], []
        for group in self.groups:
            multipliers = _take(lam, group.rows) if group.kind.rows else ca.MX(0, group.count)
            gradient, blocks = self._mapped(group.kind.hessian, group.count)(
                *self._inputs(group, x, p), sigma, multipliers
            )
            gradients.append((gradient, group.columns))
            block = group.kind.hessian.sparsity_out(1)
            assembly.add_blocks(blocks, block, group.columns, group.columns)
            if group.next_states is not None:
                links.append((multipliers[: self.layout.nx, :], group.next_states))
        own = _scatter(self.layout.size, gradients)
        return own + _scatter(self.layout.size, links, complete=False), assembly.matrix()

    def functions(self, probe: ca.Function | None = None) -> tuple[dict, dict[str, ca.Function]]:
        """The NLP {x, p, f, g} and the ready-made functions for nlpsol's `cache` option.

        `probe(x)` (returning 0) is called once per Hessian evaluation, i.e. once per
        iteration; it is how progress is reported while fatrop runs.
        """
        x = ca.MX.sym("x", self.layout.size)
        p = ca.MX.sym("p", self.parameter_count)
        sigma, lam = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", self.layout.rows)
        f, g = self.objective_and_constraints(x, p)
        gradient = self.gradient(x, p)
        # The cancel gate: fatrop cannot be stopped from a callback, but it refuses a Jacobian
        # whose gap identity is not 1 by raising, which unwinds the solve (`IterationProbe`).
        identity = 1.0 + probe.gate(x) if probe is not None else None
        jacobian = self.jacobian(x, p, identity)
        weight = sigma + probe(x) if probe is not None else sigma
        lagrangian_gradient, hessian = self.lagrangian_derivatives(x, p, weight, lam)
        final_gradient, _ = self.lagrangian_derivatives(x, p, sigma, lam)
        functions = {
            # nlpsol recomputes f and g at the solution through "nlp_grad" (fatrop turns that
            # on). The parameter gradient is only read for lam_p, which is switched off, so it
            # is left structurally empty rather than differentiated.
            "nlp_grad": ca.Function(
                "nlp_grad",
                [x, p, sigma, lam],
                [f, g, final_gradient, ca.MX(self.parameter_count, 1)],
                ["x", "p", "lam_f", "lam_g"],
                ["f", "g", "grad_x", "grad_p"],
            ),
            "nlp_f": ca.Function("nlp_f", [x, p], [f], ["x", "p"], ["f"]),
            "nlp_g": ca.Function("nlp_g", [x, p], [g], ["x", "p"], ["g"]),
            "nlp_grad_f": ca.Function("nlp_grad_f", [x, p], [gradient], ["x", "p"], ["grad"]),
            "nlp_jac_g": ca.Function("nlp_jac_g", [x, p], [g, jacobian], ["x", "p"], ["g", "jac"]),
            "nlp_hess_l": ca.Function(
                "nlp_hess_l",
                [x, p, sigma, lam],
                [lagrangian_gradient, hessian],
                ["x", "p", "lam_f", "lam_g"],
                ["grad", "hess"],
            ),
        }
        return {"x": x, "p": p, "f": f, "g": g}, functions
