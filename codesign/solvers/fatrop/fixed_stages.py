"""The stages of a fixed-design chain: the co-design's stages with the actuators as parameters.

With the actuators fixed (Table I case 2, component selection, the finer-grid check) the state
has no design: x = (q, v, T, r), where r are a rated solve's RMS running sums (nv, none when
unrated). The packed actuators (`codesign.ocp.transcription.pack_actuators`) and the drive
ratings enter every interval stage through its parameter vector, so one compiled solver per
shape serves every catalogue design. An interval stage's parameters are the co-design's
followed by `codesign.solvers.fatrop.parameter_layout.actuator_blocks`:

- actuators: the packed actuators (ACTUATOR_FIELDS per joint);
- torque_factor c per joint: the first limit row is c tau_m within [-1, 1], with
  c = max(1 / (3 tau_nom), n / peak output torque), so |tau_m| <= 3 tau_nom and, rated,
  |n tau_m| <= the gearhead's peak;
- speed_factor per joint: an inner node's speed row is that times v within [-1, 1], with
  max(1 / v_max, n / max motor speed);
- rms_weight (n / tau_cont)^2 per joint: r grows by it times tau_m^2 / (N_p - 1) per interval,
  so r at a task's last node is `NlpBuilder._rms_rows`' mean, bounded by 1 there (unused when
  unrated).

The boundary stage resets r to 0 for the next task.
"""

from __future__ import annotations

import casadi as ca

from codesign.model.robot import RobotModel
from codesign.ocp.transcription import LIMIT_ROWS_PER_JOINT, Transcription, unpack_actuators
from codesign.solvers.fatrop.parameter_layout import actuator_blocks
from codesign.solvers.fatrop.stage_functions import (
    StageFunctions,
    boundary_stage,
    euler_steps,
    final_stage,
    interval_symbols,
    stage_of,
)
from codesign.solvers.fatrop.stage_nlp import StageKinds

PREFIX = "fixed_"
"""Name prefix of the fixed-design stage functions."""


def fixed_interval_stage(
    robot: RobotModel, transcription: Transcription, steps: int, *, rated: bool, gear_loss: bool
) -> StageFunctions:
    """`steps` semi-implicit Euler intervals with the actuators and ratings from parameters."""
    n = robot.nv
    sums = n if rated else 0
    sym = interval_symbols(n, 2 * n + 1 + sums, steps, actuator_blocks(n))
    par, state = sym.blocks, sym.state
    torque_factor, speed_factor = par["torque_factor"], par["speed_factor"]
    q, v, duration = state[:n], state[n : 2 * n], state[2 * n]
    steps_taken = euler_steps(
        robot,
        transcription,
        unpack_actuators(par["actuators"], n),
        (q, v),
        sym.accelerations,
        duration * par["step_fraction"],
        par["payload"],
        gear_loss=gear_loss,
        speed_rows=lambda speed: speed * speed_factor,
    )
    limits = []
    for rows, tau in zip(steps_taken.limits, steps_taken.torques, strict=True):
        rows = ca.SX(rows)
        for j in range(n):
            rows[LIMIT_ROWS_PER_JOINT * j] = torque_factor[j] * tau[j]
        limits.append(rows)
    carried = []
    if rated:
        squares = sum(tau * tau for tau in steps_taken.torques)
        carried = [state[2 * n + 1 :] + par["step_fraction"] * par["rms_weight"] * squares]
    next_state = ca.vertcat(steps_taken.q, steps_taken.v, duration, *carried) / par["s_next"]
    rows = ca.vertcat(-next_state, *limits, *steps_taken.node_bounds)
    energy = par["weight"] * steps_taken.energy
    return stage_of(f"{PREFIX}interval{steps}", sym.x, sym.u, sym.par, rows, energy, sym.layout)


def fixed_stage_kinds(
    robot: RobotModel,
    transcription: Transcription,
    lengths: list[int],
    *,
    rated: bool,
    gear_loss: bool,
) -> StageKinds:
    """The stage functions of a fixed-design chain with interval stages of these lengths."""
    sums = robot.nv if rated else 0
    return StageKinds(
        tuple(
            (
                steps,
                fixed_interval_stage(robot, transcription, steps, rated=rated, gear_loss=gear_loss),
            )
            for steps in lengths
        ),
        boundary_stage(robot, sums, PREFIX),
        final_stage(robot, sums, PREFIX),
    )
