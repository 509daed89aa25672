"""Where the simulated energy of a co-designed motion parts from the optimiser's prediction.

Run as a whole process::

    python bench/bench_simulation_gap.py --session arm6_paper --tasks 4 --points 35

Co-designs the session (cut to `--tasks` and `--points`), simulates every task at 10 kHz and
prices each task's energy five ways, each one step from the optimiser towards the simulation
(then three of them split into copper, mechanical and discarded negative power):

- ``predicted``: the optimiser's (each interval's torque tau_k priced at the interval's end
  speed v_k+1, the semi-implicit Euler step of the transcription);
- ``zoh``: the same torques held over each interval while the speed moves linearly from v_k to
  v_k+1, as the references do (what the simulation measures if the plant tracked exactly with
  the feed-forward alone): the grid's pricing of power; `TaskSimulation.held_energy` is its
  exact value and what the simulation check compares with (`codesign.simulation.held_energy`);
- ``inverse dynamics``: the exact inverse dynamics of the references at every 10 kHz step
  (`plant.reference_inverse_dynamics`): the motion's continuous-time energy;
- ``feed-forward``: the optimiser's torques along the simulated speeds (the controller's
  correction left out);
- ``simulated``: the closed loop's applied torques along the simulated speeds.

``--cache FILE`` keeps the co-design (pickle) so a second look costs only the simulation.
"""

from __future__ import annotations

import argparse
import os
import pickle
import time
from pathlib import Path

import numpy as np

from codesign.model.actuation import electrical_power
from codesign.ocp.results import SolveResult, TaskTrajectory
from codesign.simulation.closed_loop import simulate_result
from codesign.simulation.plant import (
    Plant,
    build_plant,
    integrate,
    reference_inverse_dynamics,
    step_references,
)
from codesign.solvers.solve import solve_problem
from sessions.runs.inputs import ProblemInputs, problem_inputs
from sessions.spec import with_overrides
from sessions.toml_io import default_session, load_session


def positive_energy(plant: Plant, speed: np.ndarray, torque: np.ndarray, dt: float) -> float:
    """dt sum_steps sum_j max(P_j, 0), J, of joint speeds and motor torques (steps, nv)."""
    power = electrical_power(plant.drive, speed * plant.drive.gear_ratio, torque)
    return float(dt * np.sum(np.maximum(np.asarray(power, dtype=float), 0.0)))


def energy_terms(plant: Plant, speed: np.ndarray, torque: np.ndarray, dt: float) -> np.ndarray:
    """[copper, mechanical w tau_m, negative discarded] of `positive_energy`, J (they sum to it)."""
    w = speed * plant.drive.gear_ratio
    power = np.asarray(electrical_power(plant.drive, w, torque), dtype=float)
    copper = np.sum(torque**2 / plant.drive.motor_constant**2)
    return dt * np.array([copper, np.sum(w * torque), np.sum(np.maximum(-power, 0.0))])


def zoh_samples(
    trajectory: TaskTrajectory, substeps: int = 200
) -> tuple[np.ndarray, np.ndarray, float]:
    """(speeds, torques, dt): the held torques over linearly moving speeds, `substeps` per
    interval, at the sub-steps' midpoints."""
    intervals = trajectory.a.shape[0]
    h = trajectory.duration / intervals
    fractions = (np.arange(substeps) + 0.5) / substeps
    speeds = (
        trajectory.v[:-1, None, :]
        + fractions[None, :, None] * np.diff(trajectory.v, axis=0)[:, None, :]
    )
    torques = np.broadcast_to(trajectory.tau_m[:, None, :], speeds.shape)
    nv = speeds.shape[2]
    return speeds.reshape(-1, nv), torques.reshape(-1, nv), h / substeps


def zoh_energy(plant: Plant, trajectory: TaskTrajectory, substeps: int = 200) -> float:
    """Energy of the held torques over linearly moving speeds (`substeps` per interval), J."""
    return positive_energy(plant, *zoh_samples(trajectory, substeps))


def codesign(inputs: ProblemInputs, cache: Path | None) -> SolveResult:
    """The session's co-design, from `cache` when it holds one."""
    if cache is not None and cache.is_file():
        with cache.open("rb") as file:
            cached: SolveResult = pickle.load(file)
        return cached
    started = time.perf_counter()
    result = solve_problem(inputs.problem)
    print(
        f"co-design: {result.status.value}, {result.iterations} iterations, "
        f"{time.perf_counter() - started:.1f} s"
    )
    if cache is not None:
        with cache.open("wb") as file:
            pickle.dump(result, file)
    return result


def main() -> None:
    """Parse the options, co-design, simulate, and print the energies task by task."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--session", default="arm6_paper", help="bundled name or TOML path")
    parser.add_argument("--tasks", type=int, default=4)
    parser.add_argument("--points", type=int, default=35)
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--cache", type=Path, default=None)
    args = parser.parse_args()
    source = args.session
    spec = load_session(source) if source.endswith(".toml") else default_session(source)
    spec = with_overrides(spec, tasks=args.tasks, points=args.points, seed=args.seed)
    inputs = problem_inputs(spec)
    result = codesign(inputs, args.cache)
    setup = inputs.setup
    smoothing = setup.transcription.friction_smoothing
    print(f"load average {os.getloadavg()[0]:.1f}; design {result.design}")
    report = simulate_result(
        inputs.robot, result, inputs.tasks, payload_mass=setup.payload_mass,
        weights=setup.weights, settings=inputs.simulation, friction_smoothing=smoothing,
        workers=1,
    )  # fmt: skip
    plant = build_plant(
        inputs.robot, result.actuators, setup.payload_mass, setup.weights, inputs.simulation,
        smoothing,
    )  # fmt: skip
    print("task       T s  predicted      zoh  inv.dyn  feed-fwd  simulated  (J; % of predicted)")
    terms = []
    for trajectory, simulated in zip(result.tasks, report.tasks, strict=True):
        steps = max(1, round(trajectory.duration * plant.settings.rate))
        dt = trajectory.duration / steps
        reference = step_references(plant, trajectory, steps)
        exact = reference_inverse_dynamics(plant, trajectory, reference)
        speed, applied = simulate_full_rate(plant, trajectory)
        values = {
            "zoh": zoh_energy(plant, trajectory),
            "inverse dynamics": positive_energy(plant, reference.v, exact, dt),
            "feed-forward": positive_energy(plant, speed, reference.tau_ff, dt),
            "simulated": simulated.energy,
        }
        predicted = trajectory.energy
        shares = "  ".join(
            f"{value:8.3f} {value / predicted - 1:+6.1%}" for value in values.values()
        )
        print(f"{trajectory.name:9s} {trajectory.duration:5.3f} {predicted:9.3f}  {shares}")
        h = trajectory.duration / trajectory.a.shape[0]
        terms.append(
            (
                trajectory.name,
                energy_terms(plant, trajectory.v[1:], trajectory.tau_m, h),
                energy_terms(plant, *zoh_samples(trajectory)),
                energy_terms(plant, speed, applied, dt),
            )
        )
    print("per term, J: copper, mechanical (w tau_m), negative discarded; each sums to its energy")
    print("task      predicted (grid)          zoh (fine)                simulated")
    for name, *rows in terms:
        cells = "  ".join(" ".join(f"{x:7.2f}" for x in row) for row in rows)
        print(f"{name:9s} {cells}")
    print(
        f"simulation: energy gap median {report.energy_rel_error_median:.1%}, "
        f"worst {report.energy_rel_error_max:.1%}; against the held energy median "
        f"{report.held_energy_rel_error_median:.1%}, worst {report.held_energy_rel_error_max:.1%}"
    )


def simulate_full_rate(plant: Plant, trajectory: TaskTrajectory) -> tuple[np.ndarray, np.ndarray]:
    """Joint speeds and applied motor torques of the closed loop at every step (each shape
    (S, nv)), for the energy of the feed-forward along the simulated motion and its terms."""
    steps = max(1, round(trajectory.duration * plant.settings.rate))
    reference = step_references(plant, trajectory, steps)
    start = np.concatenate([trajectory.q[0], trajectory.v[0]])
    _, v, _, applied = integrate(plant, reference, start, trajectory.duration / steps)
    return v[:-1], applied


if __name__ == "__main__":
    main()
