"""One task's optimal cost V_i(gamma), its gradient and its exact Hessian in the design gamma.

The task's trajectory optimisation with gamma as a parameter is the one-task co-design NLP of
`codesign.solvers.ipopt.builder.NlpBuilder` (unscaled, no per-interval copies), with gamma's
entries split off: min_z f(z, gamma) s.t. g(z, gamma) in [lbg, ubg], z in [lbx, ubx]. At an inner
optimum z* (found by any solver: only the primal point is used):

- the active set A is the equality rows and the inequality rows and variable bounds that bind:
  within `ACTIVE_TOLERANCE` of their limit, or within `CANDIDATE_TOLERANCE` with a multiplier
  of the right sign above `MULTIPLIER_FLOOR` (an interior-point solution leaves a weakly active
  limit a little off it, s lambda = mu); variables whose bounds coincide (the start state, the
  final speed) are not variables;
- the multipliers solve grad_z f + C_z^T lambda = 0 in the least-squares sense (C: the active
  rows' Jacobian in z, unit rows for active bounds); a multiplier of the wrong sign drops its
  row and the solve is repeated;
- dV/dgamma = grad_gamma f + C_gamma^T lambda (the envelope theorem);
- d2V/dgamma2 = L_gg - R^T K^-1 R, K = [[L_zz, C_z^T], [C_z, 0]], R = [L_zg; C_g] (parametric
  sensitivity of the inner KKT system; Fiacco 1976, as in Zavala, Laird and Biegler 2008).

The functions are built once per problem shape and process (`SENSITIVITY_CACHE`); the sparse
solves of these systems are `codesign.solvers.decomposed.kkt_solve`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.model.design import Design, DesignBounds, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.results import TaskTrajectory
from codesign.ocp.setup import ProblemSetup
from codesign.solvers.buffered import BufferedFunction
from codesign.solvers.cache import SolverCache, shape_key
from codesign.solvers.decomposed.kkt_solve import (
    Entries,
    Matrix,
    Vector,
    least_squares_multipliers,
    positions,
    solve_kkt,
    square_matrix,
    stationarity,
)
from codesign.solvers.description import ProblemDescription, describe
from codesign.solvers.ipopt.builder import NlpBuilder

ACTIVE_TOLERANCE = 1e-6
"""A row or bound this close to its limit is active (the rows are normalised to [-1, 1];
fatrop stops at a complementarity of 1e-6 or below)."""
CANDIDATE_TOLERANCE = 1e-3
"""A row or bound this close to its limit is active when its multiplier says it binds."""
MULTIPLIER_FLOOR = 1e-6
"""A candidate binds when its multiplier exceeds this share of 1 + |grad_z f|."""
SIGN_TOLERANCE = 1e-8
"""A multiplier of the wrong sign beyond this drops its row from the active set."""
SIGN_PASSES = 3
"""Active-set corrections at most (one is almost always enough)."""


@dataclass(frozen=True, slots=True, eq=False)
class TaskValue:
    """V_i and its derivatives in gamma at task i's inner optimum."""

    value: float
    """V_i: the task's weighted optimal cost (the co-design objective's share)."""
    gradient: Vector
    """dV_i/dgamma, shape (2 nv,)."""
    hessian: Matrix
    """d2V_i/dgamma2, shape (2 nv, 2 nv), symmetric."""
    stationarity: float
    """|grad_z L| at the multipliers found: small when the active set is right."""
    active_rows: int
    """Active inequality rows and bounds (equalities not counted)."""


@dataclass(frozen=True, slots=True, eq=False)
class _Compiled:
    values: BufferedFunction
    """(x, p) -> f, g, grad_x f, the nonzeros of jac_x g (in `jacobian`'s order)."""
    hessian: BufferedFunction
    """(x, p, lambda_g) -> the nonzeros of the lower triangle of hess_xx (f + lambda_g^T g)."""
    lbg: Vector
    ubg: Vector
    jacobian: tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]
    """(row, column) of each nonzero `values` returns."""
    lower: tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]
    """(row, column) of each nonzero `hessian` returns (row >= column)."""


@dataclass(frozen=True, slots=True, eq=False)
class _ActiveSet:
    rows: npt.NDArray[np.int64]
    """Active rows of g (equalities included)."""
    bounds: npt.NDArray[np.int64]
    """Active bounds, as positions in z."""
    matrix: Entries
    """C_z: the rows' Jacobian in z, then a unit row per bound."""

    @property
    def count(self) -> int:
        """C_z's rows."""
        return int(self.rows.size + self.bounds.size)


SENSITIVITY_CACHE = SolverCache[_Compiled](4)


class TaskSensitivity:
    """The NLP in gamma of some tasks (one, for an inner problem; all, to check a co-design's
    KKT conditions), and its sensitivities at a given optimum of it."""

    def __init__(
        self,
        robot: RobotModel,
        tasks: Sequence[TaskSpec],
        setup: ProblemSetup,
        actuation: ParametricActuation,
        bounds: DesignBounds,
        design: Design,
    ) -> None:
        plain = dataclasses.replace(setup.solver, lift_shared=False)
        self.setup = dataclasses.replace(setup, solver=plain)
        tasks = tuple(tasks)
        self.builder = NlpBuilder(robot, tasks, self.setup, actuation=actuation, bounds=bounds)
        self.layout = self.builder.layout
        self._robot, self._tasks, self._actuation, self._bounds = robot, tasks, actuation, bounds
        description = self._describe(design)
        self.parameters = self.builder.parameter_values(description, np.ones(self.layout.size))
        self.lbx, self.ubx = self.builder.variable_bounds(description)
        key = shape_key(robot, self.layout, self.setup, actuation)
        self.compiled = SENSITIVITY_CACHE.get(key, self._compile)
        indices = np.arange(self.layout.size)
        self.design_index = indices[self.layout.design()]
        free = np.ones(self.layout.size, dtype=bool)
        free[self.design_index] = False
        self.z_index = indices[free & (self.lbx < self.ubx)]
        self.z_position = positions(self.z_index, self.layout.size)
        self.d_position = positions(self.design_index, self.layout.size)

    def _describe(self, design: Design) -> ProblemDescription:
        guess = self._actuation.for_design(design)
        return describe(
            self._robot, self._tasks, self.setup, guess, design_guess=design, bounds=self._bounds
        )

    def rescale(self, design: Design) -> None:
        """Take the rows' scales from `design` (the torque scales of its guesses), as if built
        there: the multiplier fit and the active-set tolerances then see the same scaled
        rows at a design whichever design the sensitivity was built at."""
        description = self._describe(design)
        self.parameters = self.builder.parameter_values(description, np.ones(self.layout.size))

    def _compile(self) -> _Compiled:
        problem, lbg, ubg = self.builder._build()
        nlp = ca.Function("task_nlp", [problem["x"], problem["p"]], [problem["f"], problem["g"]])
        nlp = nlp.expand()
        x = ca.SX.sym("x", nlp.size1_in(0))
        p = ca.SX.sym("p", nlp.size1_in(1))
        multipliers = ca.SX.sym("lambda_g", lbg.size)
        f, g = nlp(x, p)
        jacobian = ca.jacobian(g, x)
        # Dense outputs, so that a buffered call's nonzeros are the vectors themselves.
        outputs = [ca.densify(f), ca.densify(g), ca.densify(ca.gradient(f, x)), jacobian.nz[:]]
        values = ca.Function("task_values", [x, p], outputs)
        lower = ca.tril(ca.hessian(f + ca.dot(multipliers, g), x)[0])
        hessian = ca.Function("task_hessian", [x, p, multipliers], [lower.nz[:]])
        return _Compiled(
            values=BufferedFunction(values),
            hessian=BufferedFunction(hessian),
            lbg=lbg,
            ubg=ubg,
            jacobian=_triplet(jacobian.sparsity()),
            lower=_triplet(lower.sparsity()),
        )

    def point(self, trajectories: Sequence[TaskTrajectory], gamma: Vector) -> Vector:
        """The NLP's x of the tasks' solutions (q, v, a, tau_m, T) at design gamma."""
        layout, x = self.layout, np.zeros(self.layout.size)
        for i, trajectory in enumerate(trajectories):
            x[layout.q(i)], x[layout.v(i)] = trajectory.q.ravel(), trajectory.v.ravel()
            x[layout.a(i)], x[layout.tau(i)] = trajectory.a.ravel(), trajectory.tau_m.ravel()
            x[layout.duration(i)] = trajectory.duration
        x[layout.design()] = gamma
        return x

    def objective_and_violation(self, x: Vector) -> tuple[float, float]:
        """f(x) and the worst violation of the rows and bounds at x (a check of the point)."""
        f, g, _, _ = self.compiled.values(x, self.parameters)
        rows = np.maximum(self.compiled.lbg - g, g - self.compiled.ubg)
        box = np.maximum(self.lbx - x, x - self.ubx)[self.z_index]
        return float(f[0]), float(max(rows.max(initial=0.0), box.max(initial=0.0), 0.0))

    def evaluate(self, x: Vector) -> TaskValue:
        """V_i, its gradient and Hessian in gamma at the inner optimum x (see the module)."""
        compiled = self.compiled
        f, g, grad_f, jac_values = compiled.values(x, self.parameters)
        jac = Entries(*compiled.jacobian, jac_values)
        rows, bounds = self._active(x, g, CANDIDATE_TOLERANCE)
        candidates, multipliers, _ = self._multipliers(x, g, jac, grad_f, rows, bounds)
        rows, bounds = candidates.rows, candidates.bounds
        floor = MULTIPLIER_FLOOR * (1.0 + float(np.abs(grad_f[self.z_index]).max(initial=0.0)))
        row_slack, bound_slack = self._slacks(x, g, rows, bounds)
        binds = np.abs(multipliers) > floor
        keep_rows = (row_slack < ACTIVE_TOLERANCE) | binds[: rows.size]
        keep_bounds = (bound_slack < ACTIVE_TOLERANCE) | binds[rows.size :]
        if not (keep_rows.all() and keep_bounds.all()):
            rows, bounds = rows[keep_rows], bounds[keep_bounds]
            candidates, multipliers, _ = self._multipliers(x, g, jac, grad_f, rows, bounds)
        active = candidates
        residual = stationarity(active.matrix, multipliers, grad_f[self.z_index])
        rows, bounds = active.rows, active.bounds
        row_multipliers = np.zeros(g.size)
        row_multipliers[rows] = multipliers[: rows.size]
        design_entries = self.d_position[jac.columns] >= 0
        gradient = grad_f[self.design_index] + np.bincount(
            self.d_position[jac.columns[design_entries]],
            weights=jac.values[design_entries] * row_multipliers[jac.rows[design_entries]],
            minlength=self.design_index.size,
        )
        lower = compiled.hessian(x, self.parameters, row_multipliers)[0]
        hessian = self._reduced_hessian(Entries(*compiled.lower, lower), jac, active)
        inequalities = int(np.count_nonzero(compiled.lbg[rows] < compiled.ubg[rows]))
        return TaskValue(
            value=float(f[0]),
            gradient=gradient,
            hessian=0.5 * (hessian + hessian.T),
            stationarity=residual,
            active_rows=inequalities + int(bounds.size),
        )

    def _multipliers(
        self,
        x: Vector,
        g: Vector,
        jac: Entries,
        grad_f: Vector,
        rows: npt.NDArray[np.int64],
        bounds: npt.NDArray[np.int64],
    ) -> tuple[_ActiveSet, Vector, float]:
        """The active set (rows, bounds) less the limits whose multiplier has the wrong sign,
        its least-squares multipliers and the stationarity residual."""
        gradient = grad_f[self.z_index]
        for attempt in range(SIGN_PASSES + 1):
            constraint = self._active_matrix(jac, rows, bounds)
            multipliers = least_squares_multipliers(constraint, rows.size + bounds.size, gradient)
            wrong = self._wrong_signs(x, g, rows, bounds, multipliers)
            if not wrong.any() or attempt == SIGN_PASSES:
                break
            keep = ~wrong
            rows, bounds = rows[keep[: rows.size]], bounds[keep[rows.size :]]
        residual = stationarity(constraint, multipliers, gradient)
        return _ActiveSet(rows, bounds, constraint), multipliers, residual

    def _active(
        self, x: Vector, g: Vector, tolerance: float
    ) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
        """Indices of the rows within `tolerance` of a limit (equalities always) and of the
        z bounds within it."""
        lbg, ubg = self.compiled.lbg, self.compiled.ubg
        near = (g - lbg < tolerance) | (ubg - g < tolerance)
        rows = np.flatnonzero((lbg == ubg) | near)
        z = self.z_index
        at_bound = (x[z] - self.lbx[z] < tolerance) | (self.ubx[z] - x[z] < tolerance)
        return rows, np.flatnonzero(at_bound)

    def _slacks(
        self,
        x: Vector,
        g: Vector,
        rows: npt.NDArray[np.int64],
        bounds: npt.NDArray[np.int64],
    ) -> tuple[Vector, Vector]:
        """Distance to the nearer limit of each given row (0 for equalities) and bound."""
        lbg, ubg = self.compiled.lbg[rows], self.compiled.ubg[rows]
        row_slack = np.where(lbg == ubg, 0.0, np.minimum(g[rows] - lbg, ubg - g[rows]))
        z = self.z_index[bounds]
        return row_slack, np.minimum(x[z] - self.lbx[z], self.ubx[z] - x[z])

    def _active_matrix(
        self, jac: Entries, rows: npt.NDArray[np.int64], bounds: npt.NDArray[np.int64]
    ) -> Entries:
        """C_z: the active rows' Jacobian in z, then a unit row per active bound (z positions)."""
        row_position = positions(rows, self.compiled.lbg.size)
        keep = (row_position[jac.rows] >= 0) & (self.z_position[jac.columns] >= 0)
        of_rows = jac.pick(keep, row_position, self.z_position)
        return Entries(
            np.concatenate([of_rows.rows, rows.size + np.arange(bounds.size)]),
            np.concatenate([of_rows.columns, bounds]),
            np.concatenate([of_rows.values, np.ones(bounds.size)]),
        )

    def _wrong_signs(
        self,
        x: Vector,
        g: Vector,
        rows: npt.NDArray[np.int64],
        bounds: npt.NDArray[np.int64],
        multipliers: Vector,
    ) -> npt.NDArray[np.bool_]:
        """Active inequalities whose multiplier pulls the wrong way (>= 0 at an upper limit)."""
        lbg, ubg = self.compiled.lbg, self.compiled.ubg
        upper_rows = ubg[rows] - g[rows] < g[rows] - lbg[rows]
        equal = lbg[rows] == ubg[rows]
        row_sign = np.where(upper_rows, 1.0, -1.0)
        z = self.z_index[bounds]
        upper_bounds = self.ubx[z] - x[z] < x[z] - self.lbx[z]
        bound_sign = np.where(upper_bounds, 1.0, -1.0)
        signs = np.concatenate([row_sign, bound_sign])
        wrong = signs * multipliers < -SIGN_TOLERANCE
        wrong[: rows.size] &= ~equal
        return wrong

    def _reduced_hessian(self, lower: Entries, jac: Entries, active: _ActiveSet) -> Matrix:
        """L_gg - R^T K^-1 R on the active set (see the module); `lower` is the lower triangle
        of L's Hessian in x."""
        off = lower.rows != lower.columns
        mirrored = Entries(lower.columns[off], lower.rows[off], lower.values[off])
        full = Entries(
            np.concatenate([lower.rows, mirrored.rows]),
            np.concatenate([lower.columns, mirrored.columns]),
            np.concatenate([lower.values, mirrored.values]),
        )
        z, d = self.z_position, self.d_position
        size, count, designs = self.z_index.size, active.count, self.design_index.size
        top = full.pick((z[full.rows] >= 0) & (z[full.columns] >= 0), z, z)
        constraint = active.matrix.shifted(size, 0)
        kkt = square_matrix([top, constraint, constraint.transposed()], size + count)
        coupling = np.zeros((size + count, designs))
        zd = full.pick((z[full.rows] >= 0) & (d[full.columns] >= 0), z, d)
        np.add.at(coupling, (zd.rows, zd.columns), zd.values)
        row_position = positions(active.rows, self.compiled.lbg.size)
        gd = jac.pick((row_position[jac.rows] >= 0) & (d[jac.columns] >= 0), row_position, d)
        np.add.at(coupling, (size + gd.rows, gd.columns), gd.values)
        dd = full.pick((d[full.rows] >= 0) & (d[full.columns] >= 0), d, d)
        hessian = np.zeros((designs, designs))
        np.add.at(hessian, (dd.rows, dd.columns), dd.values)
        return hessian - coupling.T @ solve_kkt(kkt, coupling, size)


def _triplet(pattern: ca.Sparsity) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """(row, column) of each nonzero, in CasADi's nonzero order."""
    rows, columns = pattern.get_triplet()
    return np.asarray(rows, dtype=np.int64), np.asarray(columns, dtype=np.int64)
