"""`codesign-tui new`'s engine: a session written from a vendor's URDF alone.

On the real arms of example-robot-data (a test dependency): the written session loads as it
stands, its payload frame is a leaf link (or the gripper body a locked finger hangs from), the
grippers are locked, every kept motor family's strongest pair holds the worst joint against
gravity and every family left out does not, and the motor-mass bounds reach the heaviest motor
of the kept families. A floating-base robot is refused in one line.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from codesign.errors import RobotModelError
from codesign.model.robot_survey import choose_payload_frame, survey_robot
from sessions.errors import SessionError
from sessions.new_families import family_strengths, worst_joint
from sessions.new_session import new_session, write_new_session
from sessions.runs.inputs import problem_inputs
from sessions.runs.reach_check import session_reach
from sessions.toml_io import load_session
from tests.helpers import example_robot_data_dir

ARMS = {
    # name: (urdf below example-robot-data/robots, payload frame, joints sized, gripper joints)
    "ur3": ("ur_description/urdf/ur3_robot.urdf", "tool0", 6, ()),
    "z1": ("z1_description/urdf/z1.urdf", "gripperStator", 6, ("jointGripper",)),
    "panda": (
        "panda_description/urdf/panda.urdf",
        "panda_hand_tcp",
        7,
        ("panda_finger_joint1", "panda_finger_joint2"),
    ),
}


def robot_urdf(relative: str) -> Path:
    root = example_robot_data_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    return root / relative


@pytest.mark.parametrize("name", sorted(ARMS))
def test_the_survey_picks_the_payload_and_locks_the_grippers(name: str) -> None:
    relative, payload, joints, grippers = ARMS[name]
    survey = survey_robot(robot_urdf(relative))
    assert survey.payload_frame == payload
    assert len(survey.actuated_joints) == joints
    assert survey.gripper_joints == grippers
    assert not set(grippers) & set(survey.actuated_joints)


@pytest.mark.parametrize("name", ["ur3", "z1"])
def test_new_session_loads_and_its_families_hold_the_worst_joint(name: str, tmp_path: Path) -> None:
    relative, payload, joints, _ = ARMS[name]
    path, written = write_new_session(robot_urdf(relative), tmp_path / f"{name}.toml")
    spec = load_session(path)
    assert spec == dataclasses.replace(written.spec, source=path)
    assert spec.robot.payload_frame == payload
    assert spec.tasks.generate is not None and spec.tasks.generate.space == "joint"
    inputs = problem_inputs(spec)
    assert inputs.robot.nv == joints
    assert session_reach(inputs).ok, "the run is not refused before the co-design"
    need = worst_joint(inputs)
    strengths = family_strengths(inputs.catalogue)
    kept = [s for s in strengths if s.group in spec.catalogue.motor_families]
    assert kept and all(s.holds(need) for s in kept)
    assert all(not s.holds(need) for s in strengths if s not in kept)
    heaviest = max(s.motor_masses[1] for s in kept)
    low, high = spec.design.motor_mass_bounds
    assert low == pytest.approx(0.1) and heaviest <= high < heaviest + 0.01 + 1e-9
    text = path.read_text(encoding="utf-8")
    assert f"against gravity at {need.where}" in text.replace("\n# ", " ")
    assert "# payload_frame: a leaf link" in text


def test_a_robot_no_family_holds_gets_a_session_that_says_so(tmp_path: Path) -> None:
    """The Panda's shoulder needs about 63 N·m against gravity, the catalogue's best is 45."""
    written = new_session(robot_urdf(ARMS["panda"][0]), tmp_path / "panda.toml")
    assert written.families == ()
    assert any("out of reach of the catalogue" in warning for warning in written.warnings)
    assert "# no motor family of the catalogue holds the worst joint" in written.text


def test_a_legged_robot_is_refused_in_one_line(tmp_path: Path) -> None:
    with pytest.raises(RobotModelError) as caught:
        write_new_session(robot_urdf("solo_description/robots/solo12.urdf"), tmp_path / "s.toml")
    message, hint = caught.value.message, caught.value.hint
    assert "legged, floating-base robot" in message and "robot.locked_joints = [" in hint
    assert "load_robot" not in hint, "the session's key, not the engine's argument"
    assert "\n" not in message + hint
    assert not (tmp_path / "s.toml").exists()


def test_an_existing_session_is_not_replaced_without_force(tmp_path: Path) -> None:
    target = tmp_path / "ur3.toml"
    target.write_text("keep me", encoding="utf-8")
    with pytest.raises(SessionError, match="already exists"):
        write_new_session(robot_urdf(ARMS["ur3"][0]), target)
    assert target.read_text(encoding="utf-8") == "keep me"
    write_new_session(robot_urdf(ARMS["ur3"][0]), target, overwrite=True)
    assert load_session(target).robot.payload_frame == "tool0"


@pytest.mark.parametrize(
    ("leaves", "chosen"),
    [
        (("panda_leftfinger", "panda_hand_tcp"), "panda_hand_tcp"),
        (("l_gripper_finger_link", "l_gripper_tool_frame"), "l_gripper_tool_frame"),
        (("left_finger", "wrist_3_link", "camera_link"), "wrist_3_link"),
        (("left_finger",), "left_finger"),
    ],
)
def test_the_payload_frame_prefers_a_tool_point_then_a_non_finger(
    leaves: tuple[str, ...], chosen: str
) -> None:
    assert choose_payload_frame(leaves) == chosen
