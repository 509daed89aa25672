"""The closed-loop simulation check against the optimiser and against physics."""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence

import numpy as np
import pinocchio as pin
import pytest

from catalogues.fits import fit_motors, nominal_gearhead_mass
from catalogues.friction import fit_friction
from catalogues.loading import load_catalogue
from codesign.errors import TaskError
from codesign.model.actuation import PEAK_TORQUE_FACTOR, ActuatorParameters, electrical_power
from codesign.model.design import Design, ParametricActuation
from codesign.model.robot import RobotModel
from codesign.model.tasks import TaskSpec, random_tasks
from codesign.ocp.results import SolveResult, TaskTrajectory
from codesign.ocp.setup import CostWeights
from codesign.ocp.transcription import Transcription
from codesign.simulation.closed_loop import (
    SimulationSettings,
    plant_model,
    simulate_result,
    simulate_results,
    simulate_trajectory,
)
from codesign.simulation.plant import (
    CANCEL_CHECK_STEPS,
    build_plant,
    integrate_tasks,
    step_references,
)
from codesign.solvers.solve import ProblemSetup, evaluate_baseline, optimise_trajectories
from tests.helpers import fixed_design_problem

PAYLOAD = 0.25
WEIGHTS = CostWeights()
OPEN_LOOP = SimulationSettings(position_gain=0.0, velocity_gain=0.0)


@pytest.fixture(scope="module")
def actuators() -> list[ActuatorParameters]:
    catalogue = load_catalogue()
    actuation = ParametricActuation(
        fit_motors(catalogue),
        fit_friction(catalogue, kind="conservative"),
        nominal_gearhead_mass(catalogue),
    )
    return actuation.for_design(Design.uniform(3, 0.8, 15))


@pytest.fixture(scope="module")
def tasks(arm3: RobotModel) -> tuple[TaskSpec, ...]:
    return random_tasks(arm3, 2, seed=1)


@pytest.fixture(scope="module")
def solved(
    arm3: RobotModel, tasks: tuple[TaskSpec, ...], actuators: list[ActuatorParameters]
) -> SolveResult:
    """Two tasks optimised at the paper's N_p = 35 (about 2 s)."""
    setup = ProblemSetup(payload_mass=PAYLOAD, transcription=Transcription(points=35))
    result = optimise_trajectories(fixed_design_problem(arm3, tasks, setup), actuators)
    assert result.converged
    return result


def _right_rectangle_energy(trajectory: TaskTrajectory, actuators: Sequence) -> float:
    """Energy of the nodes with P taken at v_k+1, the speed that moves q_k to q_k+1."""
    dt = trajectory.duration / (trajectory.q.shape[0] - 1)
    power = [
        electrical_power(act, act.gear_ratio * trajectory.v[1:, j], trajectory.tau_m[:, j])
        for j, act in enumerate(actuators)
    ]
    return float(dt * np.sum(np.maximum(np.column_stack(power), 0.0)))


def _coasting_trajectory(q0: np.ndarray, v0: np.ndarray, duration: float) -> TaskTrajectory:
    """Two nodes, no torque: the plant just coasts from (q0, v0)."""
    nv = q0.size
    zeros = np.zeros((1, nv))
    return TaskTrajectory(
        name="coast",
        timepts=np.array([0.0, duration]),
        q=np.vstack([q0, q0]),
        v=np.vstack([v0, v0]),
        a=zeros,
        tau_m=zeros,
        motor_speed=zeros,
        power=zeros,
        duration=duration,
        energy=0.0,
        position_error=0.0,
        cost=0.0,
    )


@pytest.fixture(scope="module")
def lossy_actuators() -> list[ActuatorParameters]:
    """The same design with the `efficiency` friction model (load-dependent gear loss)."""
    catalogue = load_catalogue()
    friction = fit_friction(catalogue, kind="efficiency")
    actuation = ParametricActuation(
        fit_motors(catalogue), friction, nominal_gearhead_mass(catalogue)
    )
    return actuation.for_design(Design.uniform(3, 0.8, 15))


@pytest.mark.parametrize("model", ["conservative", "efficiency"])
def test_open_loop_reproduces_exact_inverse_dynamics(
    arm3: RobotModel,
    tasks: tuple[TaskSpec, ...],
    actuators: list[ActuatorParameters],
    lossy_actuators: list[ActuatorParameters],
    model: str,
) -> None:
    """Feed-forward alone reproduces a fine trajectory whose torques are its inverse dynamics.

    With the gear loss this checks the plant's implicit step against the evaluation's torques
    (`motor_torques_for`, the optimiser's model): a plant without the loss would drift.
    """
    if model == "efficiency":
        actuators = lossy_actuators
        assert all(act.gear_efficiency < 0.95 for act in actuators)
    setup = ProblemSetup(
        payload_mass=PAYLOAD, transcription=Transcription(points=1001, initial_duration=1.0)
    )
    baseline = evaluate_baseline(fixed_design_problem(arm3, tasks, setup), actuators=actuators)
    report = simulate_result(
        fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=WEIGHTS),
        baseline,
        settings=OPEN_LOOP,
        workers=1,
    )
    for sim in report.tasks:
        assert sim.saturation_time == 0.0
        # The reference's ZOH error is first order in its step h = 1 ms: measured 3e-3 rad.
        assert sim.max_tracking_error < 1e-2, sim.max_tracking_error
        # Measured 8e-4 (the same first-order error, seen in the speed); with the gear loss
        # 2.4e-3 and 6.2e-3, halving with twice the points (first order too). A plant that
        # left the loss out was 9-40 % off in energy and 1.4-2.9 rad off in position.
        limit = 2e-3 if model == "conservative" else 1e-2
        assert sim.energy_rel_error < limit, sim.energy_rel_error


def test_closed_loop_energy_on_a_real_solve(
    arm3: RobotModel, tasks: tuple[TaskSpec, ...], solved: SolveResult
) -> None:
    """Closed loop tracks an N_p = 35 solve and uses the energy the optimiser predicted.

    The optimiser prices each interval's power at v_{k+1}, the speed semi-implicit Euler moves
    the joints with, so its energy is the discrete motion's: the simulated energy is within
    1.1 and 1.0 % of it on these two tasks (measured), and within 5 % of the nodes' unsmoothed
    energy at v_{k+1}.
    """
    report = simulate_result(
        fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=WEIGHTS), solved, workers=1
    )
    for sim, trajectory in zip(report.tasks, solved.tasks, strict=True):
        assert sim.max_tracking_error < 5e-3, sim.max_tracking_error
        assert sim.saturation_time == 0.0
        assert sim.energy_rel_error < 0.03, (sim.energy, sim.predicted_energy)
        physical = _right_rectangle_energy(trajectory, solved.actuators)
        assert abs(sim.energy - physical) / physical < 0.05, (sim.energy, physical)
        assert sim.position_error < 1e-3, sim.position_error
    assert report.energy_rel_error_max == max(sim.energy_rel_error for sim in report.tasks)


@pytest.mark.slow
def test_closed_loop_energy_over_twenty_tasks(
    arm3: RobotModel, actuators: list[ActuatorParameters]
) -> None:
    """Over 20 random tasks the simulated energy stays close to the prediction: measured
    median 1.0 %, worst 4.8 % (about 8 s)."""
    tasks = random_tasks(arm3, 20, seed=1)
    setup = ProblemSetup(payload_mass=PAYLOAD, transcription=Transcription(points=35))
    result = optimise_trajectories(fixed_design_problem(arm3, tasks, setup), actuators)
    assert result.converged
    report = simulate_result(
        fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=WEIGHTS), result, workers=1
    )
    assert report.energy_rel_error_median < 0.02, report.energy_rel_error_median
    assert report.energy_rel_error_max < 0.07, report.energy_rel_error_max


def test_coasting_with_friction_loses_energy(
    arm3: RobotModel, actuators: list[ActuatorParameters]
) -> None:
    """Started with speed and left alone, the arm's mechanical energy only falls."""
    q0, v0 = np.array([0.0, 0.3, -0.5]), np.array([3.0, -2.0, 2.5])
    task = TaskSpec(start=q0, target=arm3.payload_position(q0))
    settings = dataclasses.replace(OPEN_LOOP, record_every=20)
    sim = simulate_trajectory(
        arm3,
        _coasting_trajectory(q0, v0, 0.3),
        actuators,
        task,
        payload_mass=PAYLOAD,
        weights=WEIGHTS,
        settings=settings,
    )
    model = plant_model(arm3, actuators, PAYLOAD)
    data = model.createData()
    energy = np.array(
        [
            0.5 * v @ pin.crba(model, data, q) @ v + pin.computePotentialEnergy(model, data, q)
            for q, v in zip(sim.q, sim.v, strict=True)
        ]
    )
    assert np.all(np.diff(energy) < 0.0), np.diff(energy).max()
    assert energy[0] - energy[-1] > 0.01 * abs(energy[0]), energy[[0, -1]]


def test_impossible_feed_forward_is_clipped(
    arm3: RobotModel, tasks: tuple[TaskSpec, ...], solved: SolveResult
) -> None:
    """A huge torque command is held at 3 tau_nom (or inside the voltage envelope)."""
    trajectory = solved.tasks[0]
    huge = dataclasses.replace(trajectory, tau_m=np.full_like(trajectory.tau_m, 1.0e3))
    sim = simulate_trajectory(
        arm3,
        huge,
        solved.actuators,
        tasks[0],
        payload_mass=PAYLOAD,
        weights=WEIGHTS,
        settings=OPEN_LOOP,
    )
    peak = np.array([PEAK_TORQUE_FACTOR * act.nominal_torque for act in solved.actuators])
    stall = np.array([act.stall_torque for act in solved.actuators])
    back_emf = np.array([act.motor_constant**2 for act in solved.actuators]) * sim.motor_speed
    assert np.all(sim.tau_m <= peak * (1.0 + 1e-12))
    # Past the no-load speed the envelope leaves only braking torque, which may exceed the peak.
    assert np.all(np.abs(sim.tau_m + back_emf) <= stall * (1.0 + 1e-12))
    np.testing.assert_allclose(sim.tau_m[0], peak, rtol=1e-12)  # at rest only the peak binds
    assert sim.saturation_time == pytest.approx(trajectory.duration, rel=1e-9)


def test_closed_loop_corrects_a_perturbed_start(
    arm3: RobotModel, tasks: tuple[TaskSpec, ...], solved: SolveResult
) -> None:
    """Started 0.05 rad off the reference, the loops pull the arm back onto it."""
    trajectory = solved.tasks[0]
    start = np.concatenate([trajectory.q[0] + 0.05, trajectory.v[0]])
    runs = {
        label: simulate_trajectory(
            arm3,
            trajectory,
            solved.actuators,
            tasks[0],
            payload_mass=PAYLOAD,
            weights=WEIGHTS,
            settings=settings,
            initial_state=start,
        )
        for label, settings in (("closed", SimulationSettings()), ("open", OPEN_LOOP))
    }
    error = np.max(np.abs(runs["closed"].q - runs["closed"].q_ref), axis=1)
    assert error[0] == pytest.approx(0.05)
    late = runs["closed"].timepts > 0.2
    assert np.max(error[late]) < 0.1 * error[0], np.max(error[late])
    open_error = np.max(np.abs(runs["open"].q - runs["open"].q_ref), axis=1)
    assert np.max(open_error[late]) > 0.05


def test_workers_give_identical_numbers(
    arm3: RobotModel, tasks: tuple[TaskSpec, ...], solved: SolveResult
) -> None:
    """Work units pickle to spawned workers and come back bit for bit the same."""
    runs = [
        simulate_result(
            fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=WEIGHTS),
            solved,
            workers=workers,
        )
        for workers in (1, 2)
    ]
    for one, two in zip(runs[0].tasks, runs[1].tasks, strict=True):
        assert one.energy == two.energy and one.cost == two.cost
        assert one.max_tracking_error == two.max_tracking_error
        np.testing.assert_array_equal(one.q, two.q)
        np.testing.assert_array_equal(one.tau_m, two.tau_m)


@pytest.mark.parametrize("workers", [1, 2])
def test_results_simulated_together_match_each_simulated_alone(
    arm3: RobotModel,
    tasks: tuple[TaskSpec, ...],
    solved: SolveResult,
    lossy_actuators: list[ActuatorParameters],
    workers: int,
) -> None:
    """Several results in one `simulate_results` run (two sharing a plant, one on its own plant)
    give each result's lone `simulate_result` numbers, bit for bit, in their order."""
    lossy = dataclasses.replace(solved, actuators=tuple(lossy_actuators))
    results = [solved, lossy, solved]
    together = simulate_results(
        fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=WEIGHTS),
        results,
        workers=workers,
    )
    for result, report in zip(results, together, strict=True):
        alone = simulate_result(
            fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=WEIGHTS),
            result,
            workers=1,
        )
        assert report is not None and len(report.tasks) == len(tasks)
        assert report.energy_rel_error_max == alone.energy_rel_error_max
        for mine, theirs in zip(report.tasks, alone.tasks, strict=True):
            assert mine.name == theirs.name and mine.energy == theirs.energy
            np.testing.assert_array_equal(mine.q, theirs.q)
            np.testing.assert_array_equal(mine.tau_m, theirs.tau_m)
    assert together[0].tasks[0].energy != together[1].tasks[0].energy  # two plants really


def test_cancelled_results_are_none(
    arm3: RobotModel, tasks: tuple[TaskSpec, ...], solved: SolveResult
) -> None:
    """A cancel drops the results whose units did not run: None, never a partial report."""
    reports = simulate_results(
        fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=WEIGHTS),
        [solved, solved],
        workers=1,
        cancel=lambda: True,
    )
    assert reports == [None, None]


def test_bad_input_is_an_error(
    arm3: RobotModel, tasks: tuple[TaskSpec, ...], solved: SolveResult
) -> None:
    with pytest.raises(TaskError, match="tasks given"):
        simulate_result(
            fixed_design_problem(arm3, tasks[:1], payload_mass=PAYLOAD, weights=WEIGHTS), solved
        )
    with pytest.raises(TaskError, match="rate"):
        simulate_result(
            fixed_design_problem(arm3, tasks, payload_mass=PAYLOAD, weights=WEIGHTS),
            solved,
            settings=SimulationSettings(rate=0.0),
            workers=1,
        )


@pytest.mark.parametrize("model", ["conservative", "efficiency"])
def test_tasks_stepped_together_match_each_stepped_alone(
    arm3: RobotModel,
    actuators: list[ActuatorParameters],
    lossy_actuators: list[ActuatorParameters],
    solved: SolveResult,
    model: str,
) -> None:
    """Tasks of different lengths in one `integrate_tasks` call get exactly their lone runs,
    also with the load-dependent gear loss (its implicit step runs task by task)."""
    drives = lossy_actuators if model == "efficiency" else actuators
    plant = build_plant(arm3, drives, PAYLOAD, WEIGHTS, SimulationSettings(), 1.0)
    assert plant.gear_loss is (model == "efficiency")
    trajectories = [solved.tasks[0], solved.tasks[1], _coasting_trajectory(
        solved.tasks[0].q[0], solved.tasks[0].v[0] + 0.3, 0.05
    )]  # fmt: skip
    references, starts, dts = [], [], []
    for trajectory in trajectories:
        steps = round(trajectory.duration * plant.settings.rate)
        references.append(step_references(plant, trajectory, steps))
        starts.append(np.concatenate([trajectory.q[0], trajectory.v[0]]))
        dts.append(trajectory.duration / steps)
    assert len({reference.tau_ff.shape[0] for reference in references}) == 3
    together = integrate_tasks(plant, references, starts, dts)
    for reference, start, dt, run in zip(references, starts, dts, together, strict=True):
        alone = integrate_tasks(plant, [reference], [start], [dt])[0]
        for mine, theirs in zip(run, alone, strict=True):
            np.testing.assert_array_equal(mine, theirs)
        assert run[0].shape == (reference.tau_ff.shape[0] + 1, arm3.nv)


def test_a_cancel_ends_the_stepping_early_and_a_quiet_one_changes_nothing(
    arm3: RobotModel, actuators: list[ActuatorParameters], solved: SolveResult
) -> None:
    """The simulate stage's units look at the pool's stop every CANCEL_CHECK_STEPS steps."""
    plant = build_plant(arm3, actuators, PAYLOAD, WEIGHTS, SimulationSettings(), 1.0)
    trajectory = solved.tasks[0]
    steps = round(trajectory.duration * plant.settings.rate)
    assert steps > 3 * CANCEL_CHECK_STEPS, "a task too short to check the cancel twice"
    arguments = (
        plant,
        [step_references(plant, trajectory, steps)],
        [np.concatenate([trajectory.q[0], trajectory.v[0]])],
        [trajectory.duration / steps],
    )
    checks: list[int] = []

    def second_check_cancels() -> bool:
        checks.append(1)
        return len(checks) == 2

    assert integrate_tasks(*arguments, cancel=second_check_cancels) is None
    assert len(checks) == 2
    quiet = integrate_tasks(*arguments, cancel=lambda: False)
    plain = integrate_tasks(*arguments)
    assert quiet is not None and plain is not None
    for mine, theirs in zip(quiet[0], plain[0], strict=True):
        np.testing.assert_array_equal(mine, theirs)
