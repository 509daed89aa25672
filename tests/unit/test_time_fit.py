"""The estimate's joint-count constants (`codesign.ocp.size`) are the fit of the measured runs
(`codesign.ocp.time_fit.CALIBRATION_RUNS`), and the fit's form reproduces those runs."""

from __future__ import annotations

import pytest

from codesign.ocp.size import (
    FIXED_NV_EXPONENT,
    ITERATION_NV_EXPONENT,
    RICCATI_SHARE,
    ProblemSize,
    estimate_size,
    joint_time_factor,
)
from codesign.ocp.time_fit import CALIBRATION_RUNS, fit_joint_constants, set_up_and_stage_time


def test_the_constants_are_the_fit_of_the_calibration_runs() -> None:
    fit = fit_joint_constants(CALIBRATION_RUNS)
    assert RICCATI_SHARE == pytest.approx(fit.riccati_share, abs=0.01)
    assert ITERATION_NV_EXPONENT == pytest.approx(fit.iteration_exponent, abs=0.01)
    assert FIXED_NV_EXPONENT == pytest.approx(fit.fixed_exponent, abs=0.01)
    # arm6's variable time is its stage-iteration cost times its iterations, both measured
    measured = fit.stage_iteration_ratio * fit.iteration_ratio
    assert joint_time_factor(6) == pytest.approx(measured, rel=0.02)


@pytest.mark.parametrize("joints", [3, 6])
def test_set_up_plus_stage_iterations_reproduce_each_run(joints: int) -> None:
    runs = [run for run in CALIBRATION_RUNS if run.joints == joints]
    fixed, per_stage = set_up_and_stage_time(runs)
    for run in runs:
        model = fixed + run.iterations * run.tasks * run.points * per_stage
        assert model == pytest.approx(run.solve_s, rel=0.35), run


def test_more_joints_take_longer_and_arm3_is_the_reference() -> None:
    assert joint_time_factor(3) == 1.0
    factors = [joint_time_factor(joints) for joints in range(1, 9)]
    assert factors == sorted(factors)
    size = ProblemSize(tasks=5, points=20, joints=3)
    times = [estimate_size(ProblemSize(5, 20, joints)).wall_time for joints in (3, 6, 7)]
    assert times == sorted(times) and times[0] == estimate_size(size).wall_time
    # a 6-joint arm at 5 x 20 now estimates 13 s (was 6 s, where a UR3 took 109 s in the
    # issue, compile and build included): within 15 % of arm6's measured 14.8 s solve
    assert times[1] == pytest.approx(14.8, rel=0.15)
