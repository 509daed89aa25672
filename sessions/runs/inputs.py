"""Turn a session spec into the engine's inputs: robot, tasks, catalogue fits, problem settings.

The CLI and the TUI both go through `problem_inputs`, so a session means the same thing in each.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from catalogues.fits import MotorFits
from catalogues.friction import FrictionModel, load_measured_friction
from catalogues.loading import load_catalogue
from catalogues.records import Catalogue
from codesign.errors import TaskError, TooManyDesignsError
from codesign.model.design import (
    Design,
    DesignBounds,
    ParametricActuation,
    actuation_from_catalogue,
)
from codesign.model.robot import RobotModel, load_robot
from codesign.model.tasks import TaskSpec, random_tasks, validate_tasks
from codesign.ocp.problem import CodesignProblem
from codesign.ocp.setup import CostWeights
from codesign.ocp.size import ProblemSize, SizeCheck, check_size
from codesign.ocp.transcription import Transcription
from codesign.ocp.workload import (
    MAX_MULTISTART,
    MAX_SELECTION_SOLVES,
    MAX_VALIDATION_TASKS,
    Workload,
    check_workload,
)
from codesign.parallel import default_workers
from codesign.selection.ranking import SelectionSettings
from codesign.simulation.closed_loop import SimulationSettings
from codesign.solvers.methods import auto_method
from codesign.solvers.solve import (
    ProblemSetup,
    SolverOptions,
)
from codesign.studies.multistart import MultistartSettings
from codesign.studies.validation import VALIDATED_DESIGNS, HeldOutTasks
from sessions.engine_names import SIZE_KNOBS, in_session_terms, session_text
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
) -> SizeCheck:
    """Refuse a session too large for this machine before anything is built (loads the robot).

    Args:
        spec: The session, overrides applied.
        workers: Local worker processes the run may use (None: one per core).
        available: Free memory in bytes; None reads it from this machine.
        knobs: What sets N_t and N_p, named in the advice (the CLI's options by default).

    Raises:
        TaskError: The problem is too large (`codesign.ocp.size.check_size`).
        RobotModelError: The session's robot cannot be loaded.
    """
    robot = load_session_robot(spec)
    size = session_size(spec, robot.nv, workers=workers)
    checked = check_size(size, available=available, knobs=knobs)
    check_session_workloads(spec, robot.nv, workers=workers)
    return checked


VALIDATION_KNOB = "--validate-tasks/tasks.validation_count"


def session_workloads(spec: SessionSpec, joints: int) -> tuple[Workload, ...]:
    """The solves `spec` repeats beside its co-design: held-out validation tasks (each for
    every validated design), multistart co-designs (on the screening grid when there is one),
    the selection's designs on every task."""
    size = session_size(spec, joints, workers=1)
    # one task alone is a single NLP whatever method the co-design uses
    one_task = dataclasses.replace(size, tasks=1, copies=1, method="monolithic")
    screening = 3 <= spec.solver.multistart_points < spec.transcription.points
    start = dataclasses.replace(size, points=spec.solver.multistart_points) if screening else size
    tasks = spec.tasks.count
    return (
        Workload(
            VALIDATION_KNOB, spec.tasks.validation_count, MAX_VALIDATION_TASKS, one_task,
            solves_per_count=len(VALIDATED_DESIGNS),
        ),
        Workload(
            "solver.multistart", spec.solver.multistart, MAX_MULTISTART, start, codesigns=True
        ),
        Workload(
            "selection.max_designs", spec.selection.max_designs,
            max(MAX_SELECTION_SOLVES // max(tasks, 1), 1), one_task, solves_per_count=tasks,
        ),
    )  # fmt: skip


def check_session_workloads(spec: SessionSpec, joints: int, *, workers: int | None = None) -> None:
    """Refuse a session that repeats too many solves (`codesign.ocp.workload`).

    Raises:
        TaskError: A count is above its cap or its rough time above the limit; the message
            names the key and the time estimate.
    """
    for workload in session_workloads(spec, joints):
        check_workload(workload, workers=workers or default_workers())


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


def session_parts(spec: SessionSpec) -> Catalogue:
    """The session's catalogue parts: the bundled files plus its `catalogue.extra_files`.

    Raises:
        CatalogueError: A file is missing or malformed (the message names it).
    """
    return load_catalogue(extra_files=[ref.path for ref in spec.catalogue.extra_files])


def session_catalogue(spec: SessionSpec) -> tuple[Catalogue, ParametricActuation]:
    """The catalogue (bundled plus the user's files) and the actuation fitted on it, as the
    session chooses (families, voltages, gearhead mass, measured friction)."""
    catalogue = session_parts(spec)
    where = f"{spec.source}: " if spec.source is not None else ""
    measured = (
        load_measured_friction(spec.catalogue.friction_file.path)
        if spec.catalogue.friction_file is not None
        else None
    )
    with in_session_terms():
        actuation = _session_actuation(spec, catalogue, measured, where)
    catalogue.check_motor_choice(
        spec.catalogue.selected_families or None,
        spec.catalogue.voltages or None,
        families_field=f"{where}catalogue.selection_families",
        voltages_field=f"{where}catalogue.voltages",
    )
    return catalogue, actuation


def _session_actuation(
    spec: SessionSpec, catalogue: Catalogue, measured: FrictionModel | None, where: str
) -> ParametricActuation:
    return actuation_from_catalogue(
        catalogue,
        motor_families=spec.catalogue.motor_families,
        voltages=spec.catalogue.voltages,
        gearhead_mass=spec.design.gearhead_mass,
        measured_friction=measured,
        friction_model=spec.catalogue.friction_model,
        gearhead_mass_model=spec.catalogue.gearhead_mass_model,
        gearhead_torque_model=spec.catalogue.gearhead_torque_model,
        field_prefix=f"{where}catalogue.",
    )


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


def fit_floor(fits: MotorFits) -> float:
    """The motor mass, kg, at or below which a catalogue fit turns non-positive (0: none)."""
    return max(
        (fit.zero_mass for fit in fits.fits if fit.slope > 0.0 and np.isfinite(fit.zero_mass)),
        default=0.0,
    )


def check_fits_cover(floor: float, bounds: DesignBounds) -> None:
    """Refuse motor masses where a linear fit turns non-positive (negative inertia etc.)."""
    if bounds.motor_mass[0] <= floor:
        raise TaskError(
            f"design.motor_mass_bounds min {bounds.motor_mass[0]} kg is at or below "
            f"{floor:.4g} kg, where a catalogue fit turns non-positive",
            hint=f"raise the lower bound above {floor:.4g} kg",
        )


_FLOORS: dict[object, float] = {}
"""`session_fit_floor` per catalogue choice (fitting takes 50-80 ms; a form checks per key)."""


def session_fit_floor(spec: SessionSpec) -> float:
    """`fit_floor` of the actuation `spec` fits, kept per catalogue choice.

    Raises:
        CodesignError: The catalogue cannot be loaded or fitted.
    """
    key = (spec.source, spec.catalogue, spec.design.gearhead_mass)
    if key not in _FLOORS:
        if len(_FLOORS) > 16:
            _FLOORS.clear()
        _FLOORS[key] = fit_floor(session_catalogue(spec)[1].fits)
    return _FLOORS[key]


def _simulation_settings(spec: SessionSpec) -> SimulationSettings:
    settings = SimulationSettings(
        rate=spec.simulation.rate,
        position_gain=spec.simulation.position_gain,
        velocity_gain=spec.simulation.velocity_gain,
    )
    settings.validate()
    return settings


def problem_inputs(spec: SessionSpec) -> ProblemInputs:
    """Load and check everything a session names; raises CodesignError subclasses on bad input,
    in the session's terms (`sessions.engine_names.session_terms`)."""
    with in_session_terms():
        return _problem_inputs(spec)


def _problem_inputs(spec: SessionSpec) -> ProblemInputs:
    robot = load_session_robot(spec)
    check_size(session_size(spec, robot.nv, workers=1), knobs=SIZE_KNOBS)  # before any NLP
    check_session_workloads(spec, robot.nv)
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


def session_size(spec: SessionSpec, joints: int, *, workers: int | None = None) -> ProblemSize:
    """The co-design `spec` runs on a robot with `joints` joints.

    Args:
        spec: The session, overrides applied.
        joints: nv of the session's robot.
        workers: Local worker processes the run may use (None: one per core); with multistart
            the extra starts run that many at a time beside the first one's process (when
            they are screened on a coarser grid, the full co-design runs alone).
    """
    starts, count = spec.solver.multistart, workers or default_workers()
    parallel = min(count, starts - 1) if starts > 1 and count > 1 else 0
    if 3 <= spec.solver.multistart_points < spec.transcription.points:
        parallel = 0  # screening: coarse co-designs first, then the one full one alone
    method = spec.solver.codesign_method
    if method == "auto":
        method = auto_method(spec.tasks.count, joints)
    return ProblemSize(
        tasks=spec.tasks.count,
        points=spec.transcription.points,
        joints=joints,
        solver=spec.solver.codesign_solver,
        copies=1 + parallel,
        method=method if spec.solver.codesign_solver == "fatrop" else "monolithic",
        workers=count,
    )
