"""Task generation, validation and the trapezoidal initial guess."""

from __future__ import annotations

import numpy as np
import pytest

from codesign.errors import TaskError
from codesign.model.robot import RobotModel, load_robot
from codesign.model.tasks import (
    REACH_TOLERANCE,
    TaskSpec,
    random_tasks,
    trapezoidal_guess,
    validate_tasks,
    workspace_box,
)
from tests.helpers import DATA_DIR


def test_random_tasks_are_reproducible_and_inside_limits(arm3) -> None:
    first, again = random_tasks(arm3, 20, seed=3), random_tasks(arm3, 20, seed=3)
    for a, b in zip(first, again, strict=True):
        np.testing.assert_array_equal(a.start, b.start)
    for task in first:
        assert arm3.within_limits(task.start) and arm3.within_limits(task.end_guess)
        np.testing.assert_allclose(arm3.payload_position(task.end_guess), task.target, atol=1e-12)


def test_cartesian_targets_are_reached_inside_the_workspace_box(arm3) -> None:
    tasks = random_tasks(arm3, 20, seed=3, space="cartesian")
    low, high = workspace_box(arm3)
    for task in tasks:
        assert arm3.within_limits(task.start) and arm3.within_limits(task.end_guess)
        assert np.all(task.target >= low) and np.all(task.target <= high)
        reached = arm3.payload_position(task.end_guess)
        assert np.linalg.norm(reached - task.target) < REACH_TOLERANCE
    again = random_tasks(arm3, 20, seed=3, space="cartesian")
    np.testing.assert_array_equal([t.target for t in tasks], [t.target for t in again])


def _fullest_cell_share(robot: RobotModel, tasks: tuple[TaskSpec, ...]) -> float:
    """Share of the targets in the fullest cell of a 4 x 4 x 4 grid over the workspace box."""
    low, high = workspace_box(robot)
    unit = (np.array([t.target for t in tasks]) - low) / (high - low)
    cells = np.minimum((unit * 4).astype(int), 3) @ np.array([16, 4, 1])
    return float(np.bincount(cells, minlength=64).max() / len(tasks))


def test_cartesian_targets_spread_over_the_workspace_where_joint_space_crowds(arm3) -> None:
    """Uniform over arm3's reachable workspace (about 55 of the 64 cells, some partly) no cell
    holds much more than 1/55 of the targets; joint-space sampling piles 16 % into one."""
    cartesian = random_tasks(arm3, 120, seed=7, space="cartesian")
    joint = random_tasks(arm3, 120, seed=7, space="joint")
    assert _fullest_cell_share(arm3, cartesian) < 0.10
    assert _fullest_cell_share(arm3, joint) > 0.12


def test_a_workspace_without_volume_has_no_cartesian_tasks() -> None:
    pendulum = load_robot(DATA_DIR / "sessions" / "robots" / "pendulum.urdf")
    with pytest.raises(TaskError, match="no reachable target") as raised:
        random_tasks(pendulum, 1, seed=0, space="cartesian")
    assert "space = 'joint'" in raised.value.hint


def test_an_unknown_task_space_is_refused(arm3) -> None:
    with pytest.raises(TaskError, match="unknown task space 'polar'"):
        random_tasks(arm3, 1, seed=0, space="polar")  # type: ignore[arg-type]


def test_trapezoid_starts_and_ends_at_rest_and_obeys_semi_implicit_euler() -> None:
    start, end = np.array([0.0, -0.5, 1.0]), np.array([1.0, 0.5, -1.0])
    guess = trapezoidal_guess(start, end, 0.5, 35)
    np.testing.assert_allclose(guess.q[0], start, atol=1e-12)
    np.testing.assert_allclose(guess.q[-1], end, atol=1e-12)
    np.testing.assert_allclose(guess.v[[0, -1]], 0.0, atol=1e-12)
    dt = 0.5 / 34
    np.testing.assert_allclose(guess.v[1:], guess.v[:-1] + dt * guess.a, atol=1e-12)
    # cruise speed of a trapezoid with 1/3 blends: 1.5 * distance / T
    np.testing.assert_allclose(np.max(np.abs(guess.v), axis=0), 1.5 * np.abs(end - start) / 0.5)


@pytest.mark.parametrize(("fraction", "peak"), [(0.25, 4 / 3), (0.4, 5 / 3), (0.5, 2.0)])
def test_trapezoid_acceleration_share(fraction: float, peak: float) -> None:
    """Cruise speed d / (T (1 - f)) for an acceleration share f; 0.5 is a triangle."""
    start, end = np.zeros(2), np.array([1.0, -2.0])
    guess = trapezoidal_guess(start, end, 1.0, 201, blend_fraction=fraction)
    np.testing.assert_allclose(guess.q[-1], end, atol=1e-12)
    speeds = np.max(np.abs(guess.v), axis=0)
    np.testing.assert_allclose(speeds, peak * np.abs(end), rtol=1e-2)


def test_inverse_kinematics_reaches_an_explicit_target(arm3) -> None:
    q_goal = np.array([0.4, 0.6, -0.9])
    task = TaskSpec(start=np.zeros(3), target=arm3.payload_position(q_goal), name="explicit")
    (checked,) = validate_tasks(arm3, [task])
    np.testing.assert_allclose(arm3.payload_position(checked.end_guess), task.target, atol=1e-4)


@pytest.mark.parametrize(
    ("task", "message"),
    [
        (
            TaskSpec(start=np.array([0.0, 3.0, 0.0]), target=np.array([0.1, 0.0, 0.5])),
            "outside the joint limits of shoulder_pitch",
        ),
        (TaskSpec(start=np.zeros(3), target=np.array([2.0, 0.0, 0.0])), "out of reach"),
        (
            TaskSpec(start=np.zeros(3), target=np.array([0.1, 0.0, 0.5]), weight=float("nan")),
            "weight must be finite",
        ),
        (
            TaskSpec(start=np.zeros(3), target=np.array([0.1, 0.0, 0.5]), weight=-1.0),
            "weight must be finite",
        ),
        (TaskSpec(start=np.zeros(2), target=np.array([0.1, 0.0, 0.5])), "start must be 3"),
    ],
)
def test_bad_tasks_are_rejected_with_a_clear_message(arm3, task, message) -> None:
    with pytest.raises(TaskError, match=message) as error:
        validate_tasks(arm3, [task])
    assert "\n" not in str(error.value)
