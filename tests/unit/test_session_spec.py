"""The session spec: TOML loading, validation, migration, canonical saving and overrides."""

from __future__ import annotations

import dataclasses
import os
import pickle
import re
import shutil
from pathlib import Path

import pytest

from sessions import (
    MIGRATIONS,
    GeneratedTasks,
    SessionSpec,
    TasksSpec,
    default_session,
    dump_session,
    load_session,
    per_joint,
    save_session,
    session_from_text,
    with_overrides,
)
from sessions.errors import SessionError
from sessions.toml_io import DEFAULTS_DIR

DATA = Path(__file__).parents[1] / "data" / "sessions"
MINIMAL = 'schema_version = 1\nname = "minimal"\n[robot]\nurdf = "arm3"\n'
SECTION_ORDER = [
    "robot", "tasks", "weights", "transcription", "design", "catalogue", "selection",
    "solver", "simulation",
]  # fmt: skip


def session_with(extra: str) -> str:
    """The minimal session plus some extra TOML lines."""
    return MINIMAL + extra


def test_default_session_has_the_paper_settings() -> None:
    spec = default_session()
    assert spec.robot.urdf == "arm3" and spec.robot.urdf_path.is_file()
    assert spec.tasks.listed == ()
    assert spec.tasks.generate == GeneratedTasks(count=50, seed=7, space="joint")
    assert spec.transcription.points == 35
    assert (spec.weights.w_t, spec.weights.w_pos) == (10.0, 1e6)
    assert spec.robot.payload_mass == 0.25
    assert (spec.design.initial_motor_mass, spec.design.initial_gear_ratio) == (0.8, 15.0)
    assert spec.design.motor_mass_bounds[1] == 1.0


def test_quick_session_is_the_paper_session_cut_down() -> None:
    paper, quick = default_session(), default_session("quick")
    assert quick.tasks.count == 3 and quick.transcription.points == 12
    shrunk = dataclasses.replace(
        paper,
        name=quick.name,
        robot=dataclasses.replace(paper.robot, notes=quick.robot.notes),
        tasks=quick.tasks,
        transcription=dataclasses.replace(paper.transcription, points=12),
        # one start: at 12 points there is no coarser grid to screen the starts on
        solver=dataclasses.replace(paper.solver, multistart=1),
    )
    assert shrunk == quick


def test_arm6_paper_session_is_the_paper_session_on_the_6_dof_arm() -> None:
    paper, arm6 = default_session(), default_session("arm6_paper")
    assert arm6.robot.urdf == "arm6" and arm6.robot.payload_frame == "payload"
    assert arm6.robot == dataclasses.replace(
        paper.robot, urdf="arm6", urdf_path=arm6.robot.urdf_path, notes=arm6.robot.notes
    )
    assert arm6.tasks.count == 10 and arm6.transcription.points == 25
    assert arm6.tasks.generate is not None and arm6.tasks.generate.space == "joint"
    same_but_size = dataclasses.replace(
        arm6,
        name=paper.name,
        robot=paper.robot,
        tasks=paper.tasks,
        source=paper.source,
        transcription=dataclasses.replace(arm6.transcription, points=35),
        solver=dataclasses.replace(arm6.solver, codesign_method=paper.solver.codesign_method),
    )
    assert same_but_size == paper  # the paper's weights, payload, design and bounds
    assert arm6.solver.codesign_method == "decomposed"  # the monolithic chain did not converge
    assert "10 tasks at N_p = 25" in arm6.robot.notes


@pytest.mark.parametrize("name", ["arm3_paper", "arm6_paper", "quick"])
def test_bundled_sessions_are_written_in_canonical_form(name: str) -> None:
    path = DEFAULTS_DIR / f"{name}.toml"
    assert dump_session(load_session(path)) == path.read_text(encoding="utf-8")


def test_unknown_bundled_session_lists_the_known_ones() -> None:
    with pytest.raises(SessionError, match="no bundled session") as caught:
        default_session("nope")
    assert "quick" in caught.value.hint


def test_full_session_reads_every_key() -> None:
    spec = load_session(DATA / "explicit_tasks.toml")
    assert spec.robot.urdf == "robots/pendulum.urdf"
    assert spec.robot.urdf_path == DATA / "robots" / "pendulum.urdf"
    assert spec.robot.actuator_frame_map == {"swing": "base_link", "odd joint": "base_link"}
    assert spec.robot.notes == "Rod mass from CAD.\nPayload is a 100 g sensor."
    first, second = spec.tasks.listed
    assert (first.name, first.start_velocity, first.weight) == ("lift", (0.5,), 2.0)
    assert (second.name, second.start, second.start_velocity) == (None, (-1.0,), (0.0,))
    assert spec.tasks.count == 4 and spec.tasks.generate is not None
    assert spec.tasks.generate.space == "cartesian"
    assert spec.weights.w_t == 3.0 and isinstance(spec.weights.w_t, float)
    assert spec.design.initial_gear_ratio == (30.0,)
    assert spec.catalogue.voltages == (24.0, 36.0) and spec.catalogue.neighbours_per_side == 2
    assert spec.catalogue.friction_file is not None
    assert spec.catalogue.friction_file.path == DATA / "friction.csv"
    assert spec.solver.acceptable_tol == 1e-5 and spec.simulation.rate == 5000.0


def test_missing_sections_take_their_defaults() -> None:
    spec = session_from_text(MINIMAL)
    paper = default_session()
    robot = dataclasses.replace(paper.robot, notes="")
    assert spec == dataclasses.replace(paper, name="minimal", robot=robot)


@pytest.fixture
def data_copy(tmp_path: Path) -> Path:
    """A writable copy of tests/data/sessions."""
    return Path(shutil.copytree(DATA, tmp_path / "sessions"))


@pytest.mark.parametrize("source", ["explicit_tasks.toml", "version0.toml"])
def test_load_save_load_round_trip(data_copy: Path, source: str) -> None:
    original = load_session(data_copy / source)
    target = data_copy / "copy.toml"
    save_session(original, target)
    again = load_session(target)
    assert again == original
    assert again.source == target
    assert dump_session(again, base_dir=data_copy) == target.read_text(encoding="utf-8")
    assert again.robot.urdf == original.robot.urdf


def test_saved_text_is_readable_with_sections_in_order(tmp_path: Path) -> None:
    target = tmp_path / "s.toml"
    save_session(load_session(DATA / "explicit_tasks.toml"), target)
    text = target.read_text(encoding="utf-8")
    headers = re.findall(r"^\[+([a-z.]+)\]+$", text, re.MULTILINE)
    assert list(dict.fromkeys(h.split(".")[0] for h in headers)) == SECTION_ORDER
    assert "payload_mass = 0.1  # kg" in text
    assert 'generate = { count = 2, seed = 11, space = "cartesian" }' in text
    assert '"odd joint" = "base_link"' in text
    assert "w_pos = 100000.0" in text and "tol = 1e-8" in text


def test_saving_elsewhere_keeps_relative_paths_pointing_at_the_same_files(tmp_path: Path) -> None:
    original = load_session(DATA / "explicit_tasks.toml")
    target = tmp_path / "deeper" / "moved.toml"
    target.parent.mkdir()
    save_session(original, target)
    moved = load_session(target)
    assert moved.robot.urdf_path == original.robot.urdf_path
    assert moved.catalogue.extra_files[0].path == original.catalogue.extra_files[0].path
    assert not Path(moved.robot.urdf).is_absolute()
    assert moved.robot.urdf == os.path.relpath(original.robot.urdf_path, target.parent)


def test_save_is_atomic_and_keeps_the_file_mode(tmp_path: Path) -> None:
    target = tmp_path / "s.toml"
    target.write_text("old", encoding="utf-8")
    target.chmod(0o600)
    save_session(default_session("quick"), target)
    assert load_session(target) == default_session("quick")
    assert target.stat().st_mode & 0o777 == 0o600
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.toml"]


def test_save_into_missing_folder_is_a_session_error(tmp_path: Path) -> None:
    with pytest.raises(SessionError, match="cannot save session"):
        save_session(default_session("quick"), tmp_path / "absent" / "s.toml")


def test_unknown_key_names_file_and_key_and_suggests() -> None:
    with pytest.raises(SessionError) as caught:
        load_session(DATA / "unknown_key.toml")
    assert str(DATA / "unknown_key.toml") in caught.value.message
    assert "weights.w_tt: unknown key" in caught.value.message
    assert "w_t" in caught.value.hint


@pytest.mark.parametrize(
    ("extra", "key"),
    [
        ("colour = 1\n", "robot.colour"),
        ("[robot.actuator_frames]\nswing = 3\n", "robot.actuator_frames.swing"),
        ("[tasks]\ngenerate = { count = 2, sed = 1 }\n", "tasks.generate.sed"),
        ("[[tasks.list]]\nstart = [0.0]\ntarget = [0, 0, 1]\ngoal = 1\n", "tasks.list[0].goal"),
        ("[solver]\nmax_iterations = 10\n", "solver.max_iterations"),
        ("[plotting]\nx = 1\n", "plotting"),
    ],
)
def test_unknown_or_misplaced_keys_at_any_level_name_the_dotted_key(extra: str, key: str) -> None:
    with pytest.raises(SessionError, match=re.escape(f"<session>: {key}:")):
        session_from_text(session_with(extra))


@pytest.mark.parametrize(
    ("extra", "key", "expected"),
    [
        ('[transcription]\npoints = "35"\n', "transcription.points", "an integer >= 3"),
        ("[transcription]\npoints = 35.0\n", "transcription.points", "an integer >= 3"),
        ("[transcription]\npoints = 2\n", "transcription.points", "an integer >= 3"),
        ("[robot.x]\n", "robot.x", "unknown key"),
        ("[weights]\nw_pos = true\n", "weights.w_pos", "a finite number > 0"),
        ("[design]\nmotor_mass_bounds = [0.5]\n", "design.motor_mass_bounds", "2 numbers"),
        ("[design]\ngear_ratio_bounds = [50, 10]\n", "design.gear_ratio_bounds", "min < max"),
        ("[design]\ninitial_motor_mass = 1.5\n", "design.initial_motor_mass", "within"),
        ("[design]\ninitial_motor_mass = []\n", "design.initial_motor_mass", "non-empty"),
        ("[tasks]\ngenerate = { space = 'polar' }\n", "tasks.generate.space", "joint, cartesian"),
        ("[tasks]\ngenerate = 5\n", "tasks.generate", "a table"),
        ("[tasks]\n", "tasks.generate", "no tasks"),
        ("[[tasks.list]]\nstart = [0.0]\ntarget = [1, 2]\n", "tasks.list[0].target", "3"),
        ("[[tasks.list]]\ntarget = [1, 2, 3]\n", "tasks.list[0].start", "missing"),
        (
            "[[tasks.list]]\nstart = [0.0, 1]\nstart_velocity = [0]\ntarget = [1, 2, 3]\n",
            "tasks.list[0].start_velocity",
            "2 values",
        ),
        ("[transcription]\ninitial_duration = 9.0\n", "transcription.initial_duration", "within"),
        (
            "[transcription]\nbaseline_accel_fraction = 0.6\n",
            "transcription.baseline_accel_fraction",
            "(0, 0.5]",
        ),
        (
            "[transcription]\nbaseline_accel_fraction = 0\n",
            "transcription.baseline_accel_fraction",
            "> 0",
        ),
        ("[solver]\nlinear_solver = 'ma99'\n", "solver.linear_solver", "mumps"),
        ("[catalogue]\nvoltages = ['24V']\n", "catalogue.voltages", "numbers"),
        ("[catalogue]\nneighbours = 0\n", "catalogue.neighbours", ">= 2"),
        ("[catalogue]\nneighbours = 3\n", "catalogue.neighbours", "an even integer"),
        ("[catalogue]\nfriction_model = 'measured'\n", "catalogue.friction_model", "efficiency"),
        ("[simulation]\nrate = -1\n", "simulation.rate", "> 0"),
    ],
)
def test_wrong_types_and_values_say_what_is_expected(extra: str, key: str, expected: str) -> None:
    with pytest.raises(SessionError) as caught:
        session_from_text(session_with(extra), "my.toml")
    assert caught.value.message.startswith(f"my.toml: {key}: ")
    assert expected in caught.value.message


def test_unknown_top_level_key_is_an_error() -> None:
    with pytest.raises(SessionError, match="<session>: colour: unknown key") as caught:
        session_from_text("colour = 1\n" + MINIMAL)
    assert "robot" in caught.value.hint


def test_name_must_be_a_string() -> None:
    with pytest.raises(SessionError, match="name: expected a string, got an integer"):
        session_from_text(MINIMAL.replace('"minimal"', "3"))


@pytest.mark.parametrize("key", ["w_t", "w_pos"])
@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "0", "0.0", "-1.0"])
def test_weights_must_be_finite_and_positive(key: str, value: str) -> None:
    with pytest.raises(SessionError, match=re.escape(f"weights.{key}: expected a finite number")):
        session_from_text(session_with(f"[weights]\n{key} = {value}\n"))


def test_toml_syntax_error_names_file_and_line() -> None:
    path = DATA / "broken_syntax.toml"
    with pytest.raises(SessionError) as caught:
        load_session(path)
    assert caught.value.message.startswith(f"{path}: line 8, column 7: TOML syntax error")


def test_missing_session_file_is_a_session_error(tmp_path: Path) -> None:
    with pytest.raises(SessionError, match="session file not found"):
        load_session(tmp_path / "nothing.toml")


def test_missing_urdf_names_key_and_resolved_path(tmp_path: Path) -> None:
    text = MINIMAL.replace('"arm3"', '"robots/absent.urdf"')
    with pytest.raises(SessionError) as caught:
        session_from_text(text, "s.toml", base_dir=tmp_path)
    assert f"s.toml: robot.urdf: file not found: {tmp_path / 'robots' / 'absent.urdf'}" == (
        caught.value.message
    )
    assert "arm3" in caught.value.hint


def test_missing_catalogue_file_names_key_and_resolved_path(tmp_path: Path) -> None:
    text = session_with('[catalogue]\nextra_files = ["more.csv"]\n')
    with pytest.raises(SessionError, match=re.escape(f"extra_files: file not found: {tmp_path}")):
        session_from_text(text, base_dir=tmp_path)


@pytest.mark.parametrize(
    ("header", "message"),
    [
        ("", "schema_version: missing"),
        ("schema_version = 2\n", "schema_version 2 is newer"),
        ("schema_version = -1\n", "schema_version -1 is not a known session layout"),
        ('schema_version = "1"\n', "schema_version: expected an integer"),
    ],
)
def test_schema_version_problems_are_clear(header: str, message: str) -> None:
    text = header + MINIMAL.replace("schema_version = 1\n", "")
    with pytest.raises(SessionError, match=re.escape(message)):
        session_from_text(text)


def test_newer_schema_version_says_to_upgrade() -> None:
    with pytest.raises(SessionError) as caught:
        session_from_text(MINIMAL.replace("= 1", "= 7", 1))
    assert caught.value.hint == "upgrade codesign-tui"


def test_version_0_layout_migrates_to_version_1() -> None:
    spec = load_session(DATA / "version0.toml")
    assert spec.name == "old-style" and spec.robot.urdf == "arm3"
    assert spec.robot.payload_mass == 0.3
    assert (spec.weights.w_t, spec.weights.w_pos) == (5.0, 2e6)
    assert spec.transcription.points == 25
    assert spec.tasks == TasksSpec(generate=GeneratedTasks(count=8, seed=3, space="joint"))
    assert spec.design.motor_mass_bounds == (0.05, 0.9)
    assert spec.solver.max_iter == 1000
    assert "schema_version = 1" in dump_session(spec)


def test_migration_table_maps_each_version_to_the_next() -> None:
    migrated = MIGRATIONS[0]({"schema_version": 0, "name": "x", "urdf": "arm3", "w_t": 2.0})
    assert migrated == {
        "schema_version": 1,
        "name": "x",
        "robot": {"urdf": "arm3"},
        "weights": {"w_t": 2.0},
    }


def test_overrides_apply_cli_options() -> None:
    spec = with_overrides(default_session(), tasks=5, points=10, seed=99, w_t=2.5)
    assert spec.tasks.generate == GeneratedTasks(count=5, seed=99, space="joint")
    assert (spec.transcription.points, spec.weights.w_t) == (10, 2.5)
    assert with_overrides(spec) == spec


def test_task_override_keeps_listed_tasks_first() -> None:
    spec = load_session(DATA / "explicit_tasks.toml")
    assert with_overrides(spec, tasks=1).tasks == TasksSpec(
        listed=spec.tasks.listed[:1], generate=None
    )
    grown = with_overrides(spec, tasks=10).tasks
    assert grown.listed == spec.tasks.listed and grown.count == 10
    assert grown.generate is not None and grown.generate.seed == 11


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"tasks": 0}, "--tasks"),
        ({"points": 2}, "--points"),
        ({"w_t": float("nan")}, "--w-t"),
        ({"w_t": -1.0}, "--w-t"),
        ({"tasks": 1, "seed": 3}, "--seed"),
    ],
)
def test_bad_overrides_are_session_errors(overrides: dict[str, float], message: str) -> None:
    spec = load_session(DATA / "explicit_tasks.toml")
    with pytest.raises(SessionError, match=re.escape(message)):
        with_overrides(spec, **overrides)  # type: ignore[arg-type]


def test_per_joint_values_broadcast_or_must_match_the_joint_count() -> None:
    assert per_joint(0.8, 3, "design.initial_motor_mass") == (0.8, 0.8, 0.8)
    assert default_session().design.initial_gear_ratios(2) == (15.0, 15.0)
    with pytest.raises(SessionError, match=r"design.initial_motor_mass: 1 values .* 3 actuated"):
        load_session(DATA / "explicit_tasks.toml").design.initial_motor_masses(3)


def test_spec_is_frozen_and_picklable() -> None:
    spec = load_session(DATA / "explicit_tasks.toml")
    with pytest.raises(dataclasses.FrozenInstanceError):
        spec.name = "other"  # type: ignore[misc]
    assert pickle.loads(pickle.dumps(spec)) == spec
    assert isinstance(spec, SessionSpec) and spec.schema_version == 1
