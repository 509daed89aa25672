"""Turn a session spec into the engine's inputs: robot, tasks, catalogue fits, problem settings.

The CLI and the TUI both go through `problem_inputs`, so a session means the same thing in each.
The catalogue side is `sessions.runs.session_catalogue`, the size checks from the spec alone
`sessions.runs.session_size`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from catalogues.fits import MotorFits
from catalogues.friction import FrictionModel
from catalogues.records import Catalogue
from codesign.errors import TooManyDesignsError
from codesign.model.design import Design, DesignBounds, ParametricActuation
from codesign.model.robot import RobotModel, load_robot
from codesign.model.tasks import TaskSpec, random_tasks, validate_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.setup import CostWeights
from codesign.ocp.size import SizeCheck, check_size
from codesign.ocp.transcription import Transcription
from codesign.selection.ranking import SelectionSettings
from codesign.simulation.settings import SimulationSettings
from codesign.solvers.solve import ProblemSetup, SolverOptions
from codesign.studies.multistart import MultistartSettings
from codesign.studies.validation import HeldOutTasks
from sessions.engine_names import SIZE_KNOBS, in_session_terms, session_text
from sessions.runs.session_catalogue import check_fits_cover, fit_floor, session_catalogue
from sessions.runs.session_size import check_session_workloads, session_size
from sessions.spec import SessionSpec


@dataclass(frozen=True, slots=True, eq=False)
class ProblemInputs:
    """Everything the pipeline's stages need, built once from a session."""

    spec: SessionSpec
    problem: CodesignProblem
    """What the engine solves: robot, tasks, actuation model, initial design, bounds, setup."""
    catalogue: Catalogue
    fits: MotorFits
    friction: FrictionModel
    simulation: SimulationSettings
    warnings: tuple[str, ...]
    held_out: HeldOutTasks | None = None
    """Tasks drawn apart from the training set to validate the designs on (None: off)."""
    multistart: MultistartSettings = field(default_factory=lambda: MultistartSettings(starts=1))
    """The co-design's starts and their screening (`solver.multistart*`)."""

    @property
    def robot(self) -> RobotModel:
        return self.problem.robot

    @property
    def tasks(self) -> tuple[TaskSpec, ...]:
        return self.problem.tasks

    @property
    def actuation(self) -> ParametricActuation:
        return self.problem.actuation

    @property
    def initial_design(self) -> Design:
        return self.problem.initial_design

    @property
    def bounds(self) -> DesignBounds:
        return self.problem.bounds

    @property
    def setup(self) -> ProblemSetup:
        return self.problem.setup


def load_session_robot(spec: SessionSpec) -> RobotModel:
    """The session's robot, with its actuator frames, payload frame and locked joints; its
    errors and warnings name the session's keys (`sessions.engine_names`)."""
    robot_spec = spec.robot
    with in_session_terms():
        robot = load_robot(
            robot_spec.urdf_path,
            actuator_frames=robot_spec.actuator_frame_map,
            payload_frame=robot_spec.payload_frame,
            locked_joints=robot_spec.locked_joints,
            lock_grippers=robot_spec.lock_grippers,
        )
    warnings = tuple(session_text(warning) for warning in robot.warnings)
    return dataclasses.replace(robot, warnings=warnings) if warnings != robot.warnings else robot


def check_session_size(
    spec: SessionSpec,
    *,
    workers: int | None = None,
    available: float | None = None,
    knobs: tuple[str, str] = SIZE_KNOBS,
    selection: bool = True,
) -> SizeCheck:
    """Refuse a session too large for this machine before anything is built (loads the robot).

    Args:
        spec: The session, overrides applied.
        workers: Local worker processes the run may use (None: one per core).
        available: Free memory in bytes; None reads it from this machine.
        knobs: What sets N_t and N_p, named in the advice (the CLI's options by default).
        selection: Whether the run selects components (its workload is checked only then).

    Raises:
        TaskError: The problem is too large (`codesign.ocp.size.check_size`).
        RobotModelError: The session's robot cannot be loaded.
    """
    robot = load_session_robot(spec)
    size = session_size(spec, robot.nv, workers=workers)
    checked = check_size(size, available=available, knobs=knobs)
    check_session_workloads(spec, robot.nv, workers=workers, selection=selection)
    return checked


def session_tasks(spec: SessionSpec, robot: RobotModel) -> tuple[TaskSpec, ...]:
    """Listed tasks first, then the generated ones, all validated against the robot."""
    listed = [
        TaskSpec(
            start=np.array(task.start, dtype=float),
            start_velocity=np.array(task.start_velocity, dtype=float),
            target=np.array(task.target, dtype=float),
            weight=task.weight,
            name=task.name or f"task {index + 1}",
        )
        for index, task in enumerate(spec.tasks.listed)
    ]
    generated: tuple[TaskSpec, ...] = ()
    if spec.tasks.generate is not None and spec.tasks.generate.count > 0:
        generator = spec.tasks.generate
        with in_session_terms():
            generated = random_tasks(
                robot, generator.count, generator.seed, space=generator.space,
                first_number=len(listed) + 1,
            )  # fmt: skip
    return validate_tasks(robot, [*listed, *generated])


def problem_setup(spec: SessionSpec) -> ProblemSetup:
    """Weights, transcription and IPOPT options of the session."""
    transcription_spec, solver_spec = spec.transcription, spec.solver
    return ProblemSetup(
        payload_mass=spec.robot.payload_mass,
        weights=CostWeights(w_t=spec.weights.w_t, w_pos=spec.weights.w_pos),
        transcription=Transcription(
            points=transcription_spec.points,
            power_smoothing=transcription_spec.power_smoothing,
            friction_smoothing=transcription_spec.friction_smoothing,
            duration_bounds=tuple(transcription_spec.duration_bounds),
            initial_duration=transcription_spec.initial_duration,
            baseline_accel_fraction=transcription_spec.baseline_accel_fraction,
        ),
        solver=SolverOptions(
            max_iter=solver_spec.max_iter,
            tol=solver_spec.tol,
            acceptable_tol=solver_spec.acceptable_tol,
            linear_solver=solver_spec.linear_solver,
            print_level=solver_spec.print_level,
            codesign_solver=solver_spec.codesign_solver,
            codesign_method=solver_spec.codesign_method,
            fixed_design_solver=solver_spec.fixed_design_solver,
        ),
    )


def selection_settings(spec: SessionSpec, *, workers: int | None = None) -> SelectionSettings:
    """The session's component selection: its catalogue filters and neighbours per side."""
    return SelectionSettings(
        neighbours=spec.catalogue.neighbours_per_side,
        motor_families=spec.catalogue.selected_families or None,
        voltages=spec.catalogue.voltages or None,
        workers=workers,
        ambient_temperature=spec.selection.ambient_temperature,
        max_designs=spec.selection.max_designs,
        max_estimated=spec.selection.max_estimated,
        limit_tolerance=spec.selection.limit_tolerance,
    )


def too_many_designs_reason(error: TooManyDesignsError, spec: SessionSpec) -> str:
    """Why selection did not run, naming the session keys that narrow its search."""
    fewer = (
        f"; or lower catalogue.neighbours (now {spec.catalogue.neighbours})"
        if spec.catalogue.neighbours > 2
        else ""
    )
    return (
        f"too many designs: {error.count} catalogue designs, above the limit of {error.limit}; "
        "none was "
        f"re-optimised ({error.per_joint} options per joint): raise selection.max_estimated to "
        f"{error.count} (each design is estimated, the best re-optimised){fewer}"
    )


def _simulation_settings(spec: SessionSpec) -> SimulationSettings:
    settings = SimulationSettings(
        rate=spec.simulation.rate,
        position_gain=spec.simulation.position_gain,
        velocity_gain=spec.simulation.velocity_gain,
    )
    settings.validate()
    return settings


def problem_inputs(spec: SessionSpec, *, selection: bool = True) -> ProblemInputs:
    """Load and check everything a session names; raises CodesignError subclasses on bad input,
    in the session's terms (`sessions.engine_names.session_terms`). `selection`: whether the
    caller will select components (the selection's workload is checked only then)."""
    with in_session_terms():
        return _problem_inputs(spec, selection)


def _problem_inputs(spec: SessionSpec, selection: bool) -> ProblemInputs:
    robot = load_session_robot(spec)
    check_size(session_size(spec, robot.nv, workers=1), knobs=SIZE_KNOBS)  # before any NLP
    check_session_workloads(spec, robot.nv, selection=selection)
    setup = problem_setup(spec)
    setup.validate()
    tasks = session_tasks(spec, robot)
    catalogue, actuation = session_catalogue(spec)
    design_spec = spec.design
    initial = Design(
        np.array(design_spec.initial_motor_masses(robot.nv), dtype=float),
        np.array(design_spec.initial_gear_ratios(robot.nv), dtype=float),
    )
    bounds = DesignBounds(
        motor_mass=tuple(design_spec.motor_mass_bounds),
        gear_ratio=tuple(design_spec.gear_ratio_bounds),
    )
    bounds.validate(initial)
    check_fits_cover(fit_floor(actuation.fits), bounds)
    warnings = (
        *robot.warnings,
        *(
            f"{name}: design.initial_motor_mass: {message}"
            for name, mass in zip(robot.joint_names, initial.motor_mass, strict=True)
            for message in actuation.fits.warnings_for(float(mass))
        ),
    )
    problem = CodesignProblem(robot, tasks, actuation, initial, bounds, setup)
    held_out = session_held_out(spec, robot)
    multistart = MultistartSettings(
        starts=spec.solver.multistart,
        screen_points=spec.solver.multistart_points,
        seed=spec.solver.multistart_seed,
    )
    multistart.validate()
    return ProblemInputs(
        spec=spec,
        problem=problem,
        catalogue=catalogue,
        fits=actuation.fits,
        friction=actuation.friction,
        simulation=_simulation_settings(spec),
        warnings=tuple(warnings),
        held_out=held_out,
        multistart=multistart,
    )


def session_held_out(spec: SessionSpec, robot: RobotModel) -> HeldOutTasks | None:
    """The held-out tasks of `tasks.validation_count` (None when it is 0), named `held-out i`,
    drawn in the generator's space with `tasks.validation_seed`."""
    count = spec.tasks.validation_count
    if count <= 0:
        return None
    space = spec.tasks.generate.space if spec.tasks.generate is not None else "joint"
    seed = spec.tasks.held_out_seed
    drawn = random_tasks(robot, count, seed, space=space)
    named = [dataclasses.replace(task, name=f"held-out {i + 1}") for i, task in enumerate(drawn)]
    return HeldOutTasks(seed, validate_tasks(robot, named))
