"""The hand-written symbolic RNEA against Pinocchio's own `pin.rnea`."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from codesign.model.dynamics import inverse_dynamics_function
from tests.helpers import load_test_robot

ROBOTS = ["arm3", "arm6", "ur5", "panda", "z1"]
TOLERANCE = 1e-9


def _random_state(nv: int, rng: np.random.Generator) -> tuple[np.ndarray, ...]:
    return (
        rng.uniform(-np.pi, np.pi, nv),
        rng.uniform(-4.0, 4.0, nv),
        rng.uniform(-20.0, 20.0, nv),
        rng.uniform(0.05, 1.5, nv),
    )


@pytest.mark.parametrize("name", ROBOTS)
def test_symbolic_rnea_matches_pinocchio(name: str) -> None:
    robot = load_test_robot(name)
    torque = inverse_dynamics_function(robot)
    rng = np.random.default_rng(20261213)
    worst = 0.0
    for _ in range(25):
        q, v, a, masses = _random_state(robot.nv, rng)
        model = robot.model_with_masses(masses, 0.25)
        expected = pin.rnea(model, model.createData(), q, v, a)
        got = np.asarray(torque(q, v, a, masses, 0.25)).ravel()
        worst = max(worst, float(np.max(np.abs(got - expected))))
    assert worst < TOLERANCE, f"{name}: max |tau - pin.rnea| = {worst:.3e} N·m"


@pytest.mark.parametrize("name", ["arm3", "ur5"])
@pytest.mark.parametrize("term", ["gravity", "coriolis", "inertia"])
def test_each_dynamics_term_matches(name: str, term: str) -> None:
    """Gravity (v = a = 0), Coriolis (g = 0, a = 0) and inertia (g = 0, v = 0) on their own."""
    robot = load_test_robot(name)
    torque = inverse_dynamics_function(robot)
    rng = np.random.default_rng(7)
    q, v, a, masses = _random_state(robot.nv, rng)
    v = v if term == "coriolis" else np.zeros(robot.nv)
    a = a if term == "inertia" else np.zeros(robot.nv)
    model = robot.model_with_masses(masses, 0.25)
    if term != "gravity":
        model.gravity = pin.Motion.Zero()
        robot = _without_gravity(robot)
        torque = inverse_dynamics_function(robot)
    expected = pin.rnea(model, model.createData(), q, v, a)
    got = np.asarray(torque(q, v, a, masses, 0.25)).ravel()
    assert np.max(np.abs(expected)) > 1e-3, "the term under test must be exercised"
    assert np.max(np.abs(got - expected)) < TOLERANCE


def test_motor_masses_change_gravity_torque(arm3) -> None:
    """Point masses enter the dynamics: heavier elbow motor, larger shoulder gravity torque."""
    torque = inverse_dynamics_function(arm3)
    q = np.array([0.0, 0.8, 0.3])
    light = np.asarray(torque(q, np.zeros(3), np.zeros(3), [0.1, 0.1, 0.1], 0.25)).ravel()
    heavy = np.asarray(torque(q, np.zeros(3), np.zeros(3), [0.1, 0.1, 0.9], 0.25)).ravel()
    # 0.8 kg more at the elbow, 0.30 m from the shoulder: 0.8 * 9.81 * 0.30 * sin(0.8)
    expected_change = 0.8 * 9.81 * 0.30 * np.sin(0.8)
    assert abs(abs(heavy[1] - light[1]) - expected_change) < 1e-9


def _without_gravity(robot):
    from dataclasses import replace

    model = robot.model.copy()
    model.gravity = pin.Motion.Zero()
    return replace(robot, model=model)
