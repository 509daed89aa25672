"""Builds the multi-task NLP, compiles it once per problem shape, and solves it.

Everything that varies between solves of the same shape (task targets and weights, fixed
actuator parameters, cost weights, payload, variable scales) enters the NLP as a parameter
vector p. The compiled solver (expanded graph, exact derivatives, IPOPT instance) is therefore
cached per shape and reused: component selection re-optimises dozens of fixed designs, and a
weight sweep dozens of co-designs, each paying the compilation only once per process.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design, DesignBounds, ParametricActuation
from codesign.model.dynamics import payload_position_function
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.assembly import (
    TaskArrays,
    ipopt_timings,
    optimised_result,
    task_guesses,
)
from codesign.ocp.results import IPOPT_STATUS, SolveResult, SolveStatus
from codesign.ocp.setup import CancelCheck, IterationCallback, ProblemSetup
from codesign.ocp.transcription import (
    ACTUATOR_FIELDS,
    LIMIT_ROWS_LOWER,
    LIMIT_ROWS_UPPER,
    interval_function,
    pack_actuators,
    position_bounds,
)
from codesign.solvers.cache import SolverCache, shape_key
from codesign.solvers.ipopt.derivatives import expanded_problem
from codesign.solvers.ipopt.layout import NlpLayout, SplitVariables
from codesign.solvers.ipopt.monitor import IterationRelay

CACHE_SIZE = 4
"""Compiled solvers kept per process (each holds one problem shape)."""


@dataclass(slots=True)
class _Compiled:
    """One compiled problem shape."""

    solver: ca.Function
    relay: IterationRelay
    lbg: npt.NDArray[np.float64]
    ubg: npt.NDArray[np.float64]
    lock: threading.Lock


_CACHE: SolverCache[_Compiled] = SolverCache(CACHE_SIZE)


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


class NlpBuilder:
    """The NLP of one set of tasks in one design mode (co-design or fixed actuators)."""

    def __init__(
        self,
        robot: RobotModel,
        tasks: tuple[TaskSpec, ...],
        setup: ProblemSetup,
        *,
        actuation: ParametricActuation | None = None,
        bounds: DesignBounds | None = None,
        fixed_actuators: Sequence[ActuatorParameters] | None = None,
    ) -> None:
        self.robot, self.tasks, self.setup = robot, tasks, setup
        self.actuation, self.bounds = actuation, bounds
        self.fixed_actuators = list(fixed_actuators or [])
        self.layout = NlpLayout(
            robot.nv,
            len(tasks),
            setup.transcription.points,
            with_design=actuation is not None,
            lifted=setup.solver.lift_shared,
        )
        self._torque_scale = np.ones((robot.nv, 1))

    def solve(
        self,
        guess_actuators: Sequence[ActuatorParameters],
        design_guess: Design | None,
        warm_start: SolveResult | None,
        on_iteration: IterationCallback | None,
        cancel: CancelCheck | None,
    ) -> SolveResult:
        """Solve from the given guess; returns a result whatever IPOPT's outcome."""
        started = time.perf_counter()
        x0 = self._initial_point(guess_actuators, design_guess, warm_start)
        scale = self._scales(x0)
        lbx, ubx = self._bounds()
        compiled = self._compiled()
        with compiled.lock:
            compiled.relay.reset(on_iteration, cancel, started)
            solve_started = time.perf_counter()
            raw = compiled.solver(
                x0=x0 / scale,
                lbx=lbx / scale,
                ubx=ubx / scale,
                lbg=compiled.lbg,
                ubg=compiled.ubg,
                p=self._parameter_values(scale),
            )
            solve_wall = time.perf_counter() - solve_started
            stats = compiled.solver.stats()
            log, error = compiled.relay.log, compiled.relay.callback_error
        if error is not None:
            raise error
        x_opt = np.asarray(raw["x"], dtype=float).ravel() * scale
        return self._result(x_opt, stats, log, started, solve_wall)

    # -- compilation ----------------------------------------------------------------------------

    def _compiled(self) -> _Compiled:
        key = shape_key(self.robot, self.layout, self.setup, self.actuation)
        return _CACHE.get(key, self._compile)

    def _compile(self) -> _Compiled:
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
        return _Compiled(solver, relay, lbg, ubg, threading.Lock())

    def _parameter_sizes(self) -> list[int]:
        n, tasks = self.robot.nv, len(self.tasks)
        fixed = 0 if self.actuation is not None else n * len(ACTUATOR_FIELDS)
        return [self.layout.size, 3 * tasks, tasks, n, fixed, 1, 1, 1]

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
        )

    def _parameter_values(self, scale: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        weights = self.setup.weights
        fixed = (
            np.asarray(pack_actuators(self.fixed_actuators), dtype=float)
            if self.actuation is None
            else np.zeros(0)
        )
        return np.concatenate(
            [
                scale,
                np.concatenate([task.target for task in self.tasks]),
                [task.weight for task in self.tasks],
                self._torque_scale.ravel(),
                fixed,
                [weights.w_t, weights.w_pos, self.setup.payload_mass],
            ]
        )

    def _build(self) -> tuple[dict[str, ca.MX], np.ndarray, np.ndarray]:
        layout, robot, n = self.layout, self.robot, self.robot.nv
        x_scaled = ca.MX.sym("x", layout.size)
        p = ca.MX.sym("p", int(sum(self._parameter_sizes())))
        par = self._parameters(p)
        parts = layout.split(x_scaled * par.scale)
        interval = interval_function(robot, self.setup.transcription).map(layout.intervals)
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
        endpoint = payload_position_function(robot).map(len(self.tasks))(parts.q_final)
        position_error = ca.sum1((par.targets - endpoint) ** 2)
        terminal = par.w_t * parts.durations + par.w_pos * position_error
        interval_weights = ca.kron(par.weights.T, ca.DM.ones(1, layout.points - 1))
        objective = ca.sum2(running * interval_weights) + ca.mtimes(terminal, par.weights)
        links = parts.copy_links if parts.copy_links is not None else ca.MX(0, 1)
        g = ca.vertcat(ca.vec(defects), links, ca.vec(limits))
        equalities = defects.numel() + links.numel()
        rows = layout.intervals * n
        lbg = np.concatenate([np.zeros(equalities), np.tile(LIMIT_ROWS_LOWER, rows)])
        ubg = np.concatenate([np.zeros(equalities), np.tile(LIMIT_ROWS_UPPER, rows)])
        return {"x": x_scaled, "f": objective, "g": g, "p": p}, lbg, ubg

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

    # -- bounds, guesses, scaling ---------------------------------------------------------------

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        robot, layout = self.robot, self.layout
        lower, upper = layout.empty(-np.inf), layout.empty(np.inf)
        low_t, high_t = self.setup.transcription.duration_bounds
        q_lower, q_upper = position_bounds(robot)
        for i, task in enumerate(self.tasks):
            lower[layout.q(i)] = np.tile(q_lower, layout.points)
            upper[layout.q(i)] = np.tile(q_upper, layout.points)
            lower[layout.v(i)] = np.tile(-robot.v_max, layout.points)
            upper[layout.v(i)] = np.tile(robot.v_max, layout.points)
            start = layout.node(layout.q(i), 0)
            lower[start] = upper[start] = task.start
            v_start = layout.node(layout.v(i), 0)
            v_end = layout.node(layout.v(i), layout.points - 1)
            lower[v_start] = upper[v_start] = task.initial_velocity(robot.nv)
            lower[v_end] = upper[v_end] = 0.0
            lower[layout.duration(i)], upper[layout.duration(i)] = low_t, high_t
        if layout.with_design and self.bounds is not None:
            lower[layout.design()] = self.bounds.lower(robot.nv)
            upper[layout.design()] = self.bounds.upper(robot.nv)
        return layout.spread_copies(lower), layout.spread_copies(upper)

    def _initial_point(
        self,
        actuators: Sequence[ActuatorParameters],
        design: Design | None,
        warm_start: SolveResult | None,
    ) -> npt.NDArray[np.float64]:
        layout, x0 = self.layout, self.layout.empty(0.0)
        guesses = task_guesses(self.robot, self.tasks, actuators, self.setup, warm_start)
        for i, (q, v, a, tau, duration) in enumerate(guesses):
            x0[layout.q(i)], x0[layout.v(i)] = q.ravel(), v.ravel()
            x0[layout.a(i)], x0[layout.tau(i)] = a.ravel(), tau.ravel()
            x0[layout.duration(i)] = duration
        self._torque_scale = torque_scale(guesses, actuators)
        if layout.with_design and design is not None:
            x0[layout.design()] = design.vector
        return layout.spread_copies(x0)

    def _scales(self, x0: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Per-variable scale so the scaled NLP variables are of order one."""
        layout, scale = self.layout, self.layout.empty(1.0)
        for i in range(len(self.tasks)):
            for block in (layout.v(i), layout.a(i), layout.tau(i)):
                values = x0[block].reshape(-1, self.robot.nv)
                peak = np.maximum(np.abs(values).max(axis=0), 1e-2)
                scale[block] = np.tile(peak, values.shape[0])
            scale[layout.duration(i)] = self.setup.transcription.initial_duration
        if layout.with_design:
            scale[layout.design()] = np.maximum(np.abs(x0[layout.design()]), 1e-2)
        return layout.spread_copies(scale)

    # -- results --------------------------------------------------------------------------------

    def _result(
        self,
        x_opt: npt.NDArray[np.float64],
        stats: dict,
        log: tuple,
        started: float,
        solve_wall: float,
    ) -> SolveResult:
        layout, robot = self.layout, self.robot
        design, actuators = None, list(self.fixed_actuators)
        if self.actuation is not None:
            design = clipped_design(x_opt[layout.design()], self.bounds, robot.nv)
            actuators = self.actuation.for_design(design)
        return_code = str(stats.get("return_status", "unknown"))
        status = IPOPT_STATUS.get(return_code, SolveStatus.FAILED)
        solver_time, evaluation_time, objective = ipopt_timings(stats, solve_wall)
        return optimised_result(
            robot,
            self.tasks,
            self.setup,
            actuators,
            design,
            [layout.unpack_task(x_opt, i) for i in range(len(self.tasks))],
            (status, return_code, int(stats.get("iter_count", 0))),
            (time.perf_counter() - started, solver_time, evaluation_time),
            objective,
            log,
            x_opt,
        )


def torque_scale(
    guesses: Sequence[TaskArrays], actuators: Sequence[ActuatorParameters]
) -> npt.NDArray[np.float64]:
    """Per-joint scale of the torque defects: the peak joint torque of the guesses (>= 0.1 N m)."""
    ratio = np.array([float(act.gear_ratio) for act in actuators])
    peaks = [np.abs(tau * ratio).max(axis=0) for _, _, _, tau, _ in guesses]
    return np.maximum(np.max(peaks, axis=0), 0.1).reshape(-1, 1)


def clipped_design(gamma: npt.NDArray[np.float64], bounds: DesignBounds | None, nv: int) -> Design:
    """The solver's design, clipped into the bounds (IPOPT may sit a hair outside them)."""
    if bounds is not None:
        gamma = np.clip(gamma, bounds.lower(nv), bounds.upper(nv))
    return Design.from_vector(gamma)
