"""Co-design as one stage chain (`codesign.solvers.fatrop.layout`) solved by fatrop.

fatrop is an interior-point solver with IPOPT's algorithm (filter line search, inertia
correction) whose linear algebra is a Riccati recursion over the stages instead of a general
sparse factorisation. On the chain of N_t N_p stages its step costs time linear in N_t, and the
stage functions are compiled to C (`codesign.solvers.native`). Everything that varies between
solves of one shape is in the parameter vector, so the solver is compiled once per shape and
process.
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
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.assembly import TaskArrays, optimised_result, task_guesses
from codesign.ocp.evaluation import motor_torques_for
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.ocp.setup import CancelCheck, IterationCallback, ProblemSetup
from codesign.ocp.transcription import LIMIT_ROWS_LOWER, LIMIT_ROWS_UPPER, position_bounds
from codesign.solvers.cache import SolverCache, shape_key
from codesign.solvers.fatrop.layout import StageLayout
from codesign.solvers.fatrop.probe import IterationProbe
from codesign.solvers.fatrop.regularity import first_non_finite
from codesign.solvers.fatrop.stage_functions import boundary_stage, final_stage, interval_stage
from codesign.solvers.fatrop.stage_nlp import StageKinds, StageNlp
from codesign.solvers.ipopt.builder import clipped_design
from codesign.solvers.native import compiled, needs_compiling

CACHE_SIZE = 4
STAGE_LIBRARY = "codesign_stages"
"""Name stem of the compiled stage-function libraries in the cache directory."""
MAX_START_GRADIENT = 100.0
"""IPOPT's nlp_scaling_max_gradient: the largest objective gradient entry allowed at the start."""


@dataclass(slots=True)
class _Compiled:
    solver: ca.Function
    gradient: ca.Function
    functions: dict[str, ca.Function]
    """nlpsol's ready-made functions (nlp_f, nlp_g, ...), for the start-point check."""
    nlp: StageNlp
    probe: IterationProbe
    lbg: npt.NDArray[np.float64]
    ubg: npt.NDArray[np.float64]
    lock: threading.Lock


_CACHE: SolverCache[_Compiled] = SolverCache(CACHE_SIZE)


class NonFiniteStart(RuntimeError):
    """A NaN or inf in an NLP function at the start point (fatrop would never stop on it)."""


class StageCodesign:
    """The co-design NLP of one set of tasks as a stage chain."""

    def __init__(
        self,
        robot: RobotModel,
        tasks: tuple[TaskSpec, ...],
        setup: ProblemSetup,
        actuation: ParametricActuation,
        bounds: DesignBounds,
    ) -> None:
        self.robot, self.tasks, self.setup = robot, tasks, setup
        self.actuation, self.bounds = actuation, bounds
        self.layout = StageLayout(
            robot.nv,
            len(tasks),
            setup.transcription.points,
            setup.solver.stage_intervals,
            limited=int(robot.limited_joints.size),
        )

    def solve(
        self,
        guess_actuators: Sequence[ActuatorParameters],
        design_guess: Design,
        warm_start: SolveResult | None,
        on_iteration: IterationCallback | None,
        cancel: CancelCheck | None,
    ) -> SolveResult:
        """Solve from the given guess; returns a result whatever fatrop's outcome."""
        started = time.perf_counter()
        guesses = task_guesses(self.robot, self.tasks, guess_actuators, self.setup, warm_start)
        x0, scale = self._initial_point(guesses, design_guess)
        lbx, ubx = self._bounds()
        compiled_problem = self._compiled()
        parameters = self._parameter_values(compiled_problem.nlp, scale)
        # IPOPT scales the objective so its largest gradient entry at the start is at most 100
        # (nlp_scaling_max_gradient); fatrop does not, and at w_t = 1e4 its unscaled dual
        # infeasibility stalled at 2e-4 against tol 1e-6 for 2700 iterations. Same rule here,
        # through the task weights; objectives are reported unscaled.
        gradient = np.asarray(compiled_problem.gradient(x0 / scale, parameters)).ravel()
        objective_scale = min(1.0, MAX_START_GRADIENT / max(np.abs(gradient).max(), 1e-300))
        if objective_scale < 1.0:
            parameters = self._parameter_values(compiled_problem.nlp, scale, objective_scale)
        with compiled_problem.lock:
            probe = compiled_problem.probe
            probe.reset(None, None, started, parameters, objective_scale)
            probe.cancelled = True  # keeps the check's Hessian call out of the iteration log
            non_finite = first_non_finite(
                compiled_problem.functions, self.layout, x0 / scale, parameters
            )
            probe.reset(on_iteration, cancel, started, parameters, objective_scale)
            probe.set_bounds(lbx / scale, ubx / scale, compiled_problem.lbg, compiled_problem.ubg)
            solve_started = time.perf_counter()
            try:
                if non_finite is not None:
                    raise NonFiniteStart(non_finite)
                raw = compiled_problem.solver(
                    x0=x0 / scale,
                    lbx=lbx / scale,
                    ubx=ubx / scale,
                    lbg=compiled_problem.lbg,
                    ubg=compiled_problem.ubg,
                    p=parameters,
                )
                stats = compiled_problem.solver.stats()
            except NonFiniteStart as failure:
                raw, stats = {"x": x0 / scale}, {"error": str(failure), "iter_count": 0}
            except RuntimeError as failure:
                if probe.stopping and probe.last_x is not None:
                    raw, stats = {"x": probe.last_x}, {}  # unwound by the cancel gate
                else:  # a failed result, which solve_codesign hands to IPOPT
                    last = str(failure).strip().splitlines()[-1:] or ["unknown error"]
                    raw, stats = {"x": x0 / scale}, {"error": last[0][:200], "iter_count": 0}
            solve_wall = time.perf_counter() - solve_started
            log, error, stopped = probe.log, probe.callback_error, probe.stopping
        if error is not None:
            raise error
        x_opt = np.asarray(raw["x"], dtype=float).ravel() * scale
        # fatrop counts the starting point as an iteration; IPOPT counts steps taken.
        steps = max(len(log) if stopped else int(stats["iter_count"]), 1) - 1
        status, return_code = _status(stats, stopped)
        # fatrop times its own evaluations; the rest of the wall time is its linear algebra.
        evaluation = sum(
            float(value)
            for key, value in stats.get("fatrop", {}).items()
            if key.startswith("eval_") and key.endswith("_time")
        )
        objective = float(np.asarray(raw["f"]).ravel()[0]) if "f" in raw else float("nan")
        objective /= objective_scale
        if stopped and log:
            objective = log[-1].objective
        design = clipped_design(x_opt[self.layout.design(0)[0]], self.bounds, self.robot.nv)
        actuators = self.actuation.for_design(design)
        return optimised_result(
            self.robot,
            self.tasks,
            self.setup,
            actuators,
            design,
            [self._unpack(x_opt, i, actuators) for i in range(len(self.tasks))],
            (status, return_code, steps),
            (time.perf_counter() - started, max(solve_wall - evaluation, 0.0), evaluation),
            objective,
            log,
            x_opt,
        )

    # -- compilation ----------------------------------------------------------------------------

    def _compiled(self) -> _Compiled:
        return _CACHE.get(self._key(), self._compile)

    def stage_kinds(self) -> StageKinds:
        """The stage functions this layout needs, before compilation."""
        transcription = self.setup.transcription
        lengths = sorted(set(self.layout.segments), reverse=True)
        return StageKinds(
            tuple(
                (steps, interval_stage(self.robot, self.actuation, transcription, steps))
                for steps in lengths
            ),
            boundary_stage(self.robot),
            final_stage(self.robot),
        )

    def needs_compiling(self) -> bool:
        """Whether the next solve will compile C code (seconds; once per robot and machine)."""
        if self._key() in _CACHE:
            return False
        return needs_compiling(self.stage_kinds().functions(), STAGE_LIBRARY)

    def _key(self) -> tuple:
        return shape_key(self.robot, self.layout, self.setup, self.actuation)

    def _compile(self) -> _Compiled:
        kinds = self.stage_kinds()
        kinds = kinds.with_functions(compiled(kinds.functions(), STAGE_LIBRARY))
        nlp = StageNlp(self.layout, kinds)
        probe = IterationProbe(self.layout.size)
        problem, functions = nlp.functions(probe)
        probe.attach(functions["nlp_f"], functions["nlp_g"])
        options: dict[str, object] = {
            "cache": functions,
            **self.layout.fatrop_structure(),
            "fatrop": self.setup.solver.fatrop_options(),
            "print_time": False,
            "error_on_fail": False,
            # The multipliers of p and the bound-multiplier post-processing would need
            # derivatives of the oracle itself, which the compiled stage functions do not have.
            "calc_lam_p": False,
            "calc_lam_x": False,
        }
        solver = ca.nlpsol("codesign_stages", "fatrop", problem, options)
        lbg, ubg = self._row_bounds()
        return _Compiled(
            solver, functions["nlp_grad_f"], functions, nlp, probe, lbg, ubg, threading.Lock()
        )

    def _row_bounds(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Gap rows are equalities; limit rows as LIMIT_ROWS_*; inner-node bounds in [-1, 1]."""
        lay, n = self.layout, self.robot.nv
        lower, upper = np.zeros(lay.rows), np.zeros(lay.rows)
        for steps in set(lay.segments):
            stages = lay.interval_stages(steps)
            path = lay.row_indices(stages, lay.nx + lay.path_rows(steps))[lay.nx :]
            limit_rows = 3 * n * steps
            lower[path[:limit_rows]] = np.tile(LIMIT_ROWS_LOWER, n * steps)[:, None]
            upper[path[:limit_rows]] = np.tile(LIMIT_ROWS_UPPER, n * steps)[:, None]
            lower[path[limit_rows:]], upper[path[limit_rows:]] = -1.0, 1.0
        return lower, upper

    # -- numeric vectors ------------------------------------------------------------------------

    def _initial_point(
        self, guesses: Sequence[TaskArrays], design: Design
    ) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """x0 and the per-variable scales (values of order one after scaling)."""
        lay = self.layout
        x0, scale = np.zeros(lay.size), np.ones(lay.size)
        gamma = design.vector
        gamma_scale = np.maximum(np.abs(gamma), 1e-2)
        nodes = lay.task_start_nodes()
        initial_duration = self.setup.transcription.initial_duration
        for i, (q, v, a, _, duration) in enumerate(guesses):
            x0[lay.q(i)], x0[lay.v(i)], x0[lay.a(i)] = q[nodes], v[nodes], a
            x0[lay.duration(i)], x0[lay.design(i)] = duration, gamma
            scale[lay.v(i)] = np.maximum(np.abs(v).max(axis=0), 1e-2)
            scale[lay.a(i)] = np.maximum(np.abs(a).max(axis=0), 1e-2)
            scale[lay.duration(i)] = initial_duration
            scale[lay.design(i)] = gamma_scale
            if i > 0:
                x0[lay.next_duration(i - 1)] = duration
                scale[lay.next_duration(i - 1)] = initial_duration
        return x0, scale

    def _bounds(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Joint limits at stage nodes; T and gamma bounded once (their copies are chained)."""
        lay, robot = self.layout, self.robot
        lower, upper = np.full(lay.size, -np.inf), np.full(lay.size, np.inf)
        low_t, high_t = self.setup.transcription.duration_bounds
        for i, task in enumerate(self.tasks):
            lower[lay.q(i)], upper[lay.q(i)] = position_bounds(robot)
            lower[lay.v(i)], upper[lay.v(i)] = -robot.v_max, robot.v_max
            lower[lay.v(i)[-1]] = upper[lay.v(i)[-1]] = 0.0
            if i == 0:
                start_q, start_v = lay.q(0)[0], lay.v(0)[0]
                lower[start_q] = upper[start_q] = task.start
                lower[start_v] = upper[start_v] = task.initial_velocity(robot.nv)
                lower[lay.duration(0)[0]], upper[lay.duration(0)[0]] = low_t, high_t
                lower[lay.design(0)[0]] = self.bounds.lower(robot.nv)
                upper[lay.design(0)[0]] = self.bounds.upper(robot.nv)
            else:
                # The jump from the previous task fixes the start; a bound too would repeat it.
                for first in (lay.q(i)[0], lay.v(i)[0]):
                    lower[first], upper[first] = -np.inf, np.inf
                nxt = lay.next_duration(i - 1)
                lower[nxt], upper[nxt] = low_t, high_t
        return lower, upper

    def _parameter_values(
        self, nlp: StageNlp, scale: npt.NDArray[np.float64], objective_scale: float = 1.0
    ) -> npt.NDArray[np.float64]:
        """One parameter matrix per stage group, in the order of `nlp.groups`.

        `objective_scale` multiplies every task weight, i.e. the whole objective.
        """
        lay, setup, n = self.layout, self.setup, self.robot.nv
        weights = setup.weights
        task_weight = objective_scale * np.array([task.weight for task in self.tasks])
        tails = np.array(
            [
                np.concatenate([task.target, [weight, weights.w_t, weights.w_pos]])
                for task, weight in zip(self.tasks, task_weight, strict=True)
            ]
        ).T
        matrices = []
        for group in nlp.groups:
            stages = group.stages
            states = scale[lay.state_indices(stages)]
            task_of = stages // lay.stages_per_task
            if group.kind is nlp.kinds.final:
                matrices.append(np.vstack([states, tails[:, task_of]]))
            elif group.kind is nlp.kinds.boundary:
                following = [self.tasks[i + 1] for i in task_of]
                starts = np.array(
                    [np.concatenate([t.start, t.initial_velocity(n)]) for t in following]
                ).T
                next_states = scale[lay.state_indices(stages + 1)]
                matrices.append(np.vstack([states, next_states, starts, tails[:, task_of]]))
            else:
                controls = scale[group.controls]
                count = stages.size
                matrices.append(
                    np.vstack(
                        [
                            states,
                            controls,
                            scale[lay.state_indices(stages + 1)],
                            task_weight[task_of][None, :],
                            np.full((1, count), setup.payload_mass),
                            np.full((1, count), 1.0 / (lay.points - 1)),
                        ]
                    )
                )
        return nlp.pack_parameters(matrices)

    def _unpack(
        self, x: npt.NDArray[np.float64], task: int, actuators: Sequence[ActuatorParameters]
    ) -> TaskArrays:
        """Every node of one task: stage nodes from x, inner nodes by the same Euler steps.

        The motor torques are the inverse dynamics of the motion (Pinocchio), as the NLP's
        eliminated torques are.
        """
        lay = self.layout
        q_stage, v_stage, a = x[lay.q(task)], x[lay.v(task)], x[lay.a(task)]
        duration = float(x[lay.duration(task)[0]])
        dt = duration / (lay.points - 1)
        q = np.zeros((lay.points, self.robot.nv))
        v = np.zeros_like(q)
        node = 0
        for index, steps in enumerate(lay.segments):
            q[node], v[node] = q_stage[index], v_stage[index]
            for _ in range(steps):
                v[node + 1] = v[node] + dt * a[node]
                q[node + 1] = q[node] + dt * v[node + 1]
                node += 1
        q[-1], v[-1] = q_stage[-1], v_stage[-1]
        tau = motor_torques_for(
            self.robot,
            actuators,
            self.setup.payload_mass,
            q[:-1],
            v[:-1],
            a,
            self.setup.transcription.friction_smoothing,
        )
        return q, v, a.copy(), tau, duration


FATROP_FLAGS = {0: SolveStatus.CONVERGED, 1: SolveStatus.MAX_ITER, 2: SolveStatus.ACCEPTABLE}
"""fatrop's return flags (read off its runs: 2 is its acceptable-level stop)."""
FATROP_CODES = {
    0: "Solve_Succeeded",
    1: "Maximum_Iterations_Exceeded",
    2: "Solved_To_Acceptable_Level",
}


def _status(stats: dict, stopped: bool) -> tuple[SolveStatus, str]:
    """(status, return code) from fatrop's statistics; codes named as IPOPT names them."""
    if stopped:
        return SolveStatus.CANCELLED, "User_Requested_Stop"
    if "error" in stats:
        return SolveStatus.FAILED, f"fatrop: error: {stats['error']}"
    flag = int(stats.get("fatrop", {}).get("return_flag", -1))
    code = f"fatrop: {FATROP_CODES.get(flag, f'return flag {flag}')}"
    return FATROP_FLAGS.get(flag, SolveStatus.FAILED), code
