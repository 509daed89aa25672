"""The co-design NLP in numbers (bounds, initial guess, scales, parameters), worked out once.

Both transcriptions, IPOPT's sparse NLP (`codesign.solvers.ipopt`) and fatrop's stage chain
(`codesign.solvers.fatrop`), bound, start, scale and parametrise the same quantities: per task
and collocation node q and v, per interval a (and, in IPOPT's, tau_m), per task T, and the
design gamma. `describe` computes them from the robot, the tasks, the setup, the design guess
and the warm start; each builder only maps them onto its own variable layout, so the two cannot
disagree on what a bound or a scale is.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from codesign.model.actuation import ActuatorParameters
from codesign.model.design import Design, DesignBounds
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec
from codesign.ocp.assembly import TaskArrays, task_guesses
from codesign.ocp.results import SolveResult
from codesign.ocp.setup import ProblemSetup
from codesign.ocp.transcription import pack_actuators, position_bounds

Vector = npt.NDArray[np.float64]

MIN_SCALE = 1e-2
"""Smallest variable scale: a guess near zero must not blow the scaled variable up."""
MIN_TORQUE_SCALE = 0.1
"""Smallest torque-defect scale, N m."""


@dataclass(frozen=True, slots=True, eq=False)
class TaskDescription:
    """One task: node bounds, initial guess, scales and cost parameters."""

    q_lower: Vector
    """Position bounds, rad, shape (N_p, nv): the joint limits, node 0 fixed to the start;
    -inf/+inf for continuous joints."""
    q_upper: Vector
    v_lower: Vector
    """Speed bounds, rad/s, shape (N_p, nv): -+v_max, node 0 fixed to the start speed, the
    last node to rest."""
    v_upper: Vector
    guess: TaskArrays
    """The starting (q, v, a, tau_m, T): the warm start's, resampled, or trapezoidal."""
    v_scale: Vector
    """Per joint, rad/s, shape (nv,): the guess's peak speed (>= MIN_SCALE)."""
    a_scale: Vector
    """Per joint, rad/s^2, shape (nv,)."""
    tau_scale: Vector
    """Per joint motor torque, N m, shape (nv,)."""
    target: Vector
    """Payload target, m, shape (3,)."""
    weight: float

    @property
    def start_q(self) -> Vector:
        """Start position, rad, shape (nv,)."""
        return self.q_lower[0]

    @property
    def start_v(self) -> Vector:
        """Start speed, rad/s, shape (nv,)."""
        return self.v_lower[0]


@dataclass(frozen=True, slots=True, eq=False)
class ProblemDescription:
    """Every task's description plus what the tasks share (T's range, gamma, weights)."""

    tasks: tuple[TaskDescription, ...]
    duration_bounds: tuple[float, float]
    """Bounds on every task's T, s."""
    duration_scale: float
    """Scale of every T, s (the initial duration)."""
    design_lower: Vector | None
    """Bounds on gamma = (motor masses, gear ratios), shape (2 nv,); None when unbounded."""
    design_upper: Vector | None
    design_guess: Vector
    """Starting gamma, shape (2 nv,); zeros when no design is given."""
    design_scale: Vector
    """Scale of gamma, shape (2 nv,)."""
    torque_scale: Vector
    """Per joint, N m, shape (nv,): the guesses' peak joint torque, by which IPOPT's
    torque-defect rows are divided."""
    fixed_actuators: Vector
    """Packed fixed actuator parameters (ACTUATOR_FIELDS per joint); empty in co-design."""
    w_t: float
    w_pos: float
    payload_mass: float
    """kg."""

    @property
    def targets(self) -> Vector:
        """Every task's payload target, task after task, shape (3 N_t,)."""
        return np.concatenate([task.target for task in self.tasks])

    @property
    def weights(self) -> Vector:
        """Task weights, shape (N_t,)."""
        return np.array([task.weight for task in self.tasks])


def describe(
    robot: RobotModel,
    tasks: Sequence[TaskSpec],
    setup: ProblemSetup,
    guess_actuators: Sequence[ActuatorParameters],
    *,
    design_guess: Design | None = None,
    warm_start: SolveResult | None = None,
    bounds: DesignBounds | None = None,
    fixed_actuators: Sequence[ActuatorParameters] = (),
) -> ProblemDescription:
    """The numbers of one solve, for any transcription (see the module docstring).

    `guess_actuators` realise the trapezoidal guesses and set the torque scales;
    `fixed_actuators` are the parameters of a fixed-design solve (none in co-design).
    """
    guesses = task_guesses(robot, tasks, guess_actuators, setup, warm_start)
    gamma = design_guess.vector if design_guess is not None else np.zeros(2 * robot.nv)
    return ProblemDescription(
        tasks=tuple(
            _task(robot, task, guess, setup) for task, guess in zip(tasks, guesses, strict=True)
        ),
        duration_bounds=setup.transcription.duration_bounds,
        duration_scale=setup.transcription.initial_duration,
        design_lower=bounds.lower(robot.nv) if bounds is not None else None,
        design_upper=bounds.upper(robot.nv) if bounds is not None else None,
        design_guess=gamma,
        design_scale=np.maximum(np.abs(gamma), MIN_SCALE),
        torque_scale=torque_scale(guesses, guess_actuators),
        fixed_actuators=(
            np.asarray(pack_actuators(list(fixed_actuators)), dtype=float)
            if fixed_actuators
            else np.zeros(0)
        ),
        w_t=setup.weights.w_t,
        w_pos=setup.weights.w_pos,
        payload_mass=setup.payload_mass,
    )


def _task(
    robot: RobotModel, task: TaskSpec, guess: TaskArrays, setup: ProblemSetup
) -> TaskDescription:
    points = setup.transcription.points
    q_min, q_max = position_bounds(robot)
    q_lower, q_upper = np.tile(q_min, (points, 1)), np.tile(q_max, (points, 1))
    q_lower[0] = q_upper[0] = task.start
    v_lower, v_upper = np.tile(-robot.v_max, (points, 1)), np.tile(robot.v_max, (points, 1))
    v_lower[0] = v_upper[0] = task.initial_velocity(robot.nv)
    v_lower[-1] = v_upper[-1] = 0.0
    _, v, a, tau, _ = guess
    return TaskDescription(
        q_lower=q_lower,
        q_upper=q_upper,
        v_lower=v_lower,
        v_upper=v_upper,
        guess=guess,
        v_scale=peak(v),
        a_scale=peak(a),
        tau_scale=peak(tau),
        target=np.asarray(task.target, dtype=float),
        weight=task.weight,
    )


def peak(values: Vector) -> Vector:
    """Per-column peak magnitude of node-major values (>= MIN_SCALE), shape (nv,)."""
    return np.maximum(np.abs(values).max(axis=0), MIN_SCALE)


def torque_scale(guesses: Sequence[TaskArrays], actuators: Sequence[ActuatorParameters]) -> Vector:
    """Per-joint scale of the torque defects: the peak joint torque of the guesses."""
    ratio = np.array([float(act.gear_ratio) for act in actuators])
    peaks = [np.abs(tau * ratio).max(axis=0) for _, _, _, tau, _ in guesses]
    return np.maximum(np.max(peaks, axis=0), MIN_TORQUE_SCALE)
