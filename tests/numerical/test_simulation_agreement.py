"""Why a task's simulated energy disagrees with its prediction: the optimiser's grid, not the
simulation (the UR5 case of issue 13: 223 J simulated against 77 J predicted at N_p = 12).

The check: fed the exact inverse dynamics of the motion the optimiser's grid describes, the
simulated robot needs no correction at all and uses the same energy as with the optimiser's
torques, so the simulation measures that motion right; the optimiser's torques are off it by an
amount that shrinks with the grid step, and so is the energy gap.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import fit_friction
from catalogues.loading import load_catalogue
from codesign.model.actuation import electrical_power
from codesign.model.design import Design, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import random_tasks
from codesign.ocp.setup import CostWeights
from codesign.ocp.transcription import Transcription
from codesign.simulation.agreement import ENERGY_FLOOR, ENERGY_TOLERANCE, disagreements
from codesign.simulation.closed_loop import SimulationSettings, simulate_result
from codesign.simulation.plant import (
    build_plant,
    integrate,
    reference_inverse_dynamics,
    step_references,
)
from codesign.solvers.solve import ProblemSetup, optimise_trajectories
from tests.helpers import fixed_design_problem

PAYLOAD = 0.25
SETTINGS = SimulationSettings(rate=5000.0)


@pytest.fixture(scope="module")
def actuators():
    catalogue = load_catalogue()
    actuation = ParametricActuation(
        fit_motors(catalogue), fit_friction(catalogue), nominal_gearhead_mass(catalogue)
    )
    return actuation.for_design(Design.uniform(3, 0.8, 15))


def solve(robot: RobotModel, actuators, points: int):
    tasks = random_tasks(robot, 1, seed=3)
    setup = ProblemSetup(payload_mass=PAYLOAD, transcription=Transcription(points=points))
    result = optimise_trajectories(fixed_design_problem(robot, tasks, setup), actuators)
    assert result.converged
    return result, tasks


def energy_with(plant, reference, start, dt) -> tuple[float, float]:
    """(simulated energy J, controller correction RMS / feed-forward RMS)."""
    _, v, _, applied = integrate(plant, reference, start, dt)
    ratio = plant.drive.gear_ratio
    power = np.asarray(electrical_power(plant.drive, v[:-1] * ratio, applied), dtype=float)
    share = np.sqrt(np.mean((applied - reference.tau_ff) ** 2)) / np.sqrt(
        np.mean(reference.tau_ff**2)
    )
    return float(dt * np.sum(np.maximum(power, 0.0))), float(share)


def test_exact_feed_forward_needs_no_correction_and_gives_the_same_energy(
    arm3: RobotModel, actuators
) -> None:
    result, _ = solve(arm3, actuators, points=6)
    trajectory = result.tasks[0]
    plant = build_plant(arm3, result.actuators, PAYLOAD, CostWeights(), SETTINGS, 1.0)
    steps = round(trajectory.duration * SETTINGS.rate)
    dt = trajectory.duration / steps
    reference = step_references(plant, trajectory, steps)
    exact = dataclasses.replace(
        reference, tau_ff=reference_inverse_dynamics(plant, trajectory, reference)
    )
    start = np.concatenate([trajectory.q[0], trajectory.v[0]])
    optimiser_energy, optimiser_share = energy_with(plant, reference, start, dt)
    exact_energy, exact_share = energy_with(plant, exact, start, dt)
    assert exact_share < 0.01, "the exact inverse dynamics leave nothing to correct"
    assert optimiser_share > 10 * exact_share, "the coarse grid's torques need correcting"
    assert exact_energy == pytest.approx(optimiser_energy, rel=0.01)


def test_the_energy_gap_shrinks_with_the_grid_step(arm3: RobotModel, actuators) -> None:
    gaps, shares = [], []
    for points in (6, 24):
        result, tasks = solve(arm3, actuators, points)
        report = simulate_result(
            fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=CostWeights()),
            result,
            settings=SETTINGS,
            workers=1,
        )
        gaps.append(report.tasks[0].energy_rel_error)
        shares.append(report.tasks[0].feedback_share)
        flagged = disagreements(report, points=points)
        task = report.tasks[0]
        out = task.held_energy_rel_error > ENERGY_TOLERANCE
        out = out and abs(task.energy - task.held_energy) > ENERGY_FLOOR
        assert bool(flagged) == out
        if flagged:
            assert flagged[0].simulated_energy == task.energy
            assert flagged[0].predicted_energy == task.predicted_energy
            assert flagged[0].held_energy == task.held_energy
            assert flagged[0].cause in {"coarse_grid", "saturation"}
    assert gaps[1] < gaps[0] and shares[1] < shares[0]


def test_the_check_prices_the_held_torques_over_the_moving_speed(
    arm3: RobotModel, actuators
) -> None:
    """Issue 24: arm6 tasks simulated 24-26 % below their prediction because the transcription
    prices each interval's power at its end speed; the check compares with the held energy.

    At N_p = 6 the prediction is 32 % above the simulation (1.2 J), the held energy within 11 %
    of it: flagged against the prediction, not against the motion the simulation tracks."""
    result, tasks = solve(arm3, actuators, points=6)
    report = simulate_result(
        fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=CostWeights()),
        result,
        settings=SETTINGS,
        workers=1,
    )
    task, trajectory = report.tasks[0], result.tasks[0]
    plant = build_plant(arm3, result.actuators, PAYLOAD, CostWeights(), SETTINGS, 1.0)
    # The held energy is the integral of max(P, 0) with the torque held and the speed linear.
    substeps = 400
    fractions = (np.arange(substeps) + 0.5) / substeps
    speed = trajectory.v[:-1, None] + fractions[:, None] * np.diff(trajectory.v, axis=0)[:, None]
    torque = np.broadcast_to(trajectory.tau_m[:, None], speed.shape)
    power = electrical_power(plant.drive, plant.drive.gear_ratio * speed, torque)
    h = trajectory.duration / trajectory.a.shape[0]
    quadrature = h / substeps * np.sum(np.maximum(np.asarray(power, dtype=float), 0.0))
    assert task.held_energy == pytest.approx(quadrature, rel=1e-4)
    # The end-speed price adds h^2 n tau a / 2 per interval and joint (here 2.6 J over the
    # task); the negative power the energy does not credit takes part of it back (1.5 J left).
    bias = 0.5 * h**2 * np.sum(plant.drive.gear_ratio * trajectory.tau_m * trajectory.a)
    assert 0.0 < task.predicted_energy - task.held_energy < bias
    assert task.energy_rel_error > 1.5 * ENERGY_TOLERANCE
    assert task.held_energy_rel_error < 0.6 * ENERGY_TOLERANCE
    assert report.held_energy_rel_error_max == task.held_energy_rel_error
    assert disagreements(report, points=6) == ()
