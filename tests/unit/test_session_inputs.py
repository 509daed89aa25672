"""From a session spec to engine inputs: the bundled defaults and the checks on top of parsing."""

from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import numpy as np
import pytest

from codesign.errors import TaskError
from sessions import default_session, load_session, with_overrides
from sessions.runs.inputs import problem_inputs

DATA = Path(__file__).parent.parent / "data"


def test_default_session_is_the_paper_study() -> None:
    inputs = problem_inputs(default_session())
    assert inputs.robot.joint_names == ("base_yaw", "shoulder_pitch", "elbow_pitch")
    assert inputs.robot.structural_mass == pytest.approx(0.62)
    assert len(inputs.tasks) == 50
    np.testing.assert_allclose(inputs.initial_design.motor_mass, 0.8)
    np.testing.assert_allclose(inputs.initial_design.gear_ratio, 15.0)
    assert inputs.setup.transcription.points == 35
    assert inputs.setup.weights.w_t == 10.0 and inputs.setup.weights.w_pos == 1e6
    assert inputs.setup.payload_mass == 0.25
    assert inputs.warnings == ()


def test_generated_tasks_follow_the_seed() -> None:
    first = problem_inputs(with_overrides(default_session(), tasks=4, seed=3))
    again = problem_inputs(with_overrides(default_session(), tasks=4, seed=3))
    other = problem_inputs(with_overrides(default_session(), tasks=4, seed=4))
    np.testing.assert_array_equal(first.tasks[2].start, again.tasks[2].start)
    assert not np.array_equal(first.tasks[2].start, other.tasks[2].start)


def test_motor_mass_floor_below_the_fitted_range_is_refused() -> None:
    spec = default_session()
    design = dataclasses.replace(spec.design, motor_mass_bounds=(0.05, 1.0))
    with pytest.raises(TaskError, match=r"design\.motor_mass_bounds min 0\.05 kg") as error:
        problem_inputs(dataclasses.replace(spec, design=design))
    assert "raise the lower bound" in error.value.hint


def test_session_with_explicit_tasks_and_a_user_catalogue(tmp_path: Path) -> None:
    shutil.copy(DATA / "catalogues" / "user_motors.csv", tmp_path / "my_motors.csv")
    (tmp_path / "session.toml").write_text(
        """schema_version = 1
name = "explicit"
[robot]
urdf = "arm3"
[tasks]
generate = { count = 1, seed = 2 }
[[tasks.list]]
name = "reach"
start = [0.0, 0.2, -0.3]
target = [0.2, 0.1, 0.4]
weight = 2.0
[catalogue]
extra_files = ["my_motors.csv"]
""",
        encoding="utf-8",
    )
    inputs = problem_inputs(load_session(tmp_path / "session.toml"))
    assert [task.name for task in inputs.tasks] == ["reach", "task 2"]
    assert inputs.tasks[0].weight == 2.0
    np.testing.assert_allclose(
        inputs.robot.payload_position(inputs.tasks[0].end_guess), [0.2, 0.1, 0.4], atol=1e-4
    )
    bundled = problem_inputs(default_session()).catalogue
    assert len(inputs.catalogue.motors) > len(bundled.motors)
