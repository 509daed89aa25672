"""One stage of the chain (`codesign.solvers.fatrop.layout`) and its exact derivatives.

Each kind of stage (interval, boundary, final) is built once as SX in the scaled variables of
that stage only, with its value, its constraint Jacobian block, its cost gradient and its
Lagrangian Hessian block. The whole NLP maps these over the stages
(`codesign.solvers.fatrop.stage_nlp`), so building it costs the same for 5 tasks as for 50, and
the functions are small enough to compile to C (`codesign.solvers.native`).

Rows of a stage are r = [-F(x, u) / s_next; path]: the gap row x_{k+1} - F adds the identity on
x_{k+1}, which is constant and assembled outside.

Parameter vectors, per stage:
- interval (s intervals): s_x (nx), s_u (s nv), s_next (nx), task weight, payload mass,
  1/(N_p - 1);
- boundary: s_x (nx), s_next (nx), next task's q_0 and v_0 (2 nv), target (3), weight, w_t, w_pos;
- final: s_x (nx), target (3), weight, w_t, w_pos.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from codesign.model.design import ParametricActuation
from codesign.model.dynamics import payload_position_expression
from codesign.model.robot import RobotModel
from codesign.ocp.transcription import (
    Transcription,
    drive_torques,
    position_bound_rows,
    power_terms,
)


@dataclass(frozen=True, slots=True)
class StageFunctions:
    """One kind of stage: `value` (x, u, par) -> (rows, cost) and its derivatives."""

    value: ca.Function
    jacobian: ca.Function
    """(x, u, par) -> d rows / d [x; u], dense."""
    gradient: ca.Function
    """(x, u, par) -> d cost / d [x; u]."""
    hessian: ca.Function
    """(x, u, par, sigma, lam) -> (gradient, Hessian) of sigma cost + lam' rows in [x; u]."""
    rows: int
    parameters: int


def interval_parameters(nv: int, steps: int) -> int:
    """Length of the parameter vector of an interval stage of `steps` intervals."""
    return 2 * (4 * nv + 1) + steps * nv + 3


def boundary_parameters(nv: int) -> int:
    """Length of a boundary stage's parameter vector."""
    return 2 * (4 * nv + 1) + 2 * nv + 6


def final_parameters(nv: int) -> int:
    """Length of the final stage's parameter vector."""
    return 4 * nv + 1 + 6


def _stage(name: str, x: ca.SX, u: ca.SX, par: ca.SX, rows: ca.SX, cost: ca.SX) -> StageFunctions:
    xu = ca.vertcat(x, u)
    sigma, lam = ca.SX.sym("sigma"), ca.SX.sym("lam", rows.numel())
    lagrangian = sigma * cost + ca.dot(lam, rows)
    hessian, gradient = ca.hessian(lagrangian, xu)
    return StageFunctions(
        value=ca.Function(f"{name}_value", [x, u, par], [rows, cost]),
        jacobian=ca.Function(f"{name}_jac", [x, u, par], [ca.densify(ca.jacobian(rows, xu))]),
        gradient=ca.Function(f"{name}_grad", [x, u, par], [ca.densify(ca.gradient(cost, xu))]),
        hessian=ca.Function(
            f"{name}_hess",
            [x, u, par, sigma, lam],
            [ca.densify(gradient), ca.densify(hessian)],
        ),
        rows=rows.numel(),
        parameters=par.numel(),
    )


def _terminal_cost(robot: RobotModel, q: ca.SX, duration: ca.SX, par_tail: ca.SX) -> ca.SX:
    """weight (w_t T + w_pos |p* - FK(q)|^2) from the tail [target (3), weight, w_t, w_pos]."""
    target, weight, w_t, w_pos = par_tail[:3], par_tail[3], par_tail[4], par_tail[5]
    error = target - payload_position_expression(robot, q)
    return weight * (w_t * duration + w_pos * ca.sumsqr(error))


def interval_stage(
    robot: RobotModel,
    actuation: ParametricActuation,
    transcription: Transcription,
    steps: int,
) -> StageFunctions:
    """`steps` semi-implicit Euler intervals from one stage's node to the next one's.

    Per interval: the motor torques by inverse dynamics, the limit rows at v_{k+1} and the
    smoothed electrical energy; per inner node (not a variable, so its bounds are rows): q of
    the joints with limits and v, normalised to [-1, 1] by the limits.
    """
    n = robot.nv
    nx, nu = 4 * n + 1, steps * n
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", nu)
    par = ca.SX.sym("par", interval_parameters(n, steps))
    s_x, s_u, s_next = par[:nx], par[nx : nx + nu], par[nx + nu : 2 * nx + nu]
    weight, payload, step_fraction = par[2 * nx + nu], par[2 * nx + nu + 1], par[2 * nx + nu + 2]
    state, accelerations = x * s_x, u * s_u
    q, v, duration, gamma = state[:n], state[n : 2 * n], state[2 * n], state[2 * n + 1 :]
    dt = duration * step_fraction
    actuators = actuation.actuators(ca.vertsplit(gamma[:n]), ca.vertsplit(gamma[n:]))
    ratios = ca.vertcat(*[act.gear_ratio for act in actuators])
    limits, node_bounds, energy = [], [], 0.0
    for step in range(steps):
        a = accelerations[step * n : (step + 1) * n]
        v_next = v + dt * a
        q_next = q + dt * v_next
        tau = drive_torques(
            robot, transcription, q, v, a, actuators, payload, gear_loss=actuation.has_gear_loss
        )
        tau = tau / ratios
        rows, running, _ = power_terms(transcription, actuators, v_next, tau, dt)
        limits.append(rows)
        energy += running
        if step < steps - 1:
            node_bounds.extend([position_bound_rows(robot, q_next), v_next / ca.DM(robot.v_max)])
        q, v = q_next, v_next
    next_state = ca.vertcat(q, v, duration, gamma) / s_next
    rows = ca.vertcat(-next_state, *limits, *node_bounds)
    return _stage(f"interval{steps}", x, u, par, rows, weight * energy)


def boundary_stage(robot: RobotModel) -> StageFunctions:
    """A task's last node: terminal cost, then the jump to the next task's start.

    The control is the next task's final time, scaled like the next state's T.
    """
    n = robot.nv
    nx = 4 * n + 1
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", 1)
    par = ca.SX.sym("par", boundary_parameters(n))
    s_x, s_next = par[:nx], par[nx : 2 * nx]
    start, tail = par[2 * nx : 2 * nx + 2 * n], par[2 * nx + 2 * n :]
    state = x * s_x
    gamma = state[2 * n + 1 :]
    next_state = ca.vertcat(start / s_next[: 2 * n], u, gamma / s_next[2 * n + 1 :])
    cost = _terminal_cost(robot, state[:n], state[2 * n], tail)
    return _stage("boundary", x, u, par, -next_state, cost)


def final_stage(robot: RobotModel) -> StageFunctions:
    """The last task's last node: its terminal cost only."""
    n = robot.nv
    nx = 4 * n + 1
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", 0)
    par = ca.SX.sym("par", final_parameters(n))
    state = x * par[:nx]
    cost = _terminal_cost(robot, state[:n], state[2 * n], par[nx:])
    return _stage("final", x, u, par, ca.SX(0, 1), cost)
