"""The fit behind `codesign.ocp.size`'s joint-count constants, and the runs it was made on.

A co-design's solve takes F + iterations x N_t x N_p x t, with F its set-up before the first
iteration and t the time of one stage in one iteration. Fitted per robot by relative least
squares on whole batch runs (`bench/bench_estimate_dof.py`), arm6 against arm3 gives:

- `RICCATI_SHARE`: t6 / t3 = (1 - w) + w ((5 * 6 + 1) / (5 * 3 + 1))^3, the share w of arm3's
  stage-iteration that grows with the cube of the stage width;
- `ITERATION_NV_EXPONENT`: the median ratio of iterations at the same N_t x N_p is 2^beta;
- `FIXED_NV_EXPONENT`: arm6's F against the arm3 fit's fixed term is 2^phi.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from codesign.ocp.size import REFERENCE_JOINTS, WALL_TIME_FIT, stage_width


@dataclass(frozen=True, slots=True)
class Run:
    """One measured co-design solve (monolithic fatrop, saved solver already loaded)."""

    joints: int
    tasks: int
    points: int
    iterations: int
    solve_s: float
    """From the "solving" progress line to the stage's end, s."""


CALIBRATION_RUNS = (
    Run(3, 5, 12, 41, 0.388),
    Run(3, 5, 20, 49, 0.564),
    Run(3, 10, 20, 94, 1.956),
    Run(3, 20, 20, 132, 5.592),
    Run(6, 2, 12, 123, 8.416),
    Run(6, 5, 12, 317, 12.122),
    Run(6, 5, 20, 502, 14.809),
    Run(6, 10, 20, 578, 47.612),
)
"""The bundled arm3_paper and arm6_paper sessions on the monolithic chain, co-design only, one
worker (when, where and with which command: docs/decisions.md, "The problem-size estimate")."""


@dataclass(frozen=True, slots=True)
class JointFit:
    riccati_share: float
    iteration_exponent: float
    fixed_exponent: float
    stage_iteration_ratio: float
    """t6 / t3, measured."""
    iteration_ratio: float
    """Median iterations of arm6 / arm3 at the same N_t x N_p."""


def set_up_and_stage_time(runs: Sequence[Run]) -> tuple[float, float]:
    """(F s, t s) of solve_s = F + iterations x N_t x N_p x t, relative least squares."""
    work = np.array([r.iterations * r.tasks * r.points for r in runs], dtype=float)
    solve = np.array([r.solve_s for r in runs])
    matrix = np.column_stack([np.ones_like(work), work]) / solve[:, None]
    (fixed, per_stage), *_ = np.linalg.lstsq(matrix, np.ones_like(solve), rcond=None)
    return float(fixed), float(per_stage)


def fit_joint_constants(runs: Sequence[Run], joints: int = 6) -> JointFit:
    """The three constants from `runs` of arm3 and of a robot with `joints` joints."""
    base = [r for r in runs if r.joints == REFERENCE_JOINTS]
    other = [r for r in runs if r.joints == joints]
    _, t_base = set_up_and_stage_time(base)
    fixed, t_other = set_up_and_stage_time(other)
    ratio = t_other / t_base
    cube = (stage_width(joints) / stage_width(REFERENCE_JOINTS)) ** 3
    share = min(max((ratio - 1.0) / (cube - 1.0), 0.0), 1.0)
    at = {(r.tasks, r.points): r.iterations for r in base}
    iterations = statistics.median(
        r.iterations / at[(r.tasks, r.points)] for r in other if (r.tasks, r.points) in at
    )
    scale = math.log(joints / REFERENCE_JOINTS)
    fixed_exponent = math.log(fixed / WALL_TIME_FIT["fatrop"][0]) / scale
    return JointFit(share, math.log(iterations) / scale, fixed_exponent, ratio, iterations)
