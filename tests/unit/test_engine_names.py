"""The engine names its own fields; a session's errors name the session keys that set them."""

from __future__ import annotations

import ast
import dataclasses
import re
from pathlib import Path

import pytest

import codesign
import sessions
from catalogues.errors import CatalogueError
from catalogues.loading import load_catalogue
from codesign.errors import EnvironmentProblem, TaskError
from codesign.model.design import Design, DesignBounds, actuation_from_catalogue
from codesign.ocp.setup import ProblemSetup
from codesign.ocp.size import ProblemSize, check_size
from codesign.ocp.transcription import Transcription
from codesign.studies.flags import design_flags
from codesign.studies.multistart import MultistartSettings
from sessions import default_session
from sessions.controller import check_settings
from sessions.engine_names import (
    CLI_OPTIONS,
    SESSION_KEYS,
    SIZE_KNOBS,
    session_terms,
    session_text,
)
from sessions.runs.inputs import problem_inputs
from sessions.runs.report import design_warning_rows
from sessions.runs.session_catalogue import session_catalogue
from sessions.spec import SessionSpec


def test_the_engine_speaks_its_own_field_names() -> None:
    with pytest.raises(TaskError, match=r"^ProblemSetup\.payload_mass must be >= 0 kg"):
        ProblemSetup(payload_mass=-1.0).validate()
    with pytest.raises(TaskError, match=r"^MultistartSettings\.starts must be >= 1"):
        MultistartSettings(starts=0).validate()


def test_a_session_names_its_keys_for_the_same_errors() -> None:
    spec = default_session("quick")
    light = dataclasses.replace(spec, robot=dataclasses.replace(spec.robot, payload_mass=-1.0))
    with pytest.raises(TaskError, match=r"^robot\.payload_mass must be >= 0 kg, got -1") as bad:
        problem_inputs(light)
    assert "ProblemSetup" not in str(bad.value)
    once = dataclasses.replace(spec, solver=dataclasses.replace(spec.solver, multistart=0))
    with pytest.raises(TaskError, match=r"^solver\.multistart must be >= 1, got 0"):
        problem_inputs(once)


def test_session_terms_renames_message_and_hint_and_keeps_the_rest() -> None:
    error = TaskError(
        "MultistartSettings.screen_points must be 0 or >= 3, got 2",
        hint="or set MultistartSettings.starts to 1",
    )
    renamed = session_terms(error)
    assert type(renamed) is TaskError and renamed is not error
    assert renamed.message == "solver.multistart_points must be 0 or >= 3, got 2"
    assert renamed.hint == "or set solver.multistart to 1"
    assert str(renamed) == f"{renamed.message} ({renamed.hint})"
    plain = TaskError("nothing to rename")
    assert session_terms(plain) is plain
    assert all("." in engine and "." in key for engine, key in SESSION_KEYS.items())


def test_the_size_advice_names_the_cli_options_in_a_session() -> None:
    huge = ProblemSize(tasks=5000, points=35, joints=3)
    with pytest.raises(TaskError) as raised:
        check_size(huge, available=1e9, knobs=SIZE_KNOBS)
    assert "--tasks/tasks.generate.count" in raised.value.hint


def test_the_worker_pool_messages_name_the_cli_options_in_a_session() -> None:
    missing = EnvironmentProblem(
        "WorkerPool(cluster=...) needs dask.distributed, which is not installed",
        hint="pip install 'codesign-tui[cluster]'",
    )
    assert session_terms(missing).message == (
        "--cluster needs dask.distributed, which is not installed"
    )
    died = EnvironmentProblem("a worker process died", hint="rerun with WorkerPool(workers=1)")
    assert session_terms(died).hint == "rerun with --workers 1"
    assert set(CLI_OPTIONS.values()) == {"--cluster", "--workers 1"}


def _with(spec: SessionSpec, section: str, **fields: object) -> SessionSpec:
    changed = dataclasses.replace(getattr(spec, section), **fields)
    return dataclasses.replace(spec, **{section: changed})


def test_design_and_transcription_errors_name_engine_fields_and_session_keys() -> None:
    with pytest.raises(TaskError, match=r"^DesignBounds\.motor_mass \[1\.0, 0\.2\] must"):
        DesignBounds(motor_mass=(1.0, 0.2)).validate()
    with pytest.raises(TaskError, match=r"^CodesignProblem\.initial_design\.motor_mass \[2\.0"):
        DesignBounds().validate(Design.uniform(3, 2.0, 15.0))
    with pytest.raises(TaskError, match=r"^Transcription\.points must be >= 3, got 2"):
        Transcription(points=2).validate()
    spec = default_session("quick")
    inverted = _with(spec, "design", motor_mass_bounds=(1.0, 0.2))
    with pytest.raises(TaskError, match=r"^design\.motor_mass_bounds \[1\.0, 0\.2\] must"):
        problem_inputs(inverted)
    outside = _with(spec, "design", initial_motor_mass=2.0)
    with pytest.raises(TaskError, match=r"^design\.initial_motor_mass \[2\.0, 2\.0, 2\.0\] lies"):
        problem_inputs(outside)
    with pytest.raises(TaskError, match=r"^transcription\.points must be >= 3, got 2"):
        check_settings(_with(spec, "transcription", points=2), 3)


def test_the_gearhead_mass_is_the_engines_argument_and_the_sessions_design_key() -> None:
    catalogue = load_catalogue()
    with pytest.raises(CatalogueError) as engine:
        actuation_from_catalogue(catalogue, gearhead_mass=0.2, gearhead_mass_model="fitted")
    assert engine.value.hint.startswith("remove actuation_from_catalogue.gearhead_mass, ")
    spec = _with(default_session("quick"), "catalogue", gearhead_mass_model="fitted")
    with pytest.raises(CatalogueError) as session:
        session_catalogue(_with(spec, "design", gearhead_mass=0.2))
    assert session.value.hint.startswith("remove design.gearhead_mass, ")


def test_a_design_flag_names_the_bounds_field_and_the_report_the_session_key() -> None:
    inputs = problem_inputs(default_session("quick"))
    at_bound = Design.uniform(3, inputs.bounds.motor_mass[1], 15.0)
    flags = design_flags(at_bound, inputs.bounds, inputs.actuation, inputs.robot.joint_names)
    flags = [flag for flag in flags if flag.kind == "at_upper_bound"]
    assert len(flags) == 3 and all("(DesignBounds.motor_mass)" in flag.message for flag in flags)
    rows = design_warning_rows(flags)
    assert all("(design.motor_mass_bounds)" in row["message"] for row in rows)


def test_session_text_renames_whole_names_only() -> None:
    text = "set load_robot.lock_grippers = True, or add 'a' to load_robot.locked_joints"
    assert session_text(text) == "set robot.lock_grippers = true, or add 'a' to robot.locked_joints"
    assert session_text("load_robot.actuator_frames.elbow") == "robot.actuator_frames.elbow"
    assert session_text("use random_tasks.space = 'joint'") == "use tasks.generate.space = 'joint'"
    assert session_text("DesignBounds.motor_mass_x, x.DesignBounds.motor_mass") == (
        "DesignBounds.motor_mass_x, x.DesignBounds.motor_mass"
    )


FORMAT = Path(sessions.__file__).parent / "FORMAT.md"
SECTIONS = ("robot", "tasks", "weights", "transcription", "design", "catalogue", "selection")
SECTIONS += ("solver", "simulation")


def _session_keys() -> set[str]:
    """Every dotted key FORMAT.md's section tables document (`robot.payload_frame`, ...)."""
    keys, section = set(), None
    for line in FORMAT.read_text(encoding="utf-8").splitlines():
        if line.startswith("## "):
            heading = re.fullmatch(r"## `\[(\w+)\]`", line)
            section = heading.group(1) if heading else None
        elif section and (row := re.match(r"\| `([\w.]+)(\[i\])?[\w.]*` \|", line)):
            keys.add(f"{section}.{row.group(1)}")
    return keys


def _message_strings(tree: ast.Module) -> list[tuple[int, str]]:
    """The string literals of a module that are not docstrings, an f-string's fields as {}."""
    documenting = {
        id(node.value)
        for node in ast.walk(tree)
        if isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
    }
    found: list[tuple[int, str]] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.JoinedStr):
            documenting.update(id(value) for value in node.values)
            text = "".join(v.value if isinstance(v, ast.Constant) else "{}" for v in node.values)
            found.append((node.lineno, str(text)))
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            if id(node) not in documenting:
                found.append((node.lineno, node.value))
    return found


def test_no_engine_message_names_a_session_key() -> None:
    keys = _session_keys()
    assert {"robot.lock_grippers", "design.motor_mass_bounds", "tasks.generate.space"} <= keys
    names = "|".join(re.escape(key) for key in sorted(keys, key=len, reverse=True))
    session_key = re.compile(rf"(?<![\w.])({names}|(?:{'|'.join(SECTIONS)})\.{{}})(?!\w)")
    engine = Path(codesign.__file__).parent
    named = [
        f"{path.relative_to(engine.parent)}:{line}: {text!r}"
        for path in sorted(engine.rglob("*.py"))
        for line, text in _message_strings(ast.parse(path.read_text(encoding="utf-8")))
        if session_key.search(text)
    ]
    assert not named, "name the engine's field and map it in SESSION_KEYS:\n" + "\n".join(named)


def test_every_engine_name_mapped_is_used_and_maps_to_a_documented_key() -> None:
    keys = _session_keys()
    engine = Path(codesign.__file__).parent
    source = "\n".join(path.read_text(encoding="utf-8") for path in engine.rglob("*.py"))
    for name, key in SESSION_KEYS.items():
        field = name.split(" = ")[0]
        formatted = field.rsplit(".", 1)[0] + ".{"  # f"DesignBounds.{field} ..."
        assert field in source or formatted in source, f"{name} is named by no engine message"
        assert key.split(" = ")[0] in keys, f"{key} is not a key of sessions/FORMAT.md"
