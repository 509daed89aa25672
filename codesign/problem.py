"""One NLP over all tasks, sharing the design; solved by CasADi's IPOPT with MUMPS.

Two modes share one builder: co-design (gamma free, actuator parameters from the catalogue fits)
and trajectory optimisation with the actuators fixed (a parametric design or real catalogue
parts). Every result is re-checked numerically (`codesign.evaluation`) before it is returned.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.actuation import ActuatorParameters
from codesign.design import Design, DesignBounds, ParametricActuation
from codesign.dynamics import payload_position_function
from codesign.errors import TaskError
from codesign.evaluation import (
    CostWeights,
    evaluate_trajectory,
    motor_torques_for,
    trajectory_residuals,
)
from codesign.nlp_derivatives import expanded_problem
from codesign.nlp_layout import NlpLayout, SplitVariables
from codesign.results import IPOPT_STATUS, IterationReport, SolveResult, SolveStatus
from codesign.robot import RobotModel
from codesign.solver_callback import IterationRelay
from codesign.tasks import TaskSpec, trapezoidal_guess, validate_tasks
from codesign.transcription import (
    ACTUATOR_FIELDS,
    LIMITS_PER_JOINT,
    Transcription,
    interval_function,
    pack_actuators,
)

SYMBOL = ca.MX
IterationCallback = Callable[[IterationReport], None]
CancelCheck = Callable[[], bool]


@dataclass(frozen=True, slots=True)
class SolverOptions:
    """IPOPT settings, written out in one place."""

    max_iter: int = 3000
    tol: float = 1e-6
    acceptable_tol: float = 1e-4
    linear_solver: str = "mumps"
    print_level: int = 0
    mu_init: float = 1e-2
    """Initial barrier parameter; small because the initial guess is already feasible-ish."""
    expand: bool = True
    lift_shared: bool = True
    """Per-interval copies of T and gamma (see `NlpLayout.lifted`)."""
    """Expand to SX and form exact derivatives once (`codesign.nlp_derivatives`)."""
    extra: tuple[tuple[str, object], ...] = field(default_factory=tuple)

    def ipopt_options(self) -> dict[str, object]:
        """The `ipopt.*` dictionary handed to `casadi.nlpsol`."""
        options: dict[str, object] = {
            "max_iter": self.max_iter,
            "tol": self.tol,
            "acceptable_tol": self.acceptable_tol,
            "linear_solver": self.linear_solver,
            "print_level": self.print_level,
            "sb": "yes",
            # Measured on arm3 (bench/bench_codesign.py): the monotone barrier from a small
            # mu_init needs fewer iterations than "adaptive" here, and skips the adaptive
            # strategy's extra quality-function solves (a third of IPOPT's time at 10 tasks).
            "mu_strategy": "monotone",
            "mu_init": self.mu_init,
        }
        options.update(dict(self.extra))
        return options


@dataclass(frozen=True, slots=True)
class ProblemSetup:
    """Everything a solve needs besides the robot, the tasks and the actuators."""

    payload_mass: float = 0.25
    """kg."""
    weights: CostWeights = field(default_factory=CostWeights)
    transcription: Transcription = field(default_factory=Transcription)
    solver: SolverOptions = field(default_factory=SolverOptions)


def solve_codesign(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    actuation: ParametricActuation,
    *,
    initial_design: Design,
    bounds: DesignBounds | None = None,
    setup: ProblemSetup | None = None,
    on_iteration: IterationCallback | None = None,
    cancel: CancelCheck | None = None,
    warm_start: SolveResult | None = None,
) -> SolveResult:
    """Optimise one shared design and every task's trajectory together (paper eq. (6))."""
    setup = setup or ProblemSetup()
    bounds = bounds or DesignBounds()
    bounds.validate(initial_design)
    checked = _prepare(robot, tasks, setup)
    start = warm_start.design if warm_start and warm_start.design else initial_design
    guess_actuators = actuation.for_design(start)
    nlp = _NlpBuilder(robot, checked, setup, actuation=actuation, bounds=bounds)
    result = nlp.solve(guess_actuators, start, warm_start, on_iteration, cancel)
    return result


def optimise_trajectories(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    actuators: Sequence[ActuatorParameters],
    *,
    design: Design | None = None,
    setup: ProblemSetup | None = None,
    on_iteration: IterationCallback | None = None,
    cancel: CancelCheck | None = None,
    warm_start: SolveResult | None = None,
) -> SolveResult:
    """Optimise every task's trajectory for fixed actuators (Table I case 2, selection)."""
    setup = setup or ProblemSetup()
    checked = _prepare(robot, tasks, setup)
    nlp = _NlpBuilder(robot, checked, setup, fixed_actuators=actuators)
    return nlp.solve(list(actuators), design, warm_start, on_iteration, cancel)


def evaluate_baseline(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    actuators: Sequence[ActuatorParameters],
    *,
    design: Design | None = None,
    setup: ProblemSetup | None = None,
) -> SolveResult:
    """Evaluate the trapezoidal initial trajectories without optimising (Table I case 1)."""
    setup = setup or ProblemSetup()
    checked = _prepare(robot, tasks, setup)
    started = time.perf_counter()
    trajectories = []
    for task in checked:
        q, v, a, tau = _initial_trajectory(robot, task, actuators, setup)
        trajectories.append(
            evaluate_trajectory(
                robot,
                task,
                actuators,
                payload_mass=setup.payload_mass,
                weights=setup.weights,
                q=q,
                v=v,
                a=a,
                tau_m=tau,
                duration=setup.transcription.initial_duration,
            )
        )
    return _finish(
        robot,
        trajectories,
        actuators,
        design,
        setup,
        SolveStatus.EVALUATED,
        "evaluated",
        0,
        time.perf_counter() - started,
        0.0,
        0.0,
        float("nan"),
        (),
    )


def _prepare(
    robot: RobotModel, tasks: Sequence[TaskSpec], setup: ProblemSetup
) -> tuple[TaskSpec, ...]:
    setup.weights.validate()
    setup.transcription.validate()
    if not (np.isfinite(setup.payload_mass) and setup.payload_mass >= 0.0):
        raise TaskError(f"robot.payload_mass must be >= 0 kg, got {setup.payload_mass}")
    return validate_tasks(robot, tasks)


def _initial_trajectory(
    robot: RobotModel,
    task: TaskSpec,
    actuators: Sequence[ActuatorParameters],
    setup: ProblemSetup,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    transcription = setup.transcription
    assert task.end_guess is not None  # validate_tasks fills it in
    guess = trapezoidal_guess(
        task.start, task.end_guess, transcription.initial_duration, transcription.points
    )
    tau = motor_torques_for(
        robot,
        actuators,
        setup.payload_mass,
        guess.q[:-1],
        guess.v[:-1],
        guess.a,
        transcription.friction_smoothing,
    )
    return guess.q, guess.v, guess.a, tau


class _NlpBuilder:
    """Builds the NLP for one set of tasks and one design mode, then solves it."""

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
        self.fixed_actuators = fixed_actuators
        self.layout = NlpLayout(
            robot.nv,
            len(tasks),
            setup.transcription.points,
            with_design=actuation is not None,
            lifted=setup.solver.lift_shared,
        )

    def solve(
        self,
        guess_actuators: Sequence[ActuatorParameters],
        design_guess: Design | None,
        warm_start: SolveResult | None,
        on_iteration: IterationCallback | None,
        cancel: CancelCheck | None,
    ) -> SolveResult:
        started = time.perf_counter()
        x0 = self._initial_point(guess_actuators, design_guess, warm_start)
        scale = self._scales(x0)
        problem, lbg, ubg = self._build(scale)
        lbx, ubx = self._bounds()
        relay = IterationRelay(self.layout.size, lbg.size, on_iteration, cancel, started)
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
        solve_started = time.perf_counter()
        raw = solver(x0=x0 / scale, lbx=lbx / scale, ubx=ubx / scale, lbg=lbg, ubg=ubg)
        solve_wall = time.perf_counter() - solve_started
        if relay.callback_error is not None:
            raise relay.callback_error
        stats = solver.stats()
        x_opt = np.asarray(raw["x"], dtype=float).ravel() * scale
        return self._result(x_opt, stats, relay, started, solve_wall)

    # -- construction -------------------------------------------------------------------------

    def _build(self, scale: npt.NDArray[np.float64]) -> tuple[dict, np.ndarray, np.ndarray]:
        layout, robot, n = self.layout, self.robot, self.robot.nv
        x_scaled = SYMBOL.sym("x", layout.size)
        x = x_scaled * ca.DM(scale)
        parts = layout.split(x)
        intervals = layout.intervals
        interval = interval_function(robot, self.setup.transcription).map(intervals, "serial")
        packed = self._interval_actuators(parts)
        out = interval(
            parts.q_now,
            parts.v_now,
            parts.a,
            parts.tau,
            parts.q_next,
            parts.v_next,
            parts.interval_duration,
            packed,
            self.setup.payload_mass,
        )
        defects, limits, running = out[0], out[1], out[2]
        torque_scale = ca.DM(np.tile(self._torque_scale, 1))
        defects = ca.vertcat(defects[: 2 * n, :], defects[2 * n :, :] / torque_scale)
        endpoint = payload_position_function(robot).map(len(self.tasks))(parts.q_final)
        targets = ca.DM(np.column_stack([task.target for task in self.tasks]))
        weights = np.array([task.weight for task in self.tasks])
        w = self.setup.weights
        terminal = w.w_t * parts.durations + w.w_pos * ca.sum1((targets - endpoint) ** 2)
        interval_weights = ca.DM(np.repeat(weights, layout.points - 1)).T
        objective = ca.sum2(running * interval_weights) + ca.dot(ca.DM(weights), terminal.T)
        links = parts.copy_links if parts.copy_links is not None else SYMBOL(0, 1)
        g = ca.vertcat(ca.vec(defects), links, ca.vec(limits))
        equalities = defects.numel() + links.numel()
        lbg = np.concatenate([np.zeros(equalities), np.full(limits.numel(), -np.inf)])
        ubg = np.zeros(g.numel())
        return {"x": x_scaled, "f": objective, "g": g}, lbg, ubg

    def _interval_actuators(self, parts: SplitVariables) -> ca.MX | ca.DM:
        """Packed actuator parameters for every interval (columns)."""
        intervals = self.layout.intervals
        if self.actuation is None:
            return ca.repmat(ca.DM(pack_actuators(self.fixed_actuators or [])), 1, intervals)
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
        for i, task in enumerate(self.tasks):
            lower[layout.q(i)] = np.tile(robot.q_min, layout.points)
            upper[layout.q(i)] = np.tile(robot.q_max, layout.points)
            lower[layout.v(i)] = np.tile(-robot.v_max, layout.points)
            upper[layout.v(i)] = np.tile(robot.v_max, layout.points)
            start = layout.node(layout.q(i), 0)
            lower[start] = upper[start] = task.start
            v_start, v_end = (
                layout.node(layout.v(i), 0),
                layout.node(layout.v(i), layout.points - 1),
            )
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
        joint_torques = []
        for i, task in enumerate(self.tasks):
            if warm_start is not None and len(warm_start.tasks) == len(self.tasks):
                old = warm_start.tasks[i]
                q, v, a, tau, duration = old.q, old.v, old.a, old.tau_m, old.duration
                if q.shape[0] != layout.points:
                    q, v, a, tau = _resample(old, layout.points)
            else:
                q, v, a, tau = _initial_trajectory(self.robot, task, actuators, self.setup)
                duration = self.setup.transcription.initial_duration
            x0[layout.q(i)], x0[layout.v(i)] = q.ravel(), v.ravel()
            x0[layout.a(i)], x0[layout.tau(i)] = a.ravel(), tau.ravel()
            x0[layout.duration(i)] = duration
            ratio = np.array([float(act.gear_ratio) for act in actuators])
            joint_torques.append(np.abs(tau * ratio).max(axis=0))
        self._torque_scale = np.maximum(np.max(joint_torques, axis=0), 0.1).reshape(-1, 1)
        if layout.with_design and design is not None:
            x0[layout.design()] = design.vector
        return layout.spread_copies(x0)

    def _scales(self, x0: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """Per-variable scale so the scaled NLP variables are of order one."""
        layout, scale = self.layout, self.layout.empty(1.0)
        for i in range(len(self.tasks)):
            for block in (layout.v(i), layout.a(i), layout.tau(i)):
                values = x0[block].reshape(-1, self.robot.nv)
                scale[block] = np.tile(
                    np.maximum(np.abs(values).max(axis=0), 1e-2), values.shape[0]
                )
            scale[layout.duration(i)] = self.setup.transcription.initial_duration
        if layout.with_design:
            scale[layout.design()] = np.maximum(np.abs(x0[layout.design()]), 1e-2)
        return layout.spread_copies(scale)

    # -- results --------------------------------------------------------------------------------

    def _result(
        self,
        x_opt: npt.NDArray[np.float64],
        stats: dict,
        relay: IterationRelay,
        started: float,
        solve_wall: float,
    ) -> SolveResult:
        layout, robot = self.layout, self.robot
        design = Design.from_vector(x_opt[layout.design()]) if layout.with_design else None
        if self.actuation is not None and design is not None:
            actuators = self.actuation.for_design(design)
        else:
            actuators = list(self.fixed_actuators or [])
        trajectories = []
        for i, task in enumerate(self.tasks):
            q, v, a, tau, duration = layout.unpack_task(x_opt, i)
            trajectories.append(
                evaluate_trajectory(
                    robot,
                    task,
                    actuators,
                    payload_mass=self.setup.payload_mass,
                    weights=self.setup.weights,
                    q=q,
                    v=v,
                    a=a,
                    tau_m=tau,
                    duration=duration,
                )
            )
        return_code = str(stats.get("return_status", "unknown"))
        status = IPOPT_STATUS.get(return_code, SolveStatus.FAILED)
        timings = _ipopt_timings(stats, solve_wall)
        result = _finish(
            robot,
            trajectories,
            actuators,
            design,
            self.setup,
            status,
            return_code,
            int(stats.get("iter_count", 0)),
            time.perf_counter() - started,
            *timings,
            relay.log,
            x_opt,
        )
        return result


def _ipopt_timings(stats: dict, solve_wall: float) -> tuple[float, float, float]:
    """(IPOPT's own time, time in NLP evaluations, final objective) from `solver.stats()`."""
    evaluation = sum(
        float(value)
        for key, value in stats.items()
        if key.startswith("t_wall_") and key != "t_wall_total"
    )
    objective = float(stats.get("iterations", {}).get("obj", [float("nan")])[-1])
    return max(solve_wall - evaluation, 0.0), evaluation, objective


def _finish(
    robot: RobotModel,
    trajectories: list,
    actuators: Sequence[ActuatorParameters],
    design: Design | None,
    setup: ProblemSetup,
    status: SolveStatus,
    return_code: str,
    iterations: int,
    wall_time: float,
    solver_time: float,
    evaluation_time: float,
    objective: float,
    log: tuple[IterationReport, ...],
    primal: npt.NDArray[np.float64] | None = None,
) -> SolveResult:
    smoothing = setup.transcription.friction_smoothing
    residuals = [
        trajectory_residuals(
            robot,
            trajectory,
            actuators,
            payload_mass=setup.payload_mass,
            friction_smoothing=smoothing,
        )
        for trajectory in trajectories
    ]
    return SolveResult(
        status=status,
        return_code=return_code,
        iterations=iterations,
        wall_time=wall_time,
        solver_time=solver_time,
        evaluation_time=evaluation_time,
        design=design,
        actuators=tuple(_numeric(act) for act in actuators),
        tasks=tuple(trajectories),
        objective=objective,
        max_dynamics_residual=max(r.dynamics for r in residuals),
        max_constraint_violation=max(r.constraints for r in residuals),
        power_smoothing=setup.transcription.power_smoothing,
        iteration_log=log,
        primal=primal,
    )


def _numeric(actuator: ActuatorParameters) -> ActuatorParameters:
    values = {name: float(getattr(actuator, name)) for name in ACTUATOR_FIELDS}
    return ActuatorParameters(**values)


def _resample(old, points: int) -> tuple[np.ndarray, ...]:
    """Interpolate a trajectory onto another grid (warm start across N_p)."""
    old_t = np.linspace(0.0, 1.0, old.q.shape[0])
    new_t = np.linspace(0.0, 1.0, points)
    q = np.column_stack([np.interp(new_t, old_t, old.q[:, j]) for j in range(old.q.shape[1])])
    v = np.column_stack([np.interp(new_t, old_t, old.v[:, j]) for j in range(old.v.shape[1])])
    dt = old.duration / (points - 1)
    a = np.diff(v, axis=0) / dt
    mid_old, mid_new = old_t[:-1], new_t[:-1]
    tau = np.column_stack(
        [np.interp(mid_new, mid_old, old.tau_m[:, j]) for j in range(old.tau_m.shape[1])]
    )
    return q, v, a, tau


__all__ = [
    "LIMITS_PER_JOINT",
    "ProblemSetup",
    "SolverOptions",
    "evaluate_baseline",
    "optimise_trajectories",
    "solve_codesign",
]
