"""The session controller without a UI: edits, robot swaps, catalogue, save and open, runs."""

from __future__ import annotations

import dataclasses
import threading
from pathlib import Path

import pytest

from codesign.errors import CatalogueError, CodesignError, TaskError
from sessions import (
    FileRef,
    GeneratedTasks,
    ListedTask,
    RunStatus,
    load_session,
    save_session,
    store_path_for,
    with_overrides,
)
from sessions.controller import Opened, SessionController, expanded_tasks, new_task
from sessions.errors import SessionError
from sessions.runs.child import ChildProcessRunner
from sessions.runs.pipeline import PipelineOutcome, StageFinished, StageStarted
from sessions.runs.studies import StudyKind
from sessions.toml_io import DEFAULTS_DIR
from tests.tui.fake_runner import FakeRunner

DATA = Path(__file__).parent.parent / "data"
TWO_JOINT_URDF = DATA / "urdf" / "valid_two_joint.urdf"


@pytest.fixture
def quick_file(tmp_path: Path) -> Path:
    """The bundled quick session (arm3, two generated tasks), saved in a temporary folder."""
    path = tmp_path / "quick.toml"
    save_session(with_overrides(load_session(DEFAULTS_DIR / "quick.toml"), tasks=2), path)
    return path


def controller_for(path: Path, runner: FakeRunner | None = None) -> SessionController:
    return SessionController(load_session(path), path, runner=runner or FakeRunner())


def test_a_new_session_is_clean_and_its_robot_is_loaded(quick_file: Path) -> None:
    controller = controller_for(quick_file)
    assert not controller.dirty
    assert controller.robot is not None and controller.robot.nv == 3
    assert controller.robot_error is None
    assert controller.store_path == store_path_for(quick_file)


def test_every_edit_marks_the_session_dirty_and_saving_clears_it(
    quick_file: Path, tmp_path: Path
) -> None:
    controller = controller_for(quick_file)
    edits = [
        lambda: controller.duplicate_task(0),
        lambda: controller.delete_task(0),
        lambda: controller.add_task(ListedTask((0.0,) * 3, (0.0,) * 3, (0.1, 0.0, 0.3))),
        lambda: controller.generate_tasks(GeneratedTasks(count=3, seed=5)),
        lambda: controller.edit_settings(with_overrides(controller.spec, w_t=2.0)),
        lambda: controller.set_payload_frame("payload"),
    ]
    for edit in edits:
        controller.save(quick_file)
        assert not controller.dirty
        edit()
        assert controller.dirty, edit
    copy = controller.save(tmp_path / "copy.toml")
    assert copy == tmp_path / "copy.toml"
    assert controller.path == copy and not controller.dirty
    saved = load_session(copy)
    assert saved.weights.w_t == 2.0
    assert saved.tasks.generate == GeneratedTasks(count=3, seed=5)


def test_editing_a_generated_task_lists_them_all(quick_file: Path) -> None:
    controller = controller_for(quick_file)
    generated = controller.spec.tasks
    assert generated.listed == () and generated.count == 2
    edited = ListedTask((0.1,) * 3, (0.0,) * 3, (0.2, 0.0, 0.3), weight=2.0)
    controller.replace_task(1, edited)
    tasks = controller.spec.tasks
    assert tasks.generate is None and len(tasks.listed) == 2
    assert tasks.listed[1] is edited and tasks.listed[0].name == "task 1"


def test_the_only_task_cannot_be_deleted(quick_file: Path) -> None:
    controller = controller_for(quick_file)
    controller.delete_task(0)  # lists the generated tasks, one is left
    assert controller.spec.tasks.count == 1
    with pytest.raises(SessionError, match="at least one task"):
        controller.delete_task(0)
    assert controller.spec.tasks.count == 1


def test_swapping_the_robot_adapts_the_session(tmp_path: Path) -> None:
    spec = load_session(DATA / "sessions" / "explicit_tasks.toml")
    controller = SessionController(spec, None, runner=FakeRunner())
    assert controller.spec.robot.actuator_frames and controller.spec.tasks.listed
    opened = controller.open(TWO_JOINT_URDF)
    assert opened is Opened.ROBOT and controller.dirty
    adapted = controller.spec
    assert adapted.robot.urdf_path == TWO_JOINT_URDF.absolute()
    assert adapted.robot.actuator_frames == () and adapted.robot.locked_joints == ()
    assert adapted.tasks.listed == ()
    assert adapted.tasks.generate == spec.tasks.generate, "generated tasks are kept"
    assert adapted.design.initial_motor_mass == 0.4, "per-joint values become one for all"
    assert adapted.design.initial_gear_ratio == 30
    assert adapted.weights == spec.weights and adapted.solver == spec.solver
    # The two-joint URDF has no link "payload": the first candidate (a leaf link) takes it.
    assert controller.robot_error is None
    assert controller.robot is not None and controller.robot.nv == 2
    assert adapted.robot.payload_frame == "fore" == controller.robot.payload_anchor.name
    assert controller.robot_note is not None and "'fore'" in controller.robot_note
    controller.set_payload_frame("upper")
    assert controller.robot is not None and controller.robot.payload_anchor.name == "upper"


@pytest.mark.parametrize("broken", ["malformed.urdf", "floating.urdf", "missing_link.urdf"])
def test_a_failed_robot_load_leaves_the_session_as_it_was(quick_file: Path, broken: str) -> None:
    controller = controller_for(quick_file)
    assert controller.robot is not None
    controller.add_task(new_task(controller.robot, controller.spec.tasks))
    before_spec, before_robot = controller.spec, controller.robot
    with pytest.raises(CodesignError):
        controller.open(DATA / "urdf" / broken)
    assert controller.spec is before_spec and controller.robot is before_robot
    assert controller.robot_error is None and controller.dirty  # the added task is still unsaved
    saved = controller.save(quick_file)
    assert load_session(saved).robot.urdf == before_spec.robot.urdf


def test_a_robot_swap_without_generated_tasks_generates_ten(quick_file: Path) -> None:
    controller = controller_for(quick_file)
    controller.delete_task(0)  # now one listed task, no generator
    assert controller.spec.tasks.generate is None
    controller.swap_robot(TWO_JOINT_URDF)
    assert controller.spec.tasks == dataclasses.replace(
        controller.spec.tasks, listed=(), generate=GeneratedTasks(10)
    )


def _with_extra_files(path: Path, *files: Path) -> SessionController:
    spec = load_session(path)
    refs = tuple(FileRef(str(file), file) for file in files)
    spec = dataclasses.replace(
        spec, catalogue=dataclasses.replace(spec.catalogue, extra_files=refs)
    )
    return SessionController(spec, path, runner=FakeRunner())


def test_the_catalogue_includes_the_sessions_extra_files(quick_file: Path) -> None:
    bundled = controller_for(quick_file).catalogue()
    extended = _with_extra_files(quick_file, DATA / "catalogues" / "user_motors.csv").catalogue()
    added = {m.part_number for m in extended.motors} - {m.part_number for m in bundled.motors}
    assert added and all(part.startswith("TEST-") for part in added)


def test_a_bad_catalogue_file_raises_naming_it(quick_file: Path) -> None:
    bad = DATA / "catalogues" / "motors_negative_mass.csv"
    controller = _with_extra_files(quick_file, bad)
    with pytest.raises(CatalogueError, match=r"motors_negative_mass\.csv"):
        controller.catalogue()


def test_recalling_a_run_keeps_the_file_and_marks_dirty(quick_file: Path) -> None:
    controller = controller_for(quick_file)
    text = quick_file.read_text(encoding="utf-8").replace("w_t = 10.0", "w_t = 3.0")
    assert "w_t = 3.0" in text
    controller.recall(text, 7)
    assert controller.spec.weights.w_t == 3.0
    assert controller.path == quick_file and controller.dirty
    with pytest.raises(SessionError, match="run 7"):
        controller.recall("not = [toml", 7)


def test_opening_a_session_replaces_the_current_one(quick_file: Path) -> None:
    controller = SessionController(
        load_session(DATA / "sessions" / "explicit_tasks.toml"), None, runner=FakeRunner()
    )
    controller.add_task(ListedTask((0.0,), (0.0,), (0.0, 0.0, 0.4)))
    assert controller.open(quick_file) is Opened.SESSION
    assert controller.spec.name == "arm3-quick" and controller.path == quick_file
    assert not controller.dirty


def test_a_run_goes_through_the_runner_and_can_be_cancelled(quick_file: Path) -> None:
    runner = FakeRunner(hold=True)
    controller = controller_for(quick_file, runner)
    job = controller.start_run(skip=())
    assert controller.running and job.store_path == controller.store_path
    with pytest.raises(SessionError, match="already going on"):
        controller.start_run(skip=())
    events: list[object] = []
    outcomes: list[PipelineOutcome] = []
    worker = threading.Thread(target=lambda: outcomes.append(job.execute(events.append)))
    worker.start()
    assert runner.started.wait(30)
    controller.duplicate_task(0)  # an edit during the run does not reach it
    assert controller.cancel_run()
    worker.join(30)
    assert outcomes[0].status is RunStatus.CANCELLED
    assert [type(event) for event in events] == [StageStarted, StageFinished]
    assert runner.runs == [job.spec] and job.spec.tasks.count == 2
    assert not controller.running and not controller.cancel_run()


def test_a_run_too_large_is_refused_before_the_runner(quick_file: Path) -> None:
    runner = FakeRunner()
    controller = controller_for(quick_file, runner)
    controller.edit_settings(with_overrides(controller.spec, points=400_000))
    with pytest.raises(TaskError, match="problem too large"):
        controller.start_run(skip=())
    assert not controller.running and runner.runs == []


def test_a_study_goes_through_the_runner_and_can_be_cancelled(quick_file: Path) -> None:
    runner = FakeRunner(hold=True)
    controller = controller_for(quick_file, runner)
    job = controller.start_study(StudyKind.W_T, (1.0, 10.0, 100.0))
    assert job.total == 3 and job.joint_names == controller.robot.joint_names
    assert controller.studying and not controller.running
    worker = threading.Thread(target=lambda: job.execute(lambda *point: None))
    worker.start()
    assert runner.started.wait(30)
    controller.stop()
    worker.join(30)
    assert not worker.is_alive() and not controller.studying
    assert controller.start_study(StudyKind.SINGLE, None).total is None


def test_the_child_runner_reports_bad_input_as_the_engines_error(quick_file: Path) -> None:
    spec = load_session(quick_file)
    bounds = dataclasses.replace(spec.design, motor_mass_bounds=(0.001, 1.0))
    with pytest.raises(TaskError, match="motor_mass_bounds") as raised:
        ChildProcessRunner().run_pipeline(
            dataclasses.replace(spec, design=bounds),
            store_path=None,
            skip=(),
            on_event=lambda event: None,
            cancel=lambda: False,
        )
    assert raised.value.hint, "the hint crosses the process boundary too"


def test_an_added_task_never_repeats_a_name(quick_file: Path) -> None:
    """Two generated tasks (task 1, task 2); the added task would be "task 3", which the
    generated ones become once one task is listed before them."""
    controller = controller_for(quick_file)
    assert controller.robot is not None
    for _ in range(3):
        proposed = new_task(controller.robot, controller.spec.tasks)
        controller.add_task(proposed)
        assert controller.spec.tasks.listed[-1].name == proposed.name, "the proposed name stays"
        names = [task.name for task in expanded_tasks(controller.spec.tasks, controller.robot)]
        assert len(names) == len(set(names)), names
