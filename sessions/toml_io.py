"""Read, migrate, write and atomically save session specs as TOML.

The layout is documented key by key in `sessions/FORMAT.md`. Writing produces a canonical,
commented file (sections in a fixed order, units as trailing comments); comments a user added by
hand are not preserved when a session is saved from the program.
"""

from __future__ import annotations

import dataclasses
import os
import re
import tomllib
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import tomli_w

from codesign.files import FileRefused, read_text_bounded, write_text_atomically
from sessions.errors import SessionError
from sessions.parse import bundled_robot_names, spec_from_dict
from sessions.spec import SCHEMA_VERSION, FileRef, SessionSpec

DEFAULTS_DIR = Path(__file__).parent / "defaults"
"""Folder of the bundled sessions (`arm3_paper.toml`, `arm6_paper.toml`, `quick.toml`)."""
MAX_SESSION_BYTES = 4_000_000
"""The largest session file read, bytes (the bundled ones are under 3 kB; a session listing
thousands of explicit tasks stays well below)."""


def _migrate_0_to_1(data: dict[str, Any]) -> dict[str, Any]:
    """Version 0 kept the robot, weights and task count as flat top-level keys.

    Version 0 layout: `urdf`, `payload_frame`, `payload_mass`, `w_t`, `w_pos`, `n_points`,
    `n_tasks`, `seed` and `max_motor_mass` at the top level; `[solver]` as in version 1.
    """
    moves = {
        "urdf": ("robot", "urdf"),
        "payload_frame": ("robot", "payload_frame"),
        "payload_mass": ("robot", "payload_mass"),
        "w_t": ("weights", "w_t"),
        "w_pos": ("weights", "w_pos"),
        "n_points": ("transcription", "points"),
    }
    result = {key: value for key, value in data.items() if key not in moves}
    for old, (section, key) in moves.items():
        if old in data:
            result.setdefault(section, {})[key] = data[old]
    if "n_tasks" in data or "seed" in data:
        generate = {"count": result.pop("n_tasks", 50), "seed": result.pop("seed", 7)}
        result.setdefault("tasks", {})["generate"] = {**generate, "space": "joint"}
    if "max_motor_mass" in data:
        result.setdefault("design", {})["motor_mass_bounds"] = [
            0.05,
            result.pop("max_motor_mass"),
        ]
    result["schema_version"] = 1
    return result


MIGRATIONS: dict[int, Callable[[dict[str, Any]], dict[str, Any]]] = {0: _migrate_0_to_1}
"""`MIGRATIONS[v]` turns a version-v document into a version v+1 document."""


def migrate(data: dict[str, Any], source: str) -> dict[str, Any]:
    """Bring a parsed document up to `SCHEMA_VERSION` through the `MIGRATIONS` chain.

    Raises:
        SessionError: `schema_version` is missing, not an integer, unknown, or newer than this
            program supports.
    """
    version = data.get("schema_version")
    if version is None:
        raise SessionError(
            f"{source}: schema_version: missing",
            hint=f"add 'schema_version = {SCHEMA_VERSION}' as the first line",
        )
    if type(version) is not int:
        raise SessionError(f"{source}: schema_version: expected an integer, got {version!r}")
    if version > SCHEMA_VERSION:
        raise SessionError(
            f"{source}: schema_version {version} is newer than this codesign-tui reads "
            f"(up to {SCHEMA_VERSION})",
            hint="upgrade codesign-tui",
        )
    while version < SCHEMA_VERSION:
        step = MIGRATIONS.get(version)
        if step is None:
            raise SessionError(
                f"{source}: schema_version {version} is not a known session layout",
                hint=f"set schema_version = {SCHEMA_VERSION} and check the file against FORMAT.md",
            )
        data = step(data)
        version = data["schema_version"]
    return data


def _parse_toml(text: str, source: str) -> dict[str, Any]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        message = str(error)
        found = re.search(r"\(at line (\d+), column (\d+)\)", message)
        where = f"line {found[1]}, column {found[2]}" if found else "end of file"
        reason = re.sub(r"\s*\(at .*\)$", "", message)
        raise SessionError(
            f"{source}: {where}: TOML syntax error: {reason}",
            hint="check the TOML syntax at that spot",
        ) from None


def session_from_text(
    text: str, source_name: str = "<session>", *, base_dir: Path | None = None
) -> SessionSpec:
    """Parse, migrate and validate a session from TOML text.

    Args:
        text: The TOML document.
        source_name: Name used in error messages (usually the file path).
        base_dir: Folder that relative paths resolve against; default: the working directory.

    Raises:
        SessionError: Syntax error, unknown key, wrong type, bad value or missing file.
    """
    data = migrate(_parse_toml(text, source_name), source_name)
    return spec_from_dict(data, source_name, (base_dir or Path.cwd()).absolute())


def load_session(path: str | os.PathLike[str]) -> SessionSpec:
    """Load a session spec from a TOML file.

    Raises:
        SessionError: The file is unreadable or invalid (see `session_from_text`).
    """
    file = Path(path).expanduser().absolute()
    try:
        text = read_text_bounded(file, MAX_SESSION_BYTES)
    except FileNotFoundError:
        raise SessionError(
            f"{file}: session file not found", hint="check the path, or start without one"
        ) from None
    except FileRefused as error:
        raise SessionError(
            f"{file}: session file {error}", hint="check the path: a session is a small .toml file"
        ) from None
    except UnicodeDecodeError as error:
        raise SessionError(f"{file}: session file is not UTF-8 text ({error.reason})") from None
    except OSError as error:
        raise SessionError(f"{file}: cannot read session: {error.strerror or error}") from None
    spec = session_from_text(text, str(file), base_dir=file.parent)
    return dataclasses.replace(spec, source=file)


def default_session(name: str = "arm3_paper") -> SessionSpec:
    """Load a bundled session: `arm3_paper` (the paper's 3-DoF study), `arm6_paper` (its 6-DoF
    arm) or `quick`."""
    path = DEFAULTS_DIR / f"{name}.toml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in DEFAULTS_DIR.glob("*.toml")))
        raise SessionError(f"no bundled session called {name!r}", hint=f"choose one of: {known}")
    return load_session(path)


def save_session(spec: SessionSpec, path: str | os.PathLike[str]) -> None:
    """Write `spec` to `path` atomically (`codesign.files.write_text_atomically`).

    Relative file paths in the spec keep their text when they still resolve to the same file
    from the new folder; otherwise they are rewritten relative to the new folder.

    Raises:
        SessionError: The file cannot be written.
    """
    file = Path(path).expanduser().absolute()
    text = dump_session(spec, base_dir=file.parent)
    try:
        write_text_atomically(file, text)
    except OSError as error:
        raise SessionError(
            f"{file}: cannot save session: {error.strerror or error}",
            hint="check that the folder exists and is writable",
        ) from None


_BARE_KEY = re.compile(r"^[A-Za-z0-9_-]+$")


def _float_text(value: float) -> str:
    """Shortest TOML float text that reads back exactly (1e6, not 1000000.0)."""
    text = repr(value)
    short = f"{value:g}"
    if float(short) == value and len(short) < len(text):
        text = short
    mantissa, marker, exponent = text.partition("e")
    if marker:
        sign = "-" if exponent.startswith("-") else ""
        return f"{mantissa}e{sign}{exponent.lstrip('+-').lstrip('0') or '0'}"
    return text if "." in text else f"{text}.0"


def _value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return _float_text(value)
    if isinstance(value, str):
        return tomli_w.dumps({"v": value}, multiline_strings="\n" in value)[4:].rstrip("\n")
    if isinstance(value, dict):
        items = ", ".join(f"{_key(k)} = {_value(v)}" for k, v in value.items())
        return f"{{ {items} }}" if items else "{}"
    return "[" + ", ".join(_value(item) for item in value) + "]"


def _key(key: str) -> str:
    return key if _BARE_KEY.match(key) else _value(key)


def _line(key: str, value: Any, unit: str = "") -> str:
    text = f"{_key(key)} = {_value(value)}"
    return f"{text}  # {unit}" if unit else text


def _file_text(ref: FileRef | Path, written: str, base_dir: Path | None) -> str:
    """The path text to save: as written, unless it would no longer find the same file."""
    target = ref.path if isinstance(ref, FileRef) else ref
    if base_dir is None or Path(written).expanduser().is_absolute():
        return written
    if Path(os.path.normpath(base_dir / written)) == target:
        return written
    try:
        return os.path.relpath(target, base_dir)
    except ValueError:
        return str(target)


def dump_session(spec: SessionSpec, *, base_dir: Path | None = None) -> str:
    """Render `spec` as canonical TOML text (sections in the documented order, with units).

    Args:
        spec: The session.
        base_dir: Folder the text will be saved in; relative paths are re-expressed against it
            when needed. None: write every path exactly as it was written.
    """
    return "\n".join(_lines(spec, base_dir)) + "\n"


def _lines(spec: SessionSpec, base_dir: Path | None) -> Iterator[str]:
    yield "# codesign-tui session; every key is described in sessions/FORMAT.md"
    yield _line("schema_version", SCHEMA_VERSION)
    yield _line("name", spec.name)
    yield from _robot_lines(spec, base_dir)
    yield from _task_lines(spec)
    w, tr, d = spec.weights, spec.transcription, spec.design
    yield from ("", "[weights]", _line("w_t", w.w_t, "J/s"), _line("w_pos", w.w_pos, "J/m^2"))
    yield from ("", "[transcription]", _line("points", tr.points))
    yield _line("initial_duration", tr.initial_duration, "s")
    yield _line("power_smoothing", tr.power_smoothing, "W")
    yield _line("friction_smoothing", tr.friction_smoothing, "rad/s at the motor")
    yield _line("duration_bounds", tr.duration_bounds, "s")
    yield _line("baseline_accel_fraction", tr.baseline_accel_fraction)
    yield from ("", "[design]", _line("initial_motor_mass", d.initial_motor_mass, "kg"))
    yield _line("initial_gear_ratio", d.initial_gear_ratio)
    yield _line("motor_mass_bounds", d.motor_mass_bounds, "kg")
    yield _line("gear_ratio_bounds", d.gear_ratio_bounds)
    yield _optional("gearhead_mass", d.gearhead_mass, "kg", "derived from the catalogue")
    yield from _catalogue_lines(spec, base_dir)
    yield from ("", "[selection]")
    yield _line("ambient_temperature", spec.selection.ambient_temperature, "degC")
    yield _line("max_designs", spec.selection.max_designs)
    yield _line("max_estimated", spec.selection.max_estimated)
    yield _line("limit_tolerance", spec.selection.limit_tolerance)
    s, sim = spec.solver, spec.simulation
    yield from ("", "[solver]", _line("max_iter", s.max_iter), _line("tol", s.tol))
    yield _line("acceptable_tol", s.acceptable_tol)
    yield _line("linear_solver", s.linear_solver)
    yield _line("print_level", s.print_level)
    yield _line("multistart", s.multistart)
    yield _line("multistart_points", s.multistart_points)
    yield _line("multistart_seed", s.multistart_seed)
    yield _line("codesign_solver", s.codesign_solver)
    yield _line("codesign_method", s.codesign_method)
    yield _line("fixed_design_solver", s.fixed_design_solver)
    yield from ("", "[simulation]", _line("rate", sim.rate, "Hz"))
    yield _line("position_gain", sim.position_gain, "1/s")
    yield _line("velocity_gain", sim.velocity_gain, "1/s")


def _optional(key: str, value: Any, unit: str, absent: str) -> str:
    if value is None:
        return f"# {key} = ...  # absent: {absent}"
    return _line(key, value, unit)


def _robot_lines(spec: SessionSpec, base_dir: Path | None) -> Iterator[str]:
    robot = spec.robot
    urdf = robot.urdf
    if robot.urdf not in bundled_robot_names():
        urdf = _file_text(robot.urdf_path, robot.urdf, base_dir)
    yield from ("", "[robot]", _line("urdf", urdf), _line("payload_frame", robot.payload_frame))
    yield _line("payload_mass", robot.payload_mass, "kg")
    yield _line("actuator_frames", dict(robot.actuator_frames))
    yield _line("locked_joints", robot.locked_joints)
    yield _line("lock_grippers", robot.lock_grippers)
    yield _line("notes", robot.notes)


def _task_lines(spec: SessionSpec) -> Iterator[str]:
    tasks = spec.tasks
    if tasks.generate is not None:
        generate = dataclasses.asdict(tasks.generate)
        yield from ("", "[tasks]", _line("generate", generate))
    if tasks.validation_count or tasks.validation_seed is not None:
        if tasks.generate is None:
            yield from ("", "[tasks]")
        yield _line("validation_count", tasks.validation_count)
        if tasks.validation_seed is not None:
            yield _line("validation_seed", tasks.validation_seed)
    for task in tasks.listed:
        yield from ("", "[[tasks.list]]")
        if task.name is not None:
            yield _line("name", task.name)
        yield _line("start", task.start, "rad")
        if any(task.start_velocity):
            yield _line("start_velocity", task.start_velocity, "rad/s")
        yield _line("target", task.target, "m")
        yield _line("weight", task.weight)


def _catalogue_lines(spec: SessionSpec, base_dir: Path | None) -> Iterator[str]:
    cat = spec.catalogue
    extra = [_file_text(ref, ref.written, base_dir) for ref in cat.extra_files]
    yield from ("", "[catalogue]", _line("motor_families", cat.motor_families))
    yield _line("selection_families", cat.selection_families)
    yield _line("voltages", cat.voltages, "V")
    yield _line("extra_files", extra)
    friction = cat.friction_file
    text = None if friction is None else _file_text(friction, friction.written, base_dir)
    yield _optional("friction_file", text, "", "friction derived from the catalogue")
    yield _line("friction_model", cat.friction_model)
    yield _line("gearhead_mass_model", cat.gearhead_mass_model)
    yield _line("gearhead_torque_model", cat.gearhead_torque_model)
    yield _line("neighbours", cat.neighbours)
