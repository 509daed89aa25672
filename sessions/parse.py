"""Turn a parsed TOML document (a dict) into a validated `SessionSpec`.

Every problem is a `SessionError` naming the file, the dotted key (`weights.w_t`) and what was
expected. Unknown keys are errors at every level. An absent key is left out of the dataclass
call (`_given`), so the defaults live in one place: the fields of `sessions.spec`.
"""

from __future__ import annotations

import math
import os
import unicodedata
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from catalogues.friction import FRICTION_MODELS
from catalogues.gearhead_mass import GEARHEAD_MASS_MODELS
from catalogues.gearhead_torque import GEARHEAD_TORQUE_MODELS
from codesign.model.bundled import bundled_robot_names, resolve_robot_source
from sessions.errors import SessionError
from sessions.parse_table import ABSENT, REQUIRED, Table
from sessions.spec import (
    CatalogueSpec,
    DesignSpec,
    FileRef,
    GeneratedTasks,
    ListedTask,
    RobotSpec,
    SelectionSpec,
    SessionSpec,
    SimulationSpec,
    SolverSpec,
    TasksSpec,
    TranscriptionSpec,
    WeightsSpec,
)

CODESIGN_SOLVERS = ("fatrop", "ipopt")
CODESIGN_METHODS = ("auto", "monolithic", "decomposed")
LINEAR_SOLVERS = ("mumps", "spral", "ma27", "ma57", "ma77", "ma86", "ma97", "pardiso", "pardisomkl")
TASK_SPACES = ("joint", "cartesian")
LINE_BREAKING = frozenset({"Cc", "Zl", "Zp"})
"""Unicode categories refused in a session name: control characters (newline, tab, escape...)
and line or paragraph separators, which would break the exports' one-line metadata."""


MAX_LIMIT_TOLERANCE = 10.0
"""Largest `selection.limit_tolerance` (1,000 % over a rating: beyond it no motion adapts)."""


def _given(**values: Any) -> dict[str, Any]:
    """The values the file gives; absent ones are dropped so the spec's field defaults apply."""
    return {key: value for key, value in values.items() if value is not ABSENT}


def spec_from_dict(data: Mapping[str, Any], source: str, base_dir: Path) -> SessionSpec:
    """Validate a current-version document and build the spec.

    Args:
        data: The parsed TOML, already migrated to the current schema version.
        source: File name used in error messages.
        base_dir: Directory that relative paths are resolved against.
    """
    top = Table(data, "", source)
    top.integer("schema_version", REQUIRED)
    name = top.text("name", REQUIRED)
    if not name.strip():
        raise top.fail("name", "must not be empty", hint='give the session a name: name = "..."')
    if any(unicodedata.category(char) in LINE_BREAKING for char in name):
        raise top.fail(
            "name", f"must be one line of text, got {name!r}", hint="remove the line breaks"
        )
    sections = {key: top.table(key) for key in _SECTIONS}
    top.close()
    robot_table = sections["robot"] or Table({}, "robot", source)
    values: dict[str, Any] = {"robot": _robot(robot_table, base_dir)}
    for key, reader in _SECTIONS.items():
        table = sections[key]
        if key != "robot" and table is not None:
            values[key] = reader(table, base_dir)
    return SessionSpec(name=name, **values)


def _file(table: Table, name: str, written: Any, base_dir: Path) -> FileRef:
    if not isinstance(written, str) or not written:
        raise table.expect(name, "a file path", written)
    path = Path(os.path.normpath(base_dir / Path(written).expanduser()))
    if not path.is_file():
        raise table.fail(
            name, f"file not found: {path}", hint="relative paths start at the session's folder"
        )
    return FileRef(written=written, path=path)


def _robot(table: Table, base_dir: Path) -> RobotSpec:
    urdf = table.text("urdf", REQUIRED)
    bundled = bundled_robot_names()
    if urdf in bundled:
        urdf_path = resolve_robot_source(urdf)
    else:
        try:
            urdf_path = _file(table, "urdf", urdf, base_dir).path
        except SessionError as error:
            names = ", ".join(bundled) or "none installed"
            raise SessionError(error.message, hint=f"give a URDF path or one of: {names}") from None
    frames = table.table("actuator_frames")
    pairs: tuple[tuple[str, str], ...] = ()
    if frames is not None:
        pairs = tuple((joint, frames.text(joint, REQUIRED)) for joint in frames.data)
    spec = RobotSpec(
        urdf=urdf,
        urdf_path=urdf_path,
        **_given(
            payload_frame=table.text("payload_frame"),
            payload_mass=table.number("payload_mass", positive=False),
            actuator_frames=pairs if frames is not None else ABSENT,
            locked_joints=table.texts("locked_joints"),
            lock_grippers=table.flag("lock_grippers"),
            notes=table.text("notes"),
        ),
    )
    table.close()
    return spec


def _tasks(table: Table, base_dir: Path) -> TasksSpec:
    generator = table.table("generate")
    listed = tuple(_listed_task(entry) for entry in table.tables("list"))
    validation_count = table.integer("validation_count", 0, low=0)
    validation_seed = table.integer("validation_seed", None, low=0)
    table.close()
    generate = None
    if generator is not None:
        generate = GeneratedTasks(
            **_given(
                count=generator.integer("count", low=1),
                seed=generator.integer("seed", low=0),
                space=generator.text("space", choices=TASK_SPACES),
            )
        )
        generator.close()
    if not listed and generate is None:
        raise table.fail(
            "generate",
            "the session has no tasks",
            hint="add 'generate = { count = 50, seed = 7 }' or [[tasks.list]] entries",
        )
    names = [task.name for task in listed if task.name is not None]
    if len(set(names)) != len(names):
        raise table.fail("list", "task names must be unique")
    if generate is not None and validation_seed == generate.seed:
        raise table.fail(
            "validation_seed",
            f"equals generate.seed ({generate.seed}): the held-out tasks would be the same tasks",
            hint="choose another seed, or leave validation_seed out (generate.seed + 1)",
        )
    return TasksSpec(
        listed=listed,
        generate=generate,
        validation_count=validation_count,
        validation_seed=validation_seed,
    )


def _listed_task(table: Table) -> ListedTask:
    start = table.signed_numbers("start", REQUIRED)
    velocity = table.signed_numbers("start_velocity", (0.0,) * len(start))
    if len(velocity) != len(start):
        raise table.fail("start_velocity", f"expected {len(start)} values, like 'start'")
    task = ListedTask(
        start=start,
        start_velocity=velocity,
        target=table.signed_numbers("target", REQUIRED, length=3),
        **_given(weight=table.number("weight"), name=table.text("name")),
    )
    table.close()
    return task


def _weights(table: Table, base_dir: Path) -> WeightsSpec:
    spec = WeightsSpec(**_given(w_t=table.number("w_t"), w_pos=table.number("w_pos")))
    table.close()
    return spec


def _transcription(table: Table, base_dir: Path) -> TranscriptionSpec:
    spec = TranscriptionSpec(
        **_given(
            points=table.integer("points", low=3),
            initial_duration=table.number("initial_duration"),
            power_smoothing=table.number("power_smoothing"),
            friction_smoothing=table.number("friction_smoothing"),
            duration_bounds=table.bounds("duration_bounds"),
            baseline_accel_fraction=table.number("baseline_accel_fraction"),
        )
    )
    table.close()
    if not spec.baseline_accel_fraction <= 0.5:
        raise table.fail(
            "baseline_accel_fraction",
            f"expected a number in (0, 0.5], got {spec.baseline_accel_fraction}",
            hint="the share of the trapezoid spent accelerating; 0.5 is a triangle",
        )
    low, high = spec.duration_bounds
    if not low <= spec.initial_duration <= high:
        raise table.fail("initial_duration", f"must lie within duration_bounds [{low}, {high}]")
    return spec


def _design(table: Table, base_dir: Path) -> DesignSpec:
    spec = DesignSpec(
        **_given(
            initial_motor_mass=table.per_joint("initial_motor_mass"),
            initial_gear_ratio=table.per_joint("initial_gear_ratio"),
            motor_mass_bounds=table.bounds("motor_mass_bounds"),
            gear_ratio_bounds=table.bounds("gear_ratio_bounds"),
            gearhead_mass=table.number("gearhead_mass", positive=False),
        )
    )
    table.close()
    checks = (
        ("initial_motor_mass", spec.initial_motor_mass, spec.motor_mass_bounds),
        ("initial_gear_ratio", spec.initial_gear_ratio, spec.gear_ratio_bounds),
    )
    for key, value, (low, high) in checks:
        values = value if isinstance(value, tuple) else (value,)
        if not all(low <= v <= high for v in values):
            bound = key.replace("initial_", "") + "_bounds"
            raise table.fail(key, f"must lie within {bound} [{low}, {high}]")
    masses, ratios = spec.initial_motor_mass, spec.initial_gear_ratio
    if isinstance(masses, tuple) and isinstance(ratios, tuple) and len(masses) != len(ratios):
        raise table.fail("initial_gear_ratio", "must have as many values as initial_motor_mass")
    return spec


def _catalogue(table: Table, base_dir: Path) -> CatalogueSpec:
    extra = table.texts("extra_files", ())
    friction = table.raw("friction_file", None)
    spec = CatalogueSpec(
        extra_files=tuple(_file(table, "extra_files", text, base_dir) for text in extra),
        friction_file=None
        if friction is None
        else _file(table, "friction_file", friction, base_dir),
        **_given(
            motor_families=table.texts("motor_families"),
            selection_families=table.texts("selection_families"),
            voltages=table.numbers("voltages", ABSENT, positive=True, empty=True),
            neighbours=table.integer("neighbours", low=2),
            friction_model=table.text("friction_model", choices=FRICTION_MODELS),
            gearhead_mass_model=table.text("gearhead_mass_model", choices=GEARHEAD_MASS_MODELS),
            gearhead_torque_model=table.text(
                "gearhead_torque_model", choices=GEARHEAD_TORQUE_MODELS
            ),
        ),
    )
    table.close()
    if spec.neighbours % 2:
        raise table.fail(
            "neighbours",
            f"expected an even integer >= 2, got {spec.neighbours}",
            hint="candidates split evenly around the optimum: 2 is one below and one above",
        )
    return spec


AMBIENT_RANGE = (-50.0, 100.0)
"""degC: ambient temperatures the thermal check accepts (maxon's motors are rated to 100-155)."""


def _selection(table: Table, base_dir: Path) -> SelectionSpec:
    ambient = table.raw("ambient_temperature", ABSENT)
    if ambient is not ABSENT:
        low, high = AMBIENT_RANGE
        ok = type(ambient) in (int, float) and math.isfinite(ambient) and low <= ambient < high
        if not ok:
            raise table.expect(
                "ambient_temperature",
                f"a temperature in degC from {low:g} to below {high:g}",
                ambient,
            )
    value = ambient if ambient is ABSENT else float(ambient)
    limit = table.integer("max_designs", low=1)
    estimated = table.integer("max_estimated", low=1)
    tolerance = table.number("limit_tolerance", positive=False)
    if tolerance is not ABSENT and tolerance > MAX_LIMIT_TOLERANCE:
        raise table.expect(
            "limit_tolerance", f"a share from 0 to {MAX_LIMIT_TOLERANCE:g}", tolerance
        )
    spec = SelectionSpec(
        **_given(
            ambient_temperature=value,
            max_designs=limit,
            max_estimated=estimated,
            limit_tolerance=tolerance,
        )
    )
    table.close()
    return spec


def _solver(table: Table, base_dir: Path) -> SolverSpec:
    spec = SolverSpec(
        **_given(
            max_iter=table.integer("max_iter", low=1),
            tol=table.number("tol"),
            acceptable_tol=table.number("acceptable_tol"),
            linear_solver=table.text("linear_solver", choices=LINEAR_SOLVERS),
            print_level=table.integer("print_level", low=0, high=12),
            multistart=table.integer("multistart", low=1),
            multistart_points=table.integer("multistart_points", low=0),
            multistart_seed=table.integer("multistart_seed", low=0),
            codesign_solver=table.text("codesign_solver", choices=CODESIGN_SOLVERS),
            codesign_method=table.text("codesign_method", choices=CODESIGN_METHODS),
            fixed_design_solver=table.text("fixed_design_solver", choices=CODESIGN_SOLVERS),
        )
    )
    table.close()
    return spec


def _simulation(table: Table, base_dir: Path) -> SimulationSpec:
    spec = SimulationSpec(
        **_given(
            rate=table.number("rate"),
            position_gain=table.number("position_gain"),
            velocity_gain=table.number("velocity_gain"),
        )
    )
    table.close()
    return spec


_SECTIONS = {
    "robot": _robot,
    "tasks": _tasks,
    "weights": _weights,
    "transcription": _transcription,
    "design": _design,
    "catalogue": _catalogue,
    "selection": _selection,
    "solver": _solver,
    "simulation": _simulation,
}
