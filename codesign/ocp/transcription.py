"""Inverse-dynamics direct collocation with semi-implicit Euler (Ferrolho et al.).

One collocation interval k of one task links node k to node k + 1:

    v_{k+1} = v_k + dt a_k,    q_{k+1} = q_k + dt v_{k+1},
    N tau_m,k = G(RNEA_gamma(q_k, v_k, a_k)) + N^2 I a_k + N tau_f(N v_k),

where G is the identity, or with a load-dependent gear loss the torque the gear input needs to
deliver the rigid-body torque (`codesign.model.actuation.gear_output_drive`); `gear_loss` says
which when the graph is built, so a model without that loss keeps the graph it had.

with dt = T / (N_p - 1). `interval_function` builds that interval once, as an expanded SX
function of the node values and the packed actuator parameters; the problem maps it over every
interval of every task. `terminal_cost` is a task's cost at its last node; both transcriptions
(IPOPT's sparse NLP and fatrop's stage chain) build their objectives from these two.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.errors import TaskError
from codesign.model.actuation import (
    PEAK_TORQUE_FACTOR,
    ActuatorParameters,
    Expression,
    electrical_power,
    gear_output_drive,
    gearhead_torque_residuals,
    joint_friction_torque,
    power_limit_residual,
    reflected_inertia,
    speed_limit_residuals,
    torque_limit_residuals,
)
from codesign.model.dynamics import payload_position_expression, rigid_body_torque
from codesign.model.robot import RobotModel

# Order in which one joint's actuator parameters are packed into a vector.
ACTUATOR_FIELDS = (
    "gear_ratio",
    "rotor_inertia",
    "motor_constant",
    "nominal_power",
    "nominal_torque",
    "stall_torque",
    "viscous_friction",
    "coulomb_friction",
    "motor_mass",
    "gearhead_mass",
    "gear_efficiency",
    "gearhead_peak_torque",
)
LIMITS_PER_JOINT = 7
"""Residuals per joint in `limit_residuals`: two each for torque, voltage and gearhead, one for
power."""
# The NLP states the same limits as four normalised rows per joint: |tau_m| / (3 tau_nom),
# |tau_m + K_m^2 w_m| / tau_stall and |n tau_m| / T_int as two-sided rows in [-1, 1], and
# P / P_nom - 1 <= 0. One two-sided row needs one slack where two one-sided rows need two, and
# the rows are unit-free. Without a gearhead limit (T_int = inf) the last row is 0.
LIMIT_ROWS_LOWER = (-1.0, -np.inf, -1.0, -1.0)
LIMIT_ROWS_UPPER = (1.0, 0.0, 1.0, 1.0)
LIMIT_ROWS_PER_JOINT = len(LIMIT_ROWS_LOWER)
"""Limit rows per joint and interval (`limit_rows`)."""


@dataclass(frozen=True, slots=True)
class Transcription:
    """How each task's continuous problem becomes a finite NLP."""

    points: int = 35
    """Collocation points N_p per task."""
    power_smoothing: float = 1.0
    """Width of the tanh smoothing of the positive part of electrical power, W."""
    friction_smoothing: float = 1.0
    """Motor speed over which Coulomb friction's sign is smoothed, rad/s."""
    duration_bounds: tuple[float, float] = (0.05, 5.0)
    """Bounds on each task's final time T, s."""
    initial_duration: float = 0.5
    """Final time of the trapezoidal initial guess, s."""
    baseline_accel_fraction: float = 1.0 / 3.0
    """Share of the trapezoid's duration spent accelerating (and again decelerating), in
    (0, 0.5]; 0.5 is a triangle. The trapezoid is the baseline of Table I and every solve's
    initial guess."""

    def validate(self) -> None:
        """Raise TaskError for settings no solve can use."""
        low, high = self.duration_bounds
        checks = [
            (self.points >= 3, f"Transcription.points must be >= 3, got {self.points}"),
            (_positive(self.power_smoothing), "Transcription.power_smoothing must be > 0"),
            (_positive(self.friction_smoothing), "Transcription.friction_smoothing must be > 0"),
            (
                _positive(low) and high > low,
                f"Transcription.duration_bounds {low}..{high} s must satisfy 0 < min < max",
            ),
            (
                low <= self.initial_duration <= high,
                "Transcription.initial_duration must lie within duration_bounds",
            ),
            (
                bool(np.isfinite(self.baseline_accel_fraction))
                and 0.0 < self.baseline_accel_fraction <= 0.5,
                "Transcription.baseline_accel_fraction must lie in (0, 0.5], "
                f"got {self.baseline_accel_fraction}",
            ),
        ]
        for ok, message in checks:
            if not ok:
                raise TaskError(message, hint="fix the transcription settings")


def _positive(value: float) -> bool:
    return bool(np.isfinite(value) and value > 0.0)


def pack_actuators(actuators: Sequence[ActuatorParameters]) -> ca.SX | npt.NDArray[np.float64]:
    """Stack each joint's parameters in ACTUATOR_FIELDS order, joint after joint."""
    values = [getattr(actuator, field) for actuator in actuators for field in ACTUATOR_FIELDS]
    if all(isinstance(value, int | float | np.floating) for value in values):
        return np.array(values, dtype=float)
    return ca.vertcat(*values)


def unpack_actuators(packed: ca.SX, nv: int) -> list[ActuatorParameters]:
    """Inverse of `pack_actuators` for a symbolic vector."""
    width = len(ACTUATOR_FIELDS)
    return [
        ActuatorParameters(
            **{field: packed[j * width + f] for f, field in enumerate(ACTUATOR_FIELDS)}
        )
        for j in range(nv)
    ]


def limit_residuals(
    actuator: ActuatorParameters, motor_speed: Expression, motor_torque: Expression
) -> list[Expression]:
    """The LIMITS_PER_JOINT actuator limits (14), (15), (21) and the gearhead's of one joint,
    each <= 0."""
    return [
        *torque_limit_residuals(actuator, motor_torque),
        power_limit_residual(actuator, motor_speed, motor_torque),
        *speed_limit_residuals(actuator, motor_speed, motor_torque),
        *gearhead_torque_residuals(actuator, motor_torque),
    ]


def limit_rows(
    actuator: ActuatorParameters, motor_speed: Expression, motor_torque: Expression
) -> list[Expression]:
    """The limits (14), (15), (21) and the gearhead's of one joint as the NLP's rows
    (LIMIT_ROWS_PER_JOINT of them, see LIMIT_ROWS_LOWER)."""
    peak = PEAK_TORQUE_FACTOR * actuator.nominal_torque
    back_emf = motor_torque + actuator.motor_constant**2 * motor_speed
    power = electrical_power(actuator, motor_speed, motor_torque)
    return [
        motor_torque / peak,
        power / actuator.nominal_power - 1.0,
        back_emf / actuator.stall_torque,
        gearhead_torque_row(actuator, motor_torque),
    ]


def gearhead_torque_row(actuator: ActuatorParameters, motor_torque: Expression) -> Expression:
    """n tau_m / T_int, within [-1, 1] when the gearhead takes the joint torque.

    An actuator without a gearhead limit holds the float inf: its row is a structural 0, so no
    inf enters a co-design graph (a discrete actuator's packed inf gives 0 and zero derivatives
    with respect to the variables).
    """
    limit = actuator.gearhead_peak_torque
    if isinstance(limit, int | float) and math.isinf(limit):
        return 0.0 * motor_torque
    return actuator.gear_ratio * motor_torque / limit


def position_bounds(
    robot: RobotModel,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Variable bounds on q, rad, shape (nv,) each: -inf/+inf (no bound) for continuous joints."""
    lower, upper = np.full(robot.nv, -np.inf), np.full(robot.nv, np.inf)
    limited = robot.limited_joints
    lower[limited], upper[limited] = robot.q_min[limited], robot.q_max[limited]
    return lower, upper


def position_bound_rows(robot: RobotModel, q: ca.SX) -> ca.SX:
    """q of the joints with limits, normalised to [-1, 1] by them, shape (len(limited),).

    Only `robot.limited_joints` get a row: the centre of a continuous joint's (-inf, inf)
    range is NaN, and a NaN row makes fatrop stall.
    """
    limited = robot.limited_joints
    if limited.size == 0:
        return ca.SX(0, 1)
    centre = ca.DM((robot.q_max[limited] + robot.q_min[limited]) / 2.0)
    half_range = ca.DM((robot.q_max[limited] - robot.q_min[limited]) / 2.0)
    return (q[[int(j) for j in limited]] - centre) / half_range


def smooth_positive_part(value: ca.SX, width: float) -> ca.SX:
    """tanh-smoothed max(value, 0): exact far from 0, slightly low within ~width of it."""
    return 0.5 * value * (1.0 + ca.tanh(value / width))


def drive_torques(
    robot: RobotModel,
    transcription: Transcription,
    q: ca.SX,
    v: ca.SX,
    a: ca.SX,
    actuators: Sequence[ActuatorParameters],
    payload_mass: ca.SX,
    *,
    gear_loss: bool = False,
) -> ca.SX:
    """Joint torques the drives must deliver at (q, v, a): G(RNEA) + N^2 I a + N tau_f(N v), N·m.

    `gear_loss`: G is `gear_output_drive` (load-dependent loss), else the identity.
    """
    masses = ca.vertcat(*[act.motor_mass + act.gearhead_mass for act in actuators])
    rigid = rigid_body_torque(robot, q, v, a, masses, payload_mass)
    smoothing = transcription.friction_smoothing
    if gear_loss:
        rigid = ca.vertcat(
            *[
                gear_output_drive(act, rigid[j], act.gear_ratio * v[j], smoothing)
                for j, act in enumerate(actuators)
            ]
        )
    return ca.vertcat(
        *[
            # Drive terms summed before adding RNEA, as measured: same floating-point result.
            rigid[j] + (reflected_inertia(act) * a[j] + joint_friction_torque(act, v[j], smoothing))
            for j, act in enumerate(actuators)
        ]
    )


def power_terms(
    transcription: Transcription,
    actuators: Sequence[ActuatorParameters],
    v_next: ca.SX,
    tau: ca.SX,
    dt: ca.SX,
) -> tuple[ca.SX, ca.SX, ca.SX]:
    """(limit rows, running cost, power) of one interval with motor torques tau.

    Semi-implicit Euler moves the joint at v_{k+1} over the interval (q_{k+1} = q_k +
    dt v_{k+1}), so the work tau_k does, the back-EMF and the power are those at v_{k+1}.
    Pricing power at v_k would pay for motion that never happens.
    """
    limits, powers = [], []
    for j, act in enumerate(actuators):
        speed = act.gear_ratio * v_next[j]
        limits.extend(limit_rows(act, speed, tau[j]))
        powers.append(electrical_power(act, speed, tau[j]))
    power = ca.vertcat(*powers)
    running = dt * ca.sum1(smooth_positive_part(power, transcription.power_smoothing))
    return ca.vertcat(*limits), running, power


def interval_terms(
    robot: RobotModel,
    transcription: Transcription,
    q: ca.SX,
    v: ca.SX,
    a: ca.SX,
    tau: ca.SX,
    v_next: ca.SX,
    dt: ca.SX,
    actuators: Sequence[ActuatorParameters],
    payload_mass: ca.SX,
    *,
    gear_loss: bool = False,
) -> tuple[ca.SX, ca.SX, ca.SX, ca.SX]:
    """The physics of one interval: (torque defects, limit rows, running cost, power).

    Torque defects N tau_m - (RNEA + N^2 I a + N tau_f) are zero when feasible (nv rows, N·m);
    the limit rows lie within LIMIT_ROWS_LOWER/UPPER (LIMIT_ROWS_PER_JOINT nv rows); the running
    cost is the smoothed positive electrical energy over the interval (J); power is per joint
    (W).
    """
    required = drive_torques(
        robot, transcription, q, v, a, actuators, payload_mass, gear_loss=gear_loss
    )
    ratios = ca.vertcat(*[act.gear_ratio for act in actuators])
    limits, running, power = power_terms(transcription, actuators, v_next, tau, dt)
    return ratios * tau - required, limits, running, power


def interval_function(
    robot: RobotModel, transcription: Transcription, *, gear_loss: bool = False
) -> ca.Function:
    """The collocation interval as a `casadi.Function`.

    Inputs: q, v, a, tau_m, q_next, v_next (each shape (nv,)), duration T (s), the packed
    actuator parameters (ACTUATOR_FIELDS per joint) and the payload mass (kg).
    Outputs: `defects` (3 nv, zero when feasible: speed, position, joint torque),
    `limits` (LIMIT_ROWS_PER_JOINT nv rows, within LIMIT_ROWS_LOWER/UPPER when feasible),
    `running_cost` (J over the interval, smoothed positive power), `power` (electrical power per
    joint, W); see `interval_terms`. `gear_loss` as in `drive_torques`.
    """
    n = robot.nv
    q, v, a, tau = (ca.SX.sym(name, n) for name in ("q", "v", "a", "tau_m"))
    q_next, v_next = ca.SX.sym("q_next", n), ca.SX.sym("v_next", n)
    duration = ca.SX.sym("duration")
    packed = ca.SX.sym("actuators", n * len(ACTUATOR_FIELDS))
    payload_mass = ca.SX.sym("payload_mass")
    actuators = unpack_actuators(packed, n)
    dt = duration / (transcription.points - 1)
    torque_defects, limits, running, power = interval_terms(
        robot, transcription, q, v, a, tau, v_next, dt, actuators, payload_mass, gear_loss=gear_loss
    )
    defects = ca.vertcat(v_next - v - dt * a, q_next - q - dt * v_next, torque_defects)
    return ca.Function(
        "collocation_interval",
        [q, v, a, tau, q_next, v_next, duration, packed, payload_mass],
        [defects, limits, running, power],
        ["q", "v", "a", "tau_m", "q_next", "v_next", "duration", "actuators", "payload_mass"],
        ["defects", "limits", "running_cost", "power"],
    )


def terminal_cost(
    robot: RobotModel, q: ca.SX, duration: ca.SX, target: ca.SX, w_t: ca.SX, w_pos: ca.SX
) -> ca.SX:
    """A task's terminal cost (10), w_t T + w_pos |p* - FK(q)|^2, at its last node's q."""
    error = target - payload_position_expression(robot, q)
    return w_t * duration + w_pos * ca.sumsqr(error)


def terminal_function(robot: RobotModel) -> ca.Function:
    """`terminal_cost` as a `casadi.Function` of (q, T, target, w_t, w_pos)."""
    q, duration = ca.SX.sym("q", robot.nv), ca.SX.sym("duration")
    target, w_t, w_pos = ca.SX.sym("target", 3), ca.SX.sym("w_t"), ca.SX.sym("w_pos")
    cost = terminal_cost(robot, q, duration, target, w_t, w_pos)
    return ca.Function("terminal_cost", [q, duration, target, w_t, w_pos], [cost])
