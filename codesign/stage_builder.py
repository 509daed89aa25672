"""Co-design as one stage chain (`codesign.stage_layout`) solved by fatrop.

fatrop is an interior-point solver with IPOPT's algorithm (filter line search, inertia
correction) whose linear algebra is a Riccati recursion over the stages instead of a general
sparse factorisation. On the chain of N_t N_p stages its step costs time linear in N_t, and the
stage functions are compiled to C (`codesign.native`). Everything that varies between solves of
one shape is in the parameter vector, so the solver is compiled once per shape and process.
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.actuation import ActuatorParameters
from codesign.design import Design, DesignBounds, ParametricActuation
from codesign.native import compiled
from codesign.nlp_builder import clipped_design, robot_key, torque_scale
from codesign.problem_setup import CancelCheck, IterationCallback, ProblemSetup
from codesign.result_assembly import TaskArrays, optimised_result, task_guesses
from codesign.results import SolveResult, SolveStatus
from codesign.robot import RobotModel
from codesign.solver_callback import IterationProbe
from codesign.stage_functions import boundary_stage, final_stage, interval_stage
from codesign.stage_layout import StageLayout
from codesign.stage_nlp import StageKinds, StageNlp
from codesign.tasks import TaskSpec
from codesign.transcription import LIMIT_ROWS_LOWER, LIMIT_ROWS_UPPER

CACHE_SIZE = 4


@dataclass(slots=True)
class _Compiled:
    solver: ca.Function
    nlp: StageNlp
    probe: IterationProbe
    lbg: npt.NDArray[np.float64]
    ubg: npt.NDArray[np.float64]
    lock: threading.Lock


_CACHE: OrderedDict[tuple, _Compiled] = OrderedDict()
_CACHE_LOCK = threading.Lock()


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
        self.layout = StageLayout(robot.nv, len(tasks), setup.transcription.points)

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
        parameters = self._parameter_values(compiled_problem.nlp, scale, guesses, guess_actuators)
        with compiled_problem.lock:
            probe = compiled_problem.probe
            probe.reset(on_iteration, cancel, started, parameters)
            probe.set_bounds(lbx / scale, ubx / scale, compiled_problem.lbg, compiled_problem.ubg)
            solve_started = time.perf_counter()
            raw = compiled_problem.solver(
                x0=x0 / scale,
                lbx=lbx / scale,
                ubx=ubx / scale,
                lbg=compiled_problem.lbg,
                ubg=compiled_problem.ubg,
                p=parameters,
            )
            solve_wall = time.perf_counter() - solve_started
            stats = compiled_problem.solver.stats()
            log, error, last_x = probe.log, probe.callback_error, probe.last_x
        if error is not None:
            raise error
        x_scaled = np.asarray(raw["x"], dtype=float).ravel()
        status, return_code = _status(stats, probe.cancelled)
        if probe.cancelled and last_x is not None:
            x_scaled = last_x  # fatrop stopped inside an evaluation: keep the last iterate
        x_opt = x_scaled * scale
        # fatrop times its own evaluations; the rest of the wall time is its linear algebra.
        fatrop_stats = stats.get("fatrop", {})
        evaluation = sum(
            float(value)
            for key, value in fatrop_stats.items()
            if key.startswith("eval_") and key.endswith("_time")
        )
        design = clipped_design(x_opt[self.layout.design(0)[0]], self.bounds, self.robot.nv)
        return optimised_result(
            self.robot,
            self.tasks,
            self.setup,
            self.actuation.for_design(design),
            design,
            [self._unpack(x_opt, i) for i in range(len(self.tasks))],
            (status, return_code, int(stats.get("iter_count", len(log)))),
            (time.perf_counter() - started, max(solve_wall - evaluation, 0.0), evaluation),
            float(np.asarray(raw["f"]).ravel()[0]),
            log,
            x_opt,
        )

    # -- compilation ----------------------------------------------------------------------------

    def _cache_key(self) -> tuple:
        return (
            *robot_key(self.robot),
            self.layout,
            self.setup.transcription,
            self.setup.solver,
            repr(self.actuation),
        )

    def _compiled(self) -> _Compiled:
        key = self._cache_key()
        with _CACHE_LOCK:
            if key in _CACHE:
                _CACHE.move_to_end(key)
                return _CACHE[key]
        result = self._compile()
        with _CACHE_LOCK:
            _CACHE[key] = result
            while len(_CACHE) > CACHE_SIZE:
                _CACHE.popitem(last=False)
        return result

    def _compile(self) -> _Compiled:
        transcription = self.setup.transcription
        kinds = StageKinds(
            interval_stage(self.robot, self.actuation, transcription),
            boundary_stage(self.robot),
            final_stage(self.robot),
        )
        kinds = kinds.with_functions(compiled(kinds.functions(), "codesign_stages"))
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
        return _Compiled(solver, nlp, probe, lbg, ubg, threading.Lock())

    def _row_bounds(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        lay, n = self.layout, self.robot.nv
        lower, upper = np.zeros(lay.rows), np.zeros(lay.rows)
        path = lay.row_indices(lay.interval_stages, lay.nx + lay.path_rows)[lay.nx + n :]
        lower[path] = np.tile(LIMIT_ROWS_LOWER, n)[:, None]
        upper[path] = np.tile(LIMIT_ROWS_UPPER, n)[:, None]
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
        for i, (q, v, a, tau, duration) in enumerate(guesses):
            x0[lay.q(i)], x0[lay.v(i)] = q, v
            x0[lay.a(i)], x0[lay.tau(i)] = a, tau
            x0[lay.duration(i)], x0[lay.design(i)] = duration, gamma
            for block, values in ((lay.v(i), v), (lay.a(i), a), (lay.tau(i), tau)):
                scale[block] = np.maximum(np.abs(values).max(axis=0), 1e-2)
            scale[lay.duration(i)] = self.setup.transcription.initial_duration
            scale[lay.design(i)] = gamma_scale
            if i > 0:
                x0[lay.next_duration(i - 1)] = duration
                scale[lay.next_duration(i - 1)] = self.setup.transcription.initial_duration
        return x0, scale

    def _bounds(self) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
        """Joint limits everywhere; T and gamma bounded once (their copies are chained)."""
        lay, robot = self.layout, self.robot
        lower, upper = np.full(lay.size, -np.inf), np.full(lay.size, np.inf)
        low_t, high_t = self.setup.transcription.duration_bounds
        for i, task in enumerate(self.tasks):
            lower[lay.q(i)], upper[lay.q(i)] = robot.q_min, robot.q_max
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
        self,
        nlp: StageNlp,
        scale: npt.NDArray[np.float64],
        guesses: Sequence[TaskArrays],
        actuators: Sequence[ActuatorParameters],
    ) -> npt.NDArray[np.float64]:
        lay, setup, n = self.layout, self.setup, self.robot.nv
        weights = setup.weights
        torque = torque_scale(guesses, actuators).ravel()
        intervals = lay.interval_stages
        task_of = intervals // lay.points
        task_weight = np.array([task.weight for task in self.tasks])
        interval = np.vstack(
            [
                scale[lay.state_indices(intervals)],
                scale[lay.control_indices(intervals, lay.nu)],
                scale[lay.state_indices(intervals + 1)],
                np.repeat(torque[:, None], intervals.size, axis=1),
                task_weight[task_of][None, :],
                np.full((1, intervals.size), setup.payload_mass),
                np.full((1, intervals.size), 1.0 / (lay.points - 1)),
            ]
        )
        tails = [
            np.concatenate([task.target, [task.weight, weights.w_t, weights.w_pos]])
            for task in self.tasks
        ]
        boundary = np.zeros((nlp.kinds.boundary.parameters, lay.boundary_stages.size))
        for i, stage in enumerate(lay.boundary_stages):
            following = self.tasks[i + 1]
            boundary[:, i] = np.concatenate(
                [
                    scale[lay.state_indices(np.array([stage]))[:, 0]],
                    scale[lay.state_indices(np.array([stage + 1]))[:, 0]],
                    following.start,
                    following.initial_velocity(n),
                    tails[i],
                ]
            )
        final_state = lay.state_indices(np.array([lay.final_stage]))[:, 0]
        final = np.concatenate([scale[final_state], tails[-1]])
        return nlp.pack_parameters(interval, boundary, final)

    def _unpack(self, x: npt.NDArray[np.float64], task: int) -> TaskArrays:
        lay = self.layout
        return (
            x[lay.q(task)].copy(),
            x[lay.v(task)].copy(),
            x[lay.a(task)].copy(),
            x[lay.tau(task)].copy(),
            float(x[lay.duration(task)[0]]),
        )


def _status(stats: dict, cancelled: bool) -> tuple[SolveStatus, str]:
    """(status, return code) from fatrop's statistics."""
    if cancelled:
        return SolveStatus.CANCELLED, "User_Requested_Stop"
    flag = int(stats.get("fatrop", {}).get("return_flag", -1))
    code = f"fatrop_{stats.get('unified_return_status', flag)}"
    if stats.get("success", False):
        return SolveStatus.CONVERGED, code
    if "LIMITED" in code:
        return SolveStatus.MAX_ITER, code
    return SolveStatus.FAILED, code
