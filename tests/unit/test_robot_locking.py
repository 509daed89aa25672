"""Locking gripper joints (`robot.lock_grippers`) and naming the candidate payload frames."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from codesign.errors import RobotModelError
from codesign.model.grippers import gripper_joints, looks_like_gripper
from codesign.model.robot import RobotModel, load_robot, payload_frame_candidates
from sessions import SessionSpec, default_session, load_session, save_session
from sessions.controller import payload_frames
from sessions.errors import SessionError
from sessions.runs.inputs import load_session_robot
from tests.helpers import DATA_DIR
from tests.robot_matrix import MATRIX_BY_NAME, example_robot_data_dir

ROBOTS_DIR = example_robot_data_dir()
needs_robots = pytest.mark.skipif(ROBOTS_DIR is None, reason="example-robot-data not installed")


def _urdf(name: str) -> Path:
    assert ROBOTS_DIR is not None
    return ROBOTS_DIR / MATRIX_BY_NAME[name].urdf


def _session_spec(urdf: Path, **robot: object) -> SessionSpec:
    spec = default_session("quick")
    changed = dataclasses.replace(spec.robot, urdf=str(urdf), urdf_path=urdf, **robot)
    return dataclasses.replace(spec, robot=changed)


def _session_robot(urdf: Path, **robot: object) -> RobotModel:
    """The robot as a session loads it (its messages name the session's keys)."""
    return load_session_robot(_session_spec(urdf, **robot))


@pytest.mark.parametrize(
    ("name", "gripper"),
    [
        ("panda_finger_joint1", True),
        ("jointGripper", True),
        ("l_gripper_r_finger_joint", True),
        ("jaw", True),
        ("wrist_roll", False),
        ("elbow_flex", False),
        ("shoulder_pan_joint", False),
    ],
)
def test_gripper_names(name: str, gripper: bool) -> None:
    assert looks_like_gripper(name) is gripper


@needs_robots
def test_a_finger_joint_error_suggests_lock_grippers() -> None:
    with pytest.raises(RobotModelError, match='type="prismatic" is not supported') as caught:
        load_robot(_urdf("panda"), payload_frame="panda_hand_tcp")
    assert "load_robot.lock_grippers = True" in caught.value.hint
    with pytest.raises(RobotModelError, match='type="prismatic" is not supported') as caught:
        _session_robot(_urdf("panda"), payload_frame="panda_hand_tcp")
    assert "robot.lock_grippers = true" in caught.value.hint
    assert "load_robot" not in caught.value.hint


def test_another_unsupported_joint_error_suggests_locked_joints() -> None:
    with pytest.raises(RobotModelError) as caught:
        load_robot(DATA_DIR / "urdf" / "prismatic.urdf", payload_frame="fore")
    assert 'add "elbow" to load_robot.locked_joints' in caught.value.hint
    with pytest.raises(RobotModelError) as caught:
        _session_robot(DATA_DIR / "urdf" / "prismatic.urdf", payload_frame="fore")
    assert 'add "elbow" to robot.locked_joints' in caught.value.hint
    assert "lock_grippers" not in caught.value.hint


@needs_robots
def test_lock_grippers_locks_the_fingers_and_only_them() -> None:
    assert gripper_joints(_urdf("so100")) == ("gripper",), "wrist_roll moves link 'gripper'"
    robot = load_robot(_urdf("panda"), payload_frame="panda_hand_tcp", lock_grippers=True)
    assert robot.locked_joints == ("panda_finger_joint1", "panda_finger_joint2")
    assert robot.joint_names == tuple(f"panda_joint{i}" for i in range(1, 8))


@needs_robots
def test_an_unlocked_gripper_joint_gets_a_warning() -> None:
    robot = load_robot(_urdf("z1"), payload_frame="gripperStator")
    assert robot.nv == 7
    assert any("load_robot.lock_grippers = True" in w for w in robot.warnings)
    robot = _session_robot(_urdf("z1"), payload_frame="gripperStator")
    assert any("jointGripper" in w and "robot.lock_grippers = true" in w for w in robot.warnings)
    assert not any("load_robot" in w for w in robot.warnings)


@needs_robots
def test_missing_payload_frame_lists_leaf_links_first_on_one_line() -> None:
    with pytest.raises(RobotModelError, match=r"asked for by load_robot\.payload_frame"):
        load_robot(_urdf("ur5"))
    with pytest.raises(RobotModelError) as caught:
        _session_robot(_urdf("ur5"))
    message = caught.value.message
    assert "no frame named 'payload' (asked for by robot.payload_frame)" in message
    assert "links, leaf links first: ee_link, tool0, " in message
    assert message.endswith(" and 3 more"), "11 links: 8 shown"
    assert "\n" not in message
    assert caught.value.hint.startswith("set robot.payload_frame to one of those links")


def test_payload_frame_candidates_need_no_payload_frame() -> None:
    frames = payload_frame_candidates(DATA_DIR / "urdf" / "valid_two_joint.urdf")
    assert frames == ("fore", "base", "upper")


def test_lock_grippers_session_key_round_trips(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(
        'schema_version = 1\nname = "s"\n[robot]\nurdf = "arm3"\nlock_grippers = true\n',
        encoding="utf-8",
    )
    spec = load_session(path)
    assert spec.robot.lock_grippers is True
    save_session(spec, tmp_path / "again.toml")
    assert "lock_grippers = true" in (tmp_path / "again.toml").read_text(encoding="utf-8")
    assert load_session(tmp_path / "again.toml").robot.lock_grippers is True


def test_lock_grippers_must_be_a_boolean(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(
        'schema_version = 1\nname = "s"\n[robot]\nurdf = "arm3"\nlock_grippers = "yes"\n',
        encoding="utf-8",
    )
    with pytest.raises(SessionError, match=r"robot\.lock_grippers: expected true or false"):
        load_session(path)


FINGER_EDU = "finger_edu_description/robots/finger_edu.urdf"
"""A one-finger robot: every movable joint's name reads like a gripper's."""


@needs_robots
def test_a_robot_whose_joints_all_read_like_a_grippers_gets_no_advice_to_lock_them() -> None:
    assert ROBOTS_DIR is not None
    path = ROBOTS_DIR / FINGER_EDU
    robot = load_robot(path, payload_frame="finger_tip_link")
    assert len(robot.joint_names) == 3
    assert not any("lock_grippers" in warning for warning in robot.warnings), robot.warnings
    with pytest.raises(RobotModelError) as caught:
        load_robot(path, payload_frame="finger_tip_link", lock_grippers=True)
    assert caught.value.hint == "set load_robot.lock_grippers = False"
    with pytest.raises(RobotModelError) as caught:
        _session_robot(path, payload_frame="finger_tip_link", lock_grippers=True)
    assert "robot.lock_grippers = true would lock every movable joint" in caught.value.message
    assert caught.value.hint == "set robot.lock_grippers = false"
    locking = _session_spec(path, payload_frame="finger_tip_link", lock_grippers=True)
    with pytest.raises(RobotModelError) as caught:
        payload_frames(locking)  # the links the app offers: the same check, the same terms
    assert caught.value.hint == "set robot.lock_grippers = false"
