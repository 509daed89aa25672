"""Public arms from example-robot-data, each loaded through a session TOML as a user writes it.

Fast: every arm loads with its grippers locked, and the symbolic RNEA matches `pin.rnea`.
Slow (`pytest -m slow`): a 2-task co-design per arm on fatrop and on IPOPT; the table of the
same runs comes from `bench/bench_robot_matrix.py`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from codesign.model.dynamics import inverse_dynamics_function
from codesign.solvers.solve import solve_problem
from sessions import load_session
from sessions.runs.inputs import load_session_robot, problem_inputs
from tests.robot_matrix import MATRIX, MatrixRobot, example_robot_data_dir, write_matrix_session

RNEA_TOLERANCE = 1e-9
"""N·m: the hand-written RNEA and Pinocchio's agree to rounding."""
ROBOTS_DIR = example_robot_data_dir()
needs_robots = pytest.mark.skipif(ROBOTS_DIR is None, reason="example-robot-data not installed")


def _robots_dir() -> Path:
    assert ROBOTS_DIR is not None
    return ROBOTS_DIR


def test_matrix_has_six_arms_and_a_continuous_joint() -> None:
    assert len(MATRIX) >= 6
    assert any(robot.continuous for robot in MATRIX)


@needs_robots
@pytest.mark.parametrize("matrix_robot", MATRIX, ids=lambda robot: robot.name)
def test_arm_loads_through_its_session_with_grippers_locked(
    matrix_robot: MatrixRobot, tmp_path: Path
) -> None:
    spec = load_session(write_matrix_session(matrix_robot, tmp_path, robots_dir=_robots_dir()))
    robot = load_session_robot(spec)
    assert robot.nv == matrix_robot.dof
    assert set(robot.locked_joints) == set(matrix_robot.locked)
    assert robot.payload_anchor.name == matrix_robot.payload_frame
    urdf_text = (_robots_dir() / matrix_robot.urdf).read_text(encoding="utf-8")
    assert ('type="continuous"' in urdf_text) == matrix_robot.continuous
    if matrix_robot.continuous:
        assert np.any(np.isinf(robot.q_max)), "a continuous joint has no position limit"


@needs_robots
@pytest.mark.parametrize("matrix_robot", MATRIX, ids=lambda robot: robot.name)
def test_symbolic_rnea_matches_pinocchio_on_arm(matrix_robot: MatrixRobot, tmp_path: Path) -> None:
    spec = load_session(write_matrix_session(matrix_robot, tmp_path, robots_dir=_robots_dir()))
    robot = load_session_robot(spec)
    torque = inverse_dynamics_function(robot)
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(10):
        q = rng.uniform(-np.pi, np.pi, robot.nv)
        v, a = rng.uniform(-4.0, 4.0, robot.nv), rng.uniform(-20.0, 20.0, robot.nv)
        masses = rng.uniform(0.05, 1.5, robot.nv)
        model = robot.model_with_masses(masses, spec.robot.payload_mass)
        expected = pin.rnea(model, model.createData(), q, v, a)
        got = np.asarray(torque(q, v, a, masses, spec.robot.payload_mass)).ravel()
        worst = max(worst, float(np.max(np.abs(got - expected))))
    assert worst < RNEA_TOLERANCE, f"{matrix_robot.name}: max |tau - pin.rnea| = {worst:.3e} N·m"


def _slow_selected(config: pytest.Config) -> bool:
    """Whether the run asked for slow tests (`-m slow`), not just left them unexcluded."""
    expression = str(config.getoption("markexpr", ""))
    return "slow" in expression and "not slow" not in expression


@needs_robots
@pytest.mark.slow
@pytest.mark.parametrize("solver", ["fatrop", "ipopt"])
@pytest.mark.parametrize("matrix_robot", MATRIX, ids=lambda robot: robot.name)
def test_two_task_codesign_on_arm(
    matrix_robot: MatrixRobot, solver: str, tmp_path: Path, request: pytest.FixtureRequest
) -> None:
    """Minutes per arm: runs only when asked for with `-m slow`."""
    if not _slow_selected(request.config):
        pytest.skip("co-design on every arm: run with -m slow")
    spec = load_session(
        write_matrix_session(matrix_robot, tmp_path, robots_dir=_robots_dir(), solver=solver)
    )
    inputs = problem_inputs(spec)
    result = solve_problem(inputs.problem)
    assert result.converged, f"{matrix_robot.name} on {solver}: {result.status.value}"
    assert result.design is not None and np.all(np.isfinite(result.design.motor_mass))
