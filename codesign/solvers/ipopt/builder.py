"""Builds the multi-task NLP, compiles it once per problem shape, and solves it.

Everything that varies between solves of the same shape (task targets and weights, fixed
actuator parameters, cost weights, payload, variable scales) enters the NLP as a parameter
vector p. The compiled solver (expanded graph, exact derivatives, IPOPT instance) is therefore
cached per shape and reused: component selection re-optimises dozens of fixed designs, and a
weight sweep dozens of co-designs, each paying the compilation only once per process. The solve
loop is `codesign.solvers.template`; this module maps the problem's description onto the NLP's
variables (`codesign.solvers.ipopt.layout`) and reads IPOPT's statistics.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.model.actuation import ActuatorParameters, has_gear_loss
from codesign.model.design import DesignBounds, ParametricActuation
from codesign.model.ratings import DriveRatings
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.assembly import TaskArrays
from codesign.ocp.setup import ProblemSetup
from codesign.ocp.transcription import (
    ACTUATOR_FIELDS,
    LIMIT_ROWS_LOWER,
    LIMIT_ROWS_UPPER,
    interval_function,
    pack_actuators,
    terminal_function,
)
from codesign.solvers.cache import SolverCache
from codesign.solvers.description import ProblemDescription
from codesign.solvers.ipopt.derivatives import expanded_problem
from codesign.solvers.ipopt.layout import NlpLayout, SplitVariables
from codesign.solvers.ipopt.monitor import IterationRelay
from codesign.solvers.status import SolverOutcome, ipopt_outcome
from codesign.solvers.template import CompiledSolver, NumericProblem, SolverRun, SolveTemplate

CACHE_SIZE = 4
"""Compiled solvers kept per process (each holds one problem shape)."""

Vector = npt.NDArray[np.float64]


@dataclass(slots=True, kw_only=True)
class _Compiled(CompiledSolver):
    relay: IterationRelay
    """Kept alive here: IPOPT calls it back once per iteration."""


@dataclass(frozen=True, slots=True)
class _Parameters:
    """Symbolic views of the parameter vector p."""

    scale: ca.MX
    targets: ca.MX
    """Shape (3, N_t)."""
    weights: ca.MX
    """Shape (N_t, 1)."""
    torque_scale: ca.MX
    """Shape (nv, 1)."""
    actuators: ca.MX | None
    """Packed fixed actuators (fixed-design mode)."""
    w_t: ca.MX
    w_pos: ca.MX
    payload_mass: ca.MX
    rms_weights: ca.MX | None = None
    """(n / tau_cont)^2 per joint, shape (nv, 1), of a rated solve (0: no limit)."""


class NlpBuilder(SolveTemplate[_Compiled]):
    """The NLP of one set of tasks in one design mode (co-design or fixed actuators)."""

    cache = SolverCache[_Compiled](CACHE_SIZE)
    layout: NlpLayout

    def __init__(
        self,
        robot: RobotModel,
        tasks: tuple[TaskSpec, ...],
        setup: ProblemSetup,
        *,
        actuation: ParametricActuation | None = None,
        bounds: DesignBounds | None = None,
        fixed_actuators: Sequence[ActuatorParameters] | None = None,
        ratings: Sequence[DriveRatings] | None = None,
    ) -> None:
        if ratings is not None and (fixed_actuators is None or actuation is not None):
            raise ValueError("drive ratings apply to fixed-actuator solves only")
        self.ratings = None if ratings is None else tuple(ratings)
        layout = NlpLayout(
            robot.nv,
            len(tasks),
            setup.transcription.points,
            with_design=actuation is not None,
            lifted=setup.solver.lift_shared,
        )
        super().__init__(
            robot,
            tasks,
            setup,
            layout,
            actuation=actuation,
            bounds=bounds,
            fixed_actuators=fixed_actuators,
        )

    @property
    def gear_loss(self) -> bool:
        """Whether the graph carries the load-dependent gear loss (the model's, or the fixed
        actuators' when their efficiency is below 1)."""
        if self.actuation is not None:
            return self.actuation.has_gear_loss
        return has_gear_loss(self.fixed_actuators)

    # -- compilation ----------------------------------------------------------------------------

    def compile(self) -> _Compiled:
        problem, lbg, ubg = self._build()
        relay = IterationRelay(self.layout.size, lbg.size)
        options: dict[str, object] = {
            "ipopt": self.setup.solver.ipopt_options(),
            "print_time": False,
            "iteration_callback": relay,
            "error_on_fail": False,
        }
        if self.setup.solver.expand:
            problem, derivatives = expanded_problem(problem)
            options.update(derivatives)
        solver = ca.nlpsol("codesign", "ipopt", problem, options)
        relay.attach(solver)
        return _Compiled(solver=solver, monitor=relay.monitor, lbg=lbg, ubg=ubg, relay=relay)

    def cache_key(self) -> tuple:
        """The shape's key; rated solves have the RMS rows and one more parameter block, and
        the graph has the gear loss or not (fixed designs differ by their actuators)."""
        return (*super().cache_key(), self.ratings is not None, self.gear_loss)

    def _parameter_sizes(self) -> list[int]:
        n, tasks = self.robot.nv, len(self.tasks)
        fixed = 0 if self.actuation is not None else n * len(ACTUATOR_FIELDS)
        rms = n if self.ratings is not None else 0
        return [self.layout.size, 3 * tasks, tasks, n, fixed, 1, 1, 1, rms]

    def _parameters(self, p: ca.MX) -> _Parameters:
        sizes = self._parameter_sizes()
        offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        parts = [p[int(offsets[i]) : int(offsets[i + 1])] for i in range(len(sizes))]
        return _Parameters(
            scale=parts[0],
            targets=ca.reshape(parts[1], 3, len(self.tasks)),
            weights=parts[2],
            torque_scale=parts[3],
            actuators=parts[4] if self.actuation is None else None,
            w_t=parts[5],
            w_pos=parts[6],
            payload_mass=parts[7],
            rms_weights=parts[8] if self.ratings is not None else None,
        )

    def parameter_values(self, description: ProblemDescription, scale: Vector) -> Vector:
        """p: the scales, then the parameters in `_parameter_sizes` order."""
        return np.concatenate(
            [
                scale,
                description.targets,
                description.weights,
                description.torque_scale,
                description.fixed_actuators,
                [description.w_t, description.w_pos, description.payload_mass],
                self._rms_weights(),
            ]
        )

    def _rms_weights(self) -> Vector:
        """(n / tau_cont)^2 per joint: the RMS rows read mean(tau_m^2) times it <= 1."""
        if self.ratings is None:
            return np.zeros(0)
        ratios = np.array([float(a.gear_ratio) for a in self.fixed_actuators])
        limits = np.array([r.continuous_output_torque for r in self.ratings])
        return (ratios / limits) ** 2

    def _build(self) -> tuple[dict[str, ca.MX], np.ndarray, np.ndarray]:
        layout, robot, n = self.layout, self.robot, self.robot.nv
        x_scaled = ca.MX.sym("x", layout.size)
        p = ca.MX.sym("p", int(sum(self._parameter_sizes())))
        par = self._parameters(p)
        parts = layout.split(x_scaled * par.scale)
        interval = interval_function(robot, self.setup.transcription, gear_loss=self.gear_loss).map(
            layout.intervals
        )
        defects, limits, running, _ = interval(
            parts.q_now,
            parts.v_now,
            parts.a,
            parts.tau,
            parts.q_next,
            parts.v_next,
            parts.interval_duration,
            self._interval_actuators(parts, par),
            par.payload_mass,
        )
        scaled_torque = defects[2 * n :, :] / ca.repmat(par.torque_scale, 1, layout.intervals)
        defects = ca.vertcat(defects[: 2 * n, :], scaled_torque)
        terminal = terminal_function(robot).map(len(self.tasks))(
            parts.q_final, parts.durations, par.targets, par.w_t, par.w_pos
        )
        interval_weights = ca.kron(par.weights.T, ca.DM.ones(1, layout.points - 1))
        objective = ca.sum2(running * interval_weights) + ca.mtimes(terminal, par.weights)
        links = parts.copy_links if parts.copy_links is not None else ca.MX(0, 1)
        rms = self._rms_rows(parts, par)
        g = ca.vertcat(ca.vec(defects), links, ca.vec(limits), rms)
        equalities = defects.numel() + links.numel()
        rows = layout.intervals * n
        lbg = np.concatenate(
            [np.zeros(equalities), np.tile(LIMIT_ROWS_LOWER, rows), np.full(rms.numel(), -np.inf)]
        )
        ubg = np.concatenate(
            [np.zeros(equalities), np.tile(LIMIT_ROWS_UPPER, rows), np.ones(rms.numel())]
        )
        return {"x": x_scaled, "f": objective, "g": g, "p": p}, lbg, ubg

    def _rms_rows(self, parts: SplitVariables, par: _Parameters) -> ca.MX:
        """Rated solves: mean(tau_m^2) (n / tau_cont)^2 per task and joint, each <= 1."""
        if par.rms_weights is None:
            return ca.MX(0, 1)
        width = self.layout.points - 1
        rows = [
            ca.sum2(parts.tau[:, i * width : (i + 1) * width] ** 2) / width * par.rms_weights
            for i in range(len(self.tasks))
        ]
        return ca.vertcat(*rows)

    def _interval_actuators(self, parts: SplitVariables, par: _Parameters) -> ca.MX:
        """Packed actuator parameters for every interval (columns)."""
        intervals = self.layout.intervals
        if self.actuation is None:
            assert par.actuators is not None
            return ca.repmat(par.actuators, 1, intervals)
        n = self.robot.nv
        gamma = ca.SX.sym("gamma", 2 * n)
        symbolic = self.actuation.actuators(ca.vertsplit(gamma[:n]), ca.vertsplit(gamma[n:]))
        mapping = ca.Function("actuation", [gamma], [pack_actuators(symbolic)])
        if parts.interval_design is not None:
            return mapping.map(intervals)(parts.interval_design)
        return ca.repmat(mapping(parts.design), 1, intervals)

    # -- the description on this layout --------------------------------------------------------

    def numeric_problem(
        self, compiled: _Compiled, description: ProblemDescription
    ) -> NumericProblem:
        x0, scale = self.start_point(description)
        lbx, ubx = self.variable_bounds(description)
        return NumericProblem(
            x0=x0 / scale,
            lbx=lbx / scale,
            ubx=ubx / scale,
            scale=scale,
            parameters=self.parameter_values(description, scale),
        )

    def variable_bounds(self, description: ProblemDescription) -> tuple[Vector, Vector]:
        """lbx, ubx (unscaled): every node of every task bounded, T and gamma too."""
        layout = self.layout
        lower, upper = layout.empty(-np.inf), layout.empty(np.inf)
        low_t, high_t = description.duration_bounds
        for i, task in enumerate(description.tasks):
            lower[layout.q(i)], upper[layout.q(i)] = task.q_lower.ravel(), task.q_upper.ravel()
            lower[layout.v(i)], upper[layout.v(i)] = task.v_lower.ravel(), task.v_upper.ravel()
            lower[layout.duration(i)], upper[layout.duration(i)] = low_t, high_t
        if layout.with_design and description.design_lower is not None:
            lower[layout.design()] = description.design_lower
            upper[layout.design()] = description.design_upper
        if self.ratings is not None:
            self._rated_bounds(lower, upper)
        return layout.spread_copies(lower), layout.spread_copies(upper)

    def _rated_bounds(self, lower: Vector, upper: Vector) -> None:
        """Peak output torque bounds tau_m, the max motor speed bounds the moving nodes' v.

        Motor speed over interval k is n v_{k+1}, so nodes 1 ... N_p - 1 carry the speed bound
        (node 0 is the task's given start).
        """
        assert self.ratings is not None
        layout, points = self.layout, self.layout.points
        ratios = np.array([float(a.gear_ratio) for a in self.fixed_actuators])
        torque = np.array([r.peak_output_torque for r in self.ratings]) / ratios
        speed = np.array([r.max_motor_speed for r in self.ratings]) / ratios
        for i in range(len(self.tasks)):
            tau = layout.tau(i)
            lower[tau] = np.maximum(lower[tau], np.tile(-torque, points - 1))
            upper[tau] = np.minimum(upper[tau], np.tile(torque, points - 1))
            moving = slice(layout.v(i).start + layout.nv, layout.v(i).stop)
            lower[moving] = np.maximum(lower[moving], np.tile(-speed, points - 1))
            upper[moving] = np.minimum(upper[moving], np.tile(speed, points - 1))

    def start_point(self, description: ProblemDescription) -> tuple[Vector, Vector]:
        """x0 and the per-variable scales (scaled variables of order one), unscaled."""
        layout = self.layout
        x0, scale = layout.empty(0.0), layout.empty(1.0)
        points = layout.points
        for i, task in enumerate(description.tasks):
            q, v, a, tau, duration = task.guess
            x0[layout.q(i)], x0[layout.v(i)] = q.ravel(), v.ravel()
            x0[layout.a(i)], x0[layout.tau(i)] = a.ravel(), tau.ravel()
            x0[layout.duration(i)] = duration
            scale[layout.v(i)] = np.tile(task.v_scale, points)
            scale[layout.a(i)] = np.tile(task.a_scale, points - 1)
            scale[layout.tau(i)] = np.tile(task.tau_scale, points - 1)
            scale[layout.duration(i)] = description.duration_scale
        if layout.with_design:
            x0[layout.design()] = description.design_guess
            scale[layout.design()] = description.design_scale
        return layout.spread_copies(x0), layout.spread_copies(scale)

    # -- reading the solution -------------------------------------------------------------------

    def outcome(self, run: SolverRun, numeric: NumericProblem) -> SolverOutcome:
        return ipopt_outcome(run.stats, run.seconds)

    def design_vector(self, x: Vector) -> Vector | None:
        return x[self.layout.design()] if self.layout.with_design else None

    def task_arrays(
        self, x: Vector, task: int, actuators: Sequence[ActuatorParameters]
    ) -> TaskArrays:
        return self.layout.unpack_task(x, task)
