"""The designer session spec: what to co-design, on which robot, for which tasks, and how.

Every value is in SI units (kg, m, s, rad, W, Hz). The TOML layout of each field is documented
in `sessions/FORMAT.md`; `sessions.toml_io` reads and writes it. The dataclasses are frozen and
picklable, so a spec can be handed to a process pool as is.

The field defaults below are the session defaults, written nowhere else: the parser leaves an
absent key out so the field's default applies, `sessions.runs.inputs` hands every field to the
engine, and `tests/unit/test_format_keys.py` checks them against the tables of FORMAT.md.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from sessions.errors import SessionError

SCHEMA_VERSION = 1
"""Version of the TOML layout this code reads and writes."""

TaskSpace = Literal["joint", "cartesian"]
PerJoint = float | tuple[float, ...]
"""A scalar applied to every actuated joint, or one value per joint in URDF order."""


@dataclass(frozen=True, slots=True)
class FileRef:
    """A file named in the session: as the user wrote it, and where it resolves to."""

    written: str
    """The text in the TOML file (relative paths are relative to the session file)."""
    path: Path
    """The resolved absolute path."""


@dataclass(frozen=True, slots=True)
class RobotSpec:
    """The robot: its URDF, where the payload and motor masses sit, and what is locked."""

    urdf: str
    """A bundled example name ("arm3") or a path, exactly as written in the session."""
    urdf_path: Path
    """Absolute path of the URDF file (for a bundled name: the packaged file)."""
    payload_frame: str = "payload"
    payload_mass: float = 0.25
    """Payload point mass at `payload_frame`, kg."""
    actuator_frames: tuple[tuple[str, str], ...] = ()
    """(joint, frame) pairs: the frame carrying each listed joint's motor mass."""
    locked_joints: tuple[str, ...] = ()
    lock_grippers: bool = False
    """Also lock the joints that look like a gripper's (`codesign.model.grippers`)."""
    notes: str = ""
    """Free text (e.g. how the structural masses were estimated)."""

    @property
    def actuator_frame_map(self) -> dict[str, str]:
        """`actuator_frames` as a fresh joint -> frame dict."""
        return dict(self.actuator_frames)


@dataclass(frozen=True, slots=True)
class ListedTask:
    """One explicitly given task: start state and target end-effector position."""

    start: tuple[float, ...]
    """Start configuration q_0, rad, one value per actuated joint."""
    start_velocity: tuple[float, ...]
    """Start velocity qd_0, rad/s, same length as `start` (zeros when not given)."""
    target: tuple[float, float, float]
    """Target payload-frame position p*, m, in the base frame."""
    weight: float = 1.0
    """Weight of this task's cost in the multi-task sum (-)."""
    name: str | None = None


@dataclass(frozen=True, slots=True)
class GeneratedTasks:
    """Random tasks drawn reproducibly by the engine."""

    count: int = 50
    seed: int = 7
    space: TaskSpace = "joint"
    """"joint": end configurations drawn in the joint limits; "cartesian": targets drawn uniformly
    over the reachable workspace, reached by IK (`codesign.model.tasks.random_tasks`)."""


@dataclass(frozen=True, slots=True)
class TasksSpec:
    """The task set: the listed tasks first, then the generated ones."""

    listed: tuple[ListedTask, ...] = ()
    generate: GeneratedTasks | None = field(default_factory=GeneratedTasks)
    validation_count: int = 0
    """Held-out tasks drawn to validate the designs on (0: no held-out validation)."""
    validation_seed: int | None = None
    """Seed of the held-out tasks; None: the generator's seed + 1 (or 8 without one)."""

    @property
    def held_out_seed(self) -> int:
        """The seed the held-out tasks are drawn with."""
        if self.validation_seed is not None:
            return self.validation_seed
        return (self.generate.seed if self.generate is not None else 7) + 1

    @property
    def count(self) -> int:
        """Total number of tasks N_t."""
        return len(self.listed) + (self.generate.count if self.generate else 0)


@dataclass(frozen=True, slots=True)
class WeightsSpec:
    """Terminal cost weights (10): `w_t T + w_pos ||p* - p(q(T))||^2`."""

    w_t: float = 10.0
    """Weight on the duration, J/s."""
    w_pos: float = 1e6
    """Weight on the squared final position error, J/m^2."""


@dataclass(frozen=True, slots=True)
class TranscriptionSpec:
    """How each task's optimal control problem is discretised and smoothed."""

    points: int = 35
    """Collocation points N_p per task (>= 3)."""
    initial_duration: float = 0.5
    """Duration T of the initial guess, s."""
    power_smoothing: float = 1.0
    """Width of the tanh smoothing of the positive part of electrical power, W."""
    friction_smoothing: float = 1.0
    """Width of the tanh smoothing of sign(w_m) in Coulomb friction, rad/s at the motor."""
    duration_bounds: tuple[float, float] = (0.05, 5.0)
    """Bounds on each task's duration T, s."""
    baseline_accel_fraction: float = 1.0 / 3.0
    """Share of the baseline trapezoid's duration spent accelerating (and decelerating), in
    (0, 0.5]."""


@dataclass(frozen=True, slots=True)
class DesignSpec:
    """The design vector gamma = [m_1..m_n, n_1..n_n]: initial values and bounds."""

    initial_motor_mass: PerJoint = 0.8
    """Initial motor mass, kg."""
    initial_gear_ratio: PerJoint = 15.0
    """Initial gear ratio (-)."""
    motor_mass_bounds: tuple[float, float] = (0.1, 1.0)
    """Motor mass bounds, kg."""
    gear_ratio_bounds: tuple[float, float] = (1.0, 100.0)
    gearhead_mass: float | None = None
    """Nominal gearhead mass per joint, kg; None: the engine derives it from the catalogue."""

    def initial_motor_masses(self, joint_count: int) -> tuple[float, ...]:
        """Initial motor mass per joint, kg, checked against the robot's joint count."""
        return per_joint(self.initial_motor_mass, joint_count, "design.initial_motor_mass")

    def initial_gear_ratios(self, joint_count: int) -> tuple[float, ...]:
        """Initial gear ratio per joint, checked against the robot's joint count."""
        return per_joint(self.initial_gear_ratio, joint_count, "design.initial_gear_ratio")


@dataclass(frozen=True, slots=True)
class CatalogueSpec:
    """Which catalogue parts the actuation model is fitted on and selection draws from."""

    motor_families: tuple[str, ...] = ()
    """Motor families or family groups the actuation model is fitted on; empty: the EC flat
    motors (`catalogues.records.Catalogue.default_families`)."""
    selection_families: tuple[str, ...] = ()
    """Motor families or groups component selection draws from; empty: `motor_families`."""
    voltages: tuple[float, ...] = ()
    """Nominal voltages to keep, V; empty: all."""
    extra_files: tuple[FileRef, ...] = ()
    """Additional catalogue CSV files."""
    friction_file: FileRef | None = None
    """Measured friction values replacing the catalogue-derived model."""
    friction_model: str = "efficiency"
    """Catalogue-derived drivetrain friction: "conservative", "paper" or "efficiency"
    (`catalogues.friction`); a `friction_file` replaces any of them."""
    gearhead_mass_model: str = "nominal"
    """"nominal": one gearhead mass (design.gearhead_mass, or the catalogue median); "fitted":
    m_g(m, n) regressed on the catalogue (`catalogues.gearhead_mass`)."""
    gearhead_torque_model: str = "fitted"
    """"fitted": the co-design keeps |n tau_m| within the gearhead strength T_int(m, n)
    regressed on the catalogue (`catalogues.gearhead_torque`); "none": no gearhead limit until
    component selection."""
    neighbours: int = 2
    """Catalogue candidates per joint and part kind around the optimum, an even number: half at
    or below it, half above (2: the nearest below and the nearest above)."""

    @property
    def selected_families(self) -> tuple[str, ...]:
        """The families selection draws from (`selection_families`, else `motor_families`)."""
        return self.selection_families or self.motor_families

    @property
    def neighbours_per_side(self) -> int:
        """Candidates on each side of the optimum (what `SelectionSettings.neighbours` takes)."""
        return self.neighbours // 2


@dataclass(frozen=True, slots=True)
class SelectionSpec:
    """How component selection checks the catalogue parts beyond their ratings."""

    ambient_temperature: float = 25.0
    """Ambient temperature of the thermal check, degC (maxon rates its motors at 25 degC)."""
    max_designs: int = 256
    """Most catalogue designs selection re-optimises, best estimate first; the search usually
    stops before, once no estimate left can beat the best cost, and says when this ended it."""
    max_estimated: int = 65_536
    """Most catalogue designs selection estimates (every combination of the options per
    joint); with more it does not run (`not_run`)."""
    limit_tolerance: float = 0.3
    """A pair over a catalogue limit on the co-design's motion by at most this share is
    re-optimised with its ratings as constraints instead of rejected (0.3: 30 %)."""


@dataclass(frozen=True, slots=True)
class SolverSpec:
    """IPOPT options."""

    max_iter: int = 3000
    tol: float = 1e-6
    acceptable_tol: float = 1e-4
    """IPOPT's and fatrop's "acceptable" tolerance (looser than IPOPT's own default of 1e-6)."""
    linear_solver: str = "mumps"
    print_level: int = 0
    multistart: int = 1
    """Number of co-design starts (the landscape is non-convex; the engine reports the spread)."""
    multistart_points: int = 12
    """N_p the starts are screened at before the best is refined (0: every start in full)."""
    multistart_seed: int = 20261213
    """Seed of the random starting designs."""
    codesign_solver: str = "fatrop"
    """"fatrop" (the co-design as a stage chain) or "ipopt" (one sparse NLP with MUMPS)."""
    codesign_method: str = "auto"
    """"monolithic" (all tasks in one NLP on `codesign_solver`), "decomposed" (a trust-region
    step on the design over per-task fatrop solves, spread over the run's workers) or "auto"
    (the engine's rule, `codesign.solvers.methods.AUTO_RULE`)."""
    fixed_design_solver: str = "fatrop"
    """Solver of the trajectory optimisations with the actuators fixed (Table I case 2,
    selection, the finer-grid check): "fatrop" (a stage chain per task) or "ipopt"."""


@dataclass(frozen=True, slots=True)
class SimulationSpec:
    """The 10 kHz forward-simulation check under cascaded proportional loops.

    The outer loop forms `v_ref = v_ff + position_gain (q_ref - q)`; the inner loop adds a
    correction proportional to `velocity_gain (v_ref - v)` to the feed-forward torque. The
    engine (`codesign.simulation.plant`) defines how that correction is scaled; this spec
    only holds the two gains.
    """

    rate: float = 10_000.0
    """Integration and control rate, Hz."""
    position_gain: float = 40.0
    """Position-loop gain, 1/s."""
    velocity_gain: float = 400.0
    """Velocity-loop gain, 1/s."""


@dataclass(frozen=True, slots=True)
class SessionSpec:
    """A complete designer session, as read from (or written to) a TOML file."""

    name: str
    robot: RobotSpec
    tasks: TasksSpec = field(default_factory=TasksSpec)
    weights: WeightsSpec = field(default_factory=WeightsSpec)
    transcription: TranscriptionSpec = field(default_factory=TranscriptionSpec)
    design: DesignSpec = field(default_factory=DesignSpec)
    catalogue: CatalogueSpec = field(default_factory=CatalogueSpec)
    selection: SelectionSpec = field(default_factory=SelectionSpec)
    solver: SolverSpec = field(default_factory=SolverSpec)
    simulation: SimulationSpec = field(default_factory=SimulationSpec)
    source: Path | None = field(default=None, compare=False)
    """The file this spec was loaded from, if any (not part of equality)."""

    @property
    def schema_version(self) -> int:
        """Layout version the spec is written with."""
        return SCHEMA_VERSION


def per_joint(value: PerJoint, joint_count: int, key: str) -> tuple[float, ...]:
    """Broadcast a scalar to every joint, or check a per-joint tuple's length.

    Raises:
        SessionError: `value` is a tuple whose length is not `joint_count`.
    """
    if isinstance(value, tuple):
        if len(value) != joint_count:
            raise SessionError(
                f"{key}: {len(value)} values given but the robot has {joint_count} actuated joints",
                hint="give one value per joint or a single number",
            )
        return value
    return (float(value),) * joint_count


def with_overrides(
    spec: SessionSpec,
    *,
    tasks: int | None = None,
    points: int | None = None,
    seed: int | None = None,
    w_t: float | None = None,
    validate_tasks: int | None = None,
) -> SessionSpec:
    """Return `spec` with command-line overrides applied (None leaves a value as it is).

    Args:
        spec: The loaded session.
        tasks: Total number of tasks N_t. Listed tasks are kept first (cut to `tasks` if there
            are more); generated tasks make up the rest, with the session's generator settings
            or the defaults (seed 7, joint space) when it has none.
        points: Collocation points N_p per task (>= 3).
        seed: Seed of the task generator; the session must generate tasks (or `tasks` must add
            some).
        w_t: Weight on the duration, J/s (finite, > 0).
        validate_tasks: Held-out tasks to validate the designs on (`tasks.validation_count`).

    Raises:
        SessionError: An override is out of range, or `seed` is given without generated tasks.
    """
    task_set = spec.tasks if tasks is None else _resize_tasks(spec.tasks, tasks)
    if seed is not None:
        if task_set.generate is None:
            raise SessionError(
                "--seed: the session has no generated tasks to seed",
                hint="add 'generate = { count = ..., seed = ... }' under [tasks]",
            )
        task_set = dataclasses.replace(
            task_set, generate=dataclasses.replace(task_set.generate, seed=int(seed))
        )
    transcription = spec.transcription
    if points is not None:
        if isinstance(points, bool) or int(points) != points or points < 3:
            raise SessionError(f"--points: expected an integer >= 3, got {points!r}")
        transcription = dataclasses.replace(transcription, points=int(points))
    if validate_tasks is not None:
        if (
            isinstance(validate_tasks, bool)
            or int(validate_tasks) != validate_tasks
            or (validate_tasks < 0)
        ):
            raise SessionError(
                f"--validate-tasks: expected an integer >= 0, got {validate_tasks!r}"
            )
        task_set = dataclasses.replace(task_set, validation_count=int(validate_tasks))
    weights = spec.weights
    if w_t is not None:
        if not math.isfinite(w_t) or w_t <= 0:
            raise SessionError(f"--w-t: expected a finite number > 0, got {w_t!r}")
        weights = dataclasses.replace(weights, w_t=float(w_t))
    return dataclasses.replace(spec, tasks=task_set, transcription=transcription, weights=weights)


def _resize_tasks(task_set: TasksSpec, total: int) -> TasksSpec:
    """Make the task set hold `total` tasks: listed ones first, generated ones after."""
    if isinstance(total, bool) or int(total) != total or total < 1:
        raise SessionError(f"--tasks: expected an integer >= 1, got {total!r}")
    listed = task_set.listed[:total]
    remaining = int(total) - len(listed)
    kept = {
        "validation_count": task_set.validation_count,
        "validation_seed": task_set.validation_seed,
    }
    if remaining == 0:
        return TasksSpec(listed=listed, generate=None, **kept)  # type: ignore[arg-type]
    generator = task_set.generate or GeneratedTasks()
    generate = dataclasses.replace(generator, count=remaining)
    return TasksSpec(listed=listed, generate=generate, **kept)  # type: ignore[arg-type]
