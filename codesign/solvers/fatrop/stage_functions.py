"""One stage of the chain (`codesign.solvers.fatrop.layout`) and its exact derivatives.

Each kind of stage (interval, boundary, final) is built once as SX in the scaled variables of
that stage only, with its value, its constraint Jacobian block, its cost gradient and its
Lagrangian Hessian block. The whole NLP maps these over the stages
(`codesign.solvers.fatrop.stage_nlp`), so building it costs the same for 5 tasks as for 50, and
the functions are small enough to compile to C (`codesign.solvers.native`).

Rows of a stage are r = [-F(x, u) / s_next; path]: the gap row x_{k+1} - F adds the identity on
x_{k+1}, which is constant and assembled outside.

Each kind reads its parameter vector by name through its `ParameterLayout`
(`codesign.solvers.fatrop.parameter_layout`, where the blocks are listed), which
`StageFunctions.parameters` carries to the code that packs the numbers.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import casadi as ca

from codesign.model.actuation import ActuatorParameters
from codesign.model.design import ParametricActuation
from codesign.model.robot import RobotModel
from codesign.ocp.transcription import (
    Transcription,
    drive_torques,
    position_bound_rows,
    power_terms,
    terminal_cost,
)
from codesign.solvers.fatrop.parameter_layout import (
    Blocks,
    ParameterLayout,
    boundary_layout,
    final_layout,
    interval_layout,
)


@dataclass(frozen=True, slots=True)
class StageFunctions:
    """One kind of stage: `value` (x, u, par) -> (rows, cost) and its derivatives."""

    value: ca.Function
    jacobian: ca.Function
    """(x, u, par) -> d rows / d [x; u], its structural nonzeros only."""
    gradient: ca.Function
    """(x, u, par) -> d cost / d [x; u], dense."""
    hessian: ca.Function
    """(x, u, par, sigma, lam) -> (gradient, Hessian) of sigma cost + lam' rows in [x; u]; the
    gradient dense, the Hessian (both triangles) its structural nonzeros only."""
    rows: int
    parameters: ParameterLayout
    """The blocks of `par`, by name."""


def _co_design_state(nv: int) -> int:
    """The co-design's state size: q, v, T and the design gamma."""
    return 4 * nv + 1


def stage_of(
    name: str,
    x: ca.SX,
    u: ca.SX,
    par: ca.SX,
    rows: ca.SX,
    cost: ca.SX,
    parameters: ParameterLayout,
) -> StageFunctions:
    xu = ca.vertcat(x, u)
    sigma, lam = ca.SX.sym("sigma"), ca.SX.sym("lam", rows.numel())
    lagrangian = sigma * cost + ca.dot(lam, rows)
    hessian, gradient = ca.hessian(lagrangian, xu)
    # The blocks keep their structural zeros out: 41 % of an arm3 interval stage's Jacobian
    # block and 80 % of its Hessian block are nonzeros (7 of 182 and 9 of 196 at a boundary).
    # fatrop's interface projects them into its dense blocks, filling the zeros in, so fatrop
    # sees the same numbers; what shrinks is what the NLP functions copy on every evaluation.
    return StageFunctions(
        value=ca.Function(f"{name}_value", [x, u, par], [rows, cost]),
        jacobian=ca.Function(f"{name}_jac", [x, u, par], [ca.jacobian(rows, xu)]),
        gradient=ca.Function(f"{name}_grad", [x, u, par], [ca.densify(ca.gradient(cost, xu))]),
        hessian=ca.Function(
            f"{name}_hess", [x, u, par, sigma, lam], [ca.densify(gradient), hessian]
        ),
        rows=rows.numel(),
        parameters=parameters,
    )


def _stage_terminal_cost(robot: RobotModel, q: ca.SX, duration: ca.SX, par: dict) -> ca.SX:
    """The task's weight times its terminal cost, from the stage's `TERMINAL_BLOCKS`."""
    cost = terminal_cost(robot, q, duration, par["target"], par["w_t"], par["w_pos"])
    return par["weight"] * cost


@dataclass(frozen=True, slots=True)
class EulerSteps:
    """What `euler_steps` gives: the end node, the rows and the cost of the intervals."""

    q: ca.SX
    v: ca.SX
    limits: list[ca.SX]
    """LIMIT_ROWS_PER_JOINT nv limit rows per interval."""
    node_bounds: list[ca.SX]
    """Per inner node: the limited joints' normalised positions, then the speed rows."""
    energy: ca.SX
    torques: list[ca.SX]
    """Motor torques per interval, shape (nv,) each."""


def euler_steps(
    robot: RobotModel,
    transcription: Transcription,
    actuators: Sequence[ActuatorParameters],
    start: tuple[ca.SX, ca.SX],
    accelerations: ca.SX,
    dt: ca.SX,
    payload: ca.SX,
    *,
    gear_loss: bool,
    speed_rows: Callable[[ca.SX], ca.SX] | None = None,
) -> EulerSteps:
    """len(accelerations) / nv semi-implicit Euler intervals from the node (q, v) = `start`.

    Per interval: the motor torques by inverse dynamics, the limit rows at v_{k+1} and the
    smoothed electrical energy; per inner node (not a variable, so its bounds are rows): q of
    the joints with limits and `speed_rows(v)` (default v / v_max), normalised to [-1, 1].
    """
    n = robot.nv
    steps = accelerations.numel() // n
    speed_rows = speed_rows or (lambda speed: speed / ca.DM(robot.v_max))
    q, v = start
    ratios = ca.vertcat(*[act.gear_ratio for act in actuators])
    limits, node_bounds, torques, energy = [], [], [], 0.0
    for step in range(steps):
        a = accelerations[step * n : (step + 1) * n]
        v_next = v + dt * a
        q_next = q + dt * v_next
        tau = drive_torques(robot, transcription, q, v, a, actuators, payload, gear_loss=gear_loss)
        tau = tau / ratios
        rows, running, _ = power_terms(transcription, actuators, v_next, tau, dt)
        limits.append(rows)
        torques.append(tau)
        energy += running
        if step < steps - 1:
            node_bounds.extend([position_bound_rows(robot, q_next), speed_rows(v_next)])
        q, v = q_next, v_next
    return EulerSteps(q, v, limits, node_bounds, energy, torques)


@dataclass(frozen=True, slots=True)
class IntervalSymbols:
    """The symbols of an interval stage and the views of its parameters every such stage has."""

    x: ca.SX
    u: ca.SX
    par: ca.SX
    layout: ParameterLayout
    blocks: dict[str, ca.SX]
    """`par` by block name (`interval_layout`), the extra blocks included."""
    state: ca.SX
    """x unscaled."""
    accelerations: ca.SX
    """u unscaled."""


def interval_symbols(nv: int, nx: int, steps: int, extra: Blocks = ()) -> IntervalSymbols:
    """x (nx), u (steps nv) and par laid out by `interval_layout` with the `extra` blocks."""
    layout = interval_layout(nv, nx, steps, extra)
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", steps * nv)
    par = ca.SX.sym("par", layout.size)
    blocks = layout.views(par)
    return IntervalSymbols(x, u, par, layout, blocks, x * blocks["s_x"], u * blocks["s_u"])


def interval_stage(
    robot: RobotModel,
    actuation: ParametricActuation,
    transcription: Transcription,
    steps: int,
) -> StageFunctions:
    """`steps` semi-implicit Euler intervals (`euler_steps`) from one stage's node to the next
    one's, the actuators those of the design gamma in the state."""
    n = robot.nv
    sym = interval_symbols(n, _co_design_state(n), steps)
    par, state = sym.blocks, sym.state
    q, v, duration, gamma = state[:n], state[n : 2 * n], state[2 * n], state[2 * n + 1 :]
    actuators = actuation.actuators(ca.vertsplit(gamma[:n]), ca.vertsplit(gamma[n:]))
    steps_taken = euler_steps(
        robot,
        transcription,
        actuators,
        (q, v),
        sym.accelerations,
        duration * par["step_fraction"],
        par["payload"],
        gear_loss=actuation.has_gear_loss,
    )
    next_state = ca.vertcat(steps_taken.q, steps_taken.v, duration, gamma) / par["s_next"]
    rows = ca.vertcat(-next_state, *steps_taken.limits, *steps_taken.node_bounds)
    energy = par["weight"] * steps_taken.energy
    return stage_of(f"interval{steps}", sym.x, sym.u, sym.par, rows, energy, sym.layout)


def boundary_stage(
    robot: RobotModel, carried: int | None = None, prefix: str = ""
) -> StageFunctions:
    """A task's last node: terminal cost, then the jump to the next task's start.

    The control is the next task's final time, scaled like the next state's T. The carried
    block: None = the design gamma, kept; else that many running sums, reset to 0.
    """
    n = robot.nv
    nx = 2 * n + 1 + (2 * n if carried is None else carried)
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", 1)
    layout = boundary_layout(n, nx)
    par = ca.SX.sym("par", layout.size)
    blocks = layout.views(par)
    s_next = blocks["s_next"]
    state = x * blocks["s_x"]
    kept = state[2 * n + 1 :] / s_next[2 * n + 1 :] if carried is None else ca.SX(carried, 1)
    next_state = ca.vertcat(blocks["start"] / s_next[: 2 * n], u, kept)
    cost = _stage_terminal_cost(robot, state[:n], state[2 * n], blocks)
    return stage_of(f"{prefix}boundary", x, u, par, -next_state, cost, layout)


def final_stage(robot: RobotModel, carried: int | None = None, prefix: str = "") -> StageFunctions:
    """The last task's last node: its terminal cost only (`carried` as for `boundary_stage`)."""
    n = robot.nv
    nx = 2 * n + 1 + (2 * n if carried is None else carried)
    x, u = ca.SX.sym("x", nx), ca.SX.sym("u", 0)
    layout = final_layout(nx)
    par = ca.SX.sym("par", layout.size)
    blocks = layout.views(par)
    state = x * blocks["s_x"]
    cost = _stage_terminal_cost(robot, state[:n], state[2 * n], blocks)
    return stage_of(f"{prefix}final", x, u, par, ca.SX(0, 1), cost, layout)
