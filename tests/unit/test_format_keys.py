"""Every key in the tables of `sessions/FORMAT.md` does what the table says.

For each documented key: the parser takes a value for it, the spec's default is the documented
default (a `required` key is refused when absent), and changing it changes what the engine
receives. A key without an entry in `ALTERNATIVES` fails, so a newly documented key must be
covered here; a spec field FORMAT.md does not document fails too.
"""

from __future__ import annotations

import copy
import dataclasses
import re
import shutil
import tomllib
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import tomli_w

import sessions
from catalogues.records import Catalogue
from codesign.simulation.closed_loop import SimulationSettings
from codesign.solvers.solve import ProblemSetup
from codesign.studies.multistart import start_designs
from sessions.errors import SessionError
from sessions.runs.inputs import problem_inputs, selection_settings
from sessions.spec import SessionSpec
from sessions.toml_io import dump_session, session_from_text
from tests.helpers import DATA_DIR, example_robot_data_dir

FORMAT = Path(sessions.__file__).parent / "FORMAT.md"
LISTED_TASK = {"start": [0.0, 0.2, -0.3], "target": [0.2, 0.1, 0.4]}

ALTERNATIVES: dict[str, Any] = {
    "name": "renamed",
    "robot.urdf": "arm6",
    "robot.payload_frame": "forearm",
    "robot.payload_mass": 0.5,
    "robot.actuator_frames": {"elbow_pitch": "forearm"},
    "robot.locked_joints": ["elbow_pitch"],
    "robot.lock_grippers": True,
    "robot.notes": "masses from CAD",
    "tasks.generate.count": 3,
    "tasks.generate.seed": 3,
    "tasks.generate.space": "cartesian",
    "tasks.validation_count": 2,
    "tasks.validation_seed": 11,
    "tasks.list[i].start": [0.1, 0.2, -0.3],
    "tasks.list[i].start_velocity": [0.1, 0.0, 0.0],
    "tasks.list[i].target": [0.25, 0.1, 0.4],
    "tasks.list[i].weight": 2.0,
    "tasks.list[i].name": "reach",
    "weights.w_t": 5.0,
    "weights.w_pos": 1e5,
    "transcription.points": 12,
    "transcription.initial_duration": 0.8,
    "transcription.power_smoothing": 2.0,
    "transcription.friction_smoothing": 2.0,
    "transcription.duration_bounds": [0.1, 4.0],
    "transcription.baseline_accel_fraction": 0.5,
    "design.initial_motor_mass": 0.5,
    "design.initial_gear_ratio": 20.0,
    "design.motor_mass_bounds": [0.2, 1.0],
    "design.gear_ratio_bounds": [2.0, 80.0],
    "design.gearhead_mass": 0.1,
    "catalogue.motor_families": ["EC 45 flat"],
    "catalogue.selection_families": ["EC-i"],
    "catalogue.voltages": [24.0, 36.0],
    "catalogue.extra_files": ["user_motors.csv"],
    "catalogue.friction_file": "measured_friction.csv",
    "catalogue.neighbours": 4,
    "catalogue.friction_model": "conservative",
    "catalogue.gearhead_mass_model": "fitted",
    "catalogue.gearhead_torque_model": "none",
    "selection.ambient_temperature": 40.0,
    "selection.max_designs": 1024,
    "selection.max_estimated": 4096,
    "selection.limit_tolerance": 0.5,
    "solver.max_iter": 100,
    "solver.tol": 1e-8,
    "solver.acceptable_tol": 1e-5,
    "solver.linear_solver": "spral",
    "solver.print_level": 5,
    "solver.multistart": 3,
    "solver.multistart_points": 0,
    "solver.multistart_seed": 5,
    "solver.codesign_solver": "ipopt",
    "solver.codesign_method": "decomposed",
    "solver.fixed_design_solver": "ipopt",
    "simulation.rate": 5000.0,
    "simulation.position_gain": 20.0,
    "simulation.velocity_gain": 200.0,
}
"""A valid value other than the default for every documented key."""

RECORDED_ONLY = {"name", "robot.notes"}
"""Keys that only label a run: they reach the stored session text, not the engine."""
NOT_A_SETTING = {"schema_version": "the layout version; migrations are tested in test_session_spec"}
CATALOGUE_FILES = ("user_motors.csv", "measured_friction.csv")
SPEC_ONLY_FIELDS = {"robot.urdf_path"}
"""Spec fields derived from a documented key (the resolved URDF)."""


def _z1_base() -> dict[str, Any]:
    """A robot with a gripper joint, so that locking grippers changes the robot."""
    root = example_robot_data_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    urdf = root / "z1_description" / "urdf" / "z1.urdf"
    return {"robot.urdf": str(urdf), "robot.payload_frame": "gripperStator"}


BASES = {
    "robot.lock_grippers": _z1_base,
    # a [tasks] table needs its tasks: the held-out keys come with a generator
    "tasks.validation_count": lambda: {"tasks.generate.count": 2},
    "tasks.validation_seed": lambda: {"tasks.generate.count": 2, "tasks.validation_count": 1},
}
"""Keys whose change shows only on another baseline than the bundled arm3."""


# -- the documented tables -----------------------------------------------------------------------


def documented_keys() -> dict[str, str]:
    """Dotted key -> the text of its default column, from every key table of FORMAT.md."""
    keys: dict[str, str] = {}
    section: str | None = None
    for line in FORMAT.read_text(encoding="utf-8").splitlines():
        heading = re.fullmatch(r"## (?:Top level|`\[(\w+)\]`)|## .*", line)
        if heading:
            top_level = line == "## Top level"
            section = "" if top_level else heading.group(1)
            continue
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if section is None or len(cells) < 4 or not cells[0].startswith("`"):
            continue
        name = cells[0].strip("`")
        keys[f"{section}.{name}" if section else name] = cells[2]
    return keys


KEYS = documented_keys()


def documented_default(text: str) -> Any:
    """The documented default as a TOML value (None for absent / none)."""
    if text in ("absent", "none"):
        return None
    literal = re.fullmatch(r"`(.+)`", text)
    assert literal, f"unreadable default {text!r} in FORMAT.md"
    return tomllib.loads(f"value = {literal.group(1)}")["value"]


# -- documents and specs -------------------------------------------------------------------------


def base_document(key: str) -> dict[str, Any]:
    document: dict[str, Any] = {"schema_version": 1, "name": "keys", "robot": {"urdf": "arm3"}}
    if key.startswith("tasks.list"):
        document["tasks"] = {"list": [dict(LISTED_TASK)]}
    for other, value in BASES.get(key, dict)().items():
        document = with_value(document, other, value)
    return document


def _slot(document: dict[str, Any], key: str) -> tuple[dict[str, Any], str]:
    """The table holding `key` in `document` (created on the way) and the key's name in it."""
    *path, name = key.replace("list[i]", "list.0").split(".")
    table: Any = document
    for part in path:
        table = table[int(part)] if part.isdigit() else table.setdefault(part, {})
    return table, name


def with_value(document: dict[str, Any], key: str, value: Any) -> dict[str, Any]:
    changed = copy.deepcopy(document)
    table, name = _slot(changed, key)
    table[name] = value
    return changed


def without(document: dict[str, Any], key: str) -> dict[str, Any]:
    changed = copy.deepcopy(document)
    table, name = _slot(changed, key)
    del table[name]
    return changed


def parse(document: dict[str, Any], folder: Path) -> SessionSpec:
    for name in CATALOGUE_FILES:
        shutil.copy(DATA_DIR / "catalogues" / name, folder / name)
    return session_from_text(tomli_w.dumps(document), "keys.toml", base_dir=folder)


def spec_value(spec: SessionSpec, key: str) -> Any:
    """The spec's value for a documented key, as plain TOML-like data."""
    if key == "robot.actuator_frames":
        return spec.robot.actuator_frame_map
    value: Any = spec
    for part in key.replace("list[i]", "listed.0").split("."):
        value = value[int(part)] if part.isdigit() else getattr(value, part)
    return plain(value)


_PLAIN_CATALOGUES: dict[int, tuple[Catalogue, Any]] = {}
"""`plain` of each catalogue seen, by identity: `load_catalogue` hands the same frozen one to
every spec naming the same files, and spelling out its 660 motors and 887 gearheads took 0.3 s
a view (two views a key)."""


def plain(value: Any) -> Any:
    """Dataclasses, arrays and tuples as dicts and lists, so two engine inputs compare with ==.

    A dataclass field left out of its class's `==` (`compare=False`: an index derived from the
    other fields) is left out here too."""
    if isinstance(value, sessions.FileRef):
        return value.written
    if isinstance(value, Catalogue):
        if id(value) not in _PLAIN_CATALOGUES:  # the entry keeps `value` alive: ids stay unique
            _PLAIN_CATALOGUES[id(value)] = (value, _plain_fields(value))
        return _PLAIN_CATALOGUES[id(value)][1]
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return _plain_fields(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, list | tuple):
        return [plain(item) for item in value]
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if value is None or isinstance(value, bool | int | float | str | Path):
        return value
    return type(value).__name__  # Pinocchio's model: its effects show in the robot's fields


def _plain_fields(value: Any) -> dict[str, Any]:
    fields = (f for f in dataclasses.fields(value) if f.compare)
    return {f.name: plain(getattr(value, f.name)) for f in fields}


def engine_view(spec: SessionSpec) -> dict[str, Any]:
    """What the pipeline hands the engine for `spec` (the spec itself left out)."""
    inputs = problem_inputs(spec)
    view = plain(inputs)
    del view["spec"]
    view["selection"] = plain(selection_settings(spec))
    starts = start_designs(inputs.initial_design, inputs.bounds, spec.solver.multistart)
    view["starts"] = plain(starts)
    return dict(view)


# -- the tests -----------------------------------------------------------------------------------


SECTION_CLASSES = {
    "robot": sessions.RobotSpec,
    "tasks": sessions.TasksSpec,
    "weights": sessions.WeightsSpec,
    "transcription": sessions.TranscriptionSpec,
    "design": sessions.DesignSpec,
    "catalogue": sessions.CatalogueSpec,
    "selection": sessions.SelectionSpec,
    "solver": sessions.SolverSpec,
    "simulation": sessions.SimulationSpec,
}


def spec_keys() -> set[str]:
    """The dotted key of every field of the session spec."""
    keys = {"schema_version", "name"}
    for section, cls in SECTION_CLASSES.items():
        keys |= {f"{section}.{f.name}" for f in dataclasses.fields(cls)}
    keys -= {"tasks.listed", "tasks.generate"}
    keys |= {f"tasks.list[i].{f.name}" for f in dataclasses.fields(sessions.ListedTask)}
    keys |= {f"tasks.generate.{f.name}" for f in dataclasses.fields(sessions.GeneratedTasks)}
    return keys - SPEC_ONLY_FIELDS


def test_format_documents_every_spec_field() -> None:
    assert spec_keys() == set(KEYS)


def test_every_documented_key_has_an_alternative_value() -> None:
    missing = set(KEYS) - set(ALTERNATIVES) - set(NOT_A_SETTING)
    assert not missing, f"add an alternative value for {sorted(missing)} to ALTERNATIVES"
    stale = set(ALTERNATIVES) - set(KEYS) - {"robot.lock_grippers"}
    assert not stale, f"{sorted(stale)} are no longer documented in FORMAT.md"
    assert len(KEYS) >= 40, "the key tables of FORMAT.md were not read"


@pytest.mark.parametrize("key", sorted(KEYS))
def test_default_is_the_documented_one(key: str, tmp_path: Path) -> None:
    base = base_document(key)
    if KEYS[key] == "required":
        with pytest.raises(SessionError, match=re.escape(key.replace("[i]", "[0]"))):
            parse(without(base, key), tmp_path)
        return
    spec = parse(base, tmp_path)
    if KEYS[key] == "zeros":
        assert spec_value(spec, key) == [0.0] * len(LISTED_TASK["start"])
    else:
        assert spec_value(spec, key) == documented_default(KEYS[key])


@pytest.mark.parametrize("key", sorted({*KEYS, "robot.lock_grippers"} - set(NOT_A_SETTING)))
def test_changing_a_key_changes_what_the_engine_receives(key: str, tmp_path: Path) -> None:
    if key not in KEYS:
        pytest.skip(f"{key} is not documented in FORMAT.md yet")
    base = base_document(key)
    changed = with_value(base, key, ALTERNATIVES[key])
    spec, base_spec = parse(changed, tmp_path), parse(base, tmp_path)
    assert spec_value(spec, key) == ALTERNATIVES[key], "the parser must take the value as given"
    if key in RECORDED_ONLY:
        assert dump_session(spec) != dump_session(base_spec)
        assert engine_view(spec) == engine_view(base_spec)
    else:
        assert engine_view(spec) != engine_view(base_spec)


def test_an_engine_default_is_the_session_default(tmp_path: Path) -> None:
    """The engine's own dataclass defaults agree with a session that sets nothing."""
    spec = parse(base_document(""), tmp_path)
    inputs = problem_inputs(spec)
    assert inputs.setup == ProblemSetup()
    assert inputs.simulation == SimulationSettings()
