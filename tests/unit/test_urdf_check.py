"""URDF validation: one broken file per error case, the normalised XML, and joint order.

Every broken file in tests/data/urdf marks the faulty line with ``<!-- fault -->``; the tests
check that the message is one line naming that file and line, the element and the attribute.
"""

from __future__ import annotations

import importlib.metadata
import math
import sys
import sysconfig
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from codesign.errors import RobotModelError
from codesign.model.urdf_check import CONTINUOUS_RANGE, UNBOUNDED_RATE, UrdfReport, check_urdf
from codesign.model.urdf_inertia import INERTIA_KEYS
from codesign.model.urdf_limbs import name_words

DATA = Path(__file__).parents[1] / "data" / "urdf"
ARM6 = Path(__file__).parents[2] / "codesign" / "model" / "robots" / "arm6.urdf"
ARM6_JOINTS = (
    "base_yaw",
    "shoulder_pitch",
    "elbow_pitch",
    "wrist_roll",
    "wrist_pitch",
    "wrist_yaw",
)
ERD_ROBOTS = "share/example-robot-data/robots"


def _fault_line(name: str) -> int:
    lines = (DATA / name).read_text().splitlines()
    return next(i for i, line in enumerate(lines, start=1) if "<!-- fault -->" in line)


def _error(name: str, **kwargs: object) -> str:
    with pytest.raises(RobotModelError) as caught:
        check_urdf(DATA / name, **kwargs)  # type: ignore[arg-type]
    text = str(caught.value)
    assert "\n" not in text, text
    assert caught.value.hint, "every error says what to do"
    return text


# (file, substrings the message must contain besides "file:line:")
BROKEN = [
    ("malformed.urdf", ["invalid XML", "invalid token"]),
    ("not_robot.urdf", ["root element is <sdf>", "<robot>"]),
    ("duplicate_link.urdf", ['<link name="upper">', "duplicate link name", "line 10"]),
    ("duplicate_joint.urdf", ['<joint name="shoulder">', "duplicate joint name", "line 24"]),
    ("missing_link.urdf", ['<joint name="elbow">', '<child> attribute link="forearm"', "no link"]),
    ("two_parents.urdf", ['<joint name="elbow">', 'link="upper"', 'parent joint "shoulder"']),
    ("two_roots.urdf", ['<link name="tool">', "second root link", '"base"']),
    ("loop.urdf", ['<joint name="j1">', "kinematic loop", "j1 -> j2 -> j1"]),
    ("loop_beside_tree.urdf", ['<joint name="c_to_d">', "c_to_d -> d_to_c -> c_to_d"]),
    ("floating.urdf", ['<joint name="float">', 'type="floating"', "fixed-base robots only"]),
    ("planar.urdf", ['<joint name="shoulder">', 'type="planar"', "fixed-base robots only"]),
    ("prismatic.urdf", ['<joint name="elbow">', 'type="prismatic"', "not supported"]),
    ("revolute_no_limit.urdf", ['<joint name="elbow">', "no <limit>"]),
    ("limit_not_numeric.urdf", ['<joint name="elbow">', '<limit> attribute upper="one"']),
    ("limit_reversed.urdf", ['<joint name="elbow">', 'lower="1.5" is above upper="-1.5"']),
    ("limit_all_zero.urdf", ['<joint name="elbow">', "<limit> is all zeros", "never given"]),
    ("limit_negative_effort.urdf", ['<joint name="elbow">', 'effort="-2" is negative']),
    ("axis_zero.urdf", ['<joint name="elbow">', '<axis> attribute xyz="0 0 0"', "zero vector"]),
    ("axis_not_numeric.urdf", ['<joint name="shoulder">', '<axis> attribute xyz="0 y 0"']),
    ("mass_not_numeric.urdf", ['<link name="fore">', '<mass> attribute value="heavy"']),
    ("mass_negative.urdf", ['<link name="fore">', 'value="-0.5" is negative']),
    ("mass_nan.urdf", ['<link name="fore">', 'value="nan" is not a finite number']),
    ("mass_inf.urdf", ['<link name="fore">', 'value="inf" is not a finite number']),
    ("inertia_not_numeric.urdf", ['<link name="fore">', '<inertia> attribute iyy="${I}"']),
    ("inertia_not_psd.urdf", ['<link name="fore">', "<inertia> is not positive semi-definite"]),
    ("origin_not_numeric.urdf", ['<joint name="elbow">', 'rpy="0 pi 0"', "non-numeric"]),
    ("origin_wrong_count.urdf", ['<joint name="elbow">', 'xyz="0.2 0"', "expected 3"]),
    ("no_actuated.urdf", ['<robot name="tiny">', "no actuated"]),
    ("legs.urdf", ['<robot name="biped">', "legged, floating-base robot", "left_hip, right_hip"]),
]


@pytest.mark.parametrize(("name", "expected"), BROKEN, ids=[case[0] for case in BROKEN])
def test_broken_file_names_file_line_element_and_attribute(name: str, expected: list[str]) -> None:
    text = _error(name)
    assert f"{name}:{_fault_line(name)}:" in text
    for part in expected:
        assert part in text


def test_malformed_xml_gives_line_and_column() -> None:
    text = _error("malformed.urdf")
    assert f"malformed.urdf:{_fault_line('malformed.urdf')}:17:" in text


def test_text_that_is_not_xml() -> None:
    assert "not_xml.urdf:1:1: invalid XML" in _error("not_xml.urdf")


def test_missing_file() -> None:
    with pytest.raises(RobotModelError, match=r"robot file not found: .*nowhere\.urdf"):
        check_urdf(DATA / "nowhere.urdf")


def test_directory_is_not_a_robot_file() -> None:
    with pytest.raises(RobotModelError, match="cannot read robot file"):
        check_urdf(DATA)


def test_error_reports_how_many_more_problems() -> None:
    with pytest.raises(RobotModelError) as caught:
        check_urdf(DATA / "no_actuated.urdf", locked_joints=["nope", "neither"])
    assert "locked joint 'neither' is not in the file" in caught.value.message
    assert "1 more problem(s)" in caught.value.hint


def test_locked_prismatic_joint_is_accepted_and_reported() -> None:
    report = check_urdf(DATA / "prismatic.urdf", locked_joints=["elbow"])
    assert report.actuated_joints == ("shoulder",)
    assert report.locked_joints == ("elbow",)
    assert 'name="elbow" type="fixed"' in report.xml_text


def test_valid_file_report() -> None:
    report = check_urdf(DATA / "valid_two_joint.urdf")
    assert report.robot_name == "tiny"
    assert report.actuated_joints == ("shoulder", "elbow")
    assert report.continuous_joints == frozenset()
    assert report.link_masses == {"base": 0.5, "upper": 0.5, "fore": 0.5}
    assert report.structural_mass == pytest.approx(1.5)
    assert report.warnings == ()


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("no_inertial.urdf", '<link name="fore">: no <inertial>: treated as massless'),
        ("inertia_triangle.urdf", '<link name="fore">: <inertia> principal moments'),
    ],
)
def test_warnings_name_file_line_and_element(name: str, expected: str) -> None:
    report = check_urdf(DATA / name)
    assert len(report.warnings) == 1
    assert f"{name}:{_fault_line(name)}: {expected}" in report.warnings[0]


def test_continuous_joints_become_wide_revolute_joints() -> None:
    report = check_urdf(DATA / "continuous.urdf")
    assert report.continuous_joints == frozenset({"shoulder", "elbow"})
    assert "continuous" not in report.xml_text
    assert any("<limit>" in warning for warning in report.warnings)  # elbow had none
    model = pin.buildModelFromXML(report.xml_text)
    assert model.nq == model.nv == 2
    assert list(model.upperPositionLimit) == [CONTINUOUS_RANGE, CONTINUOUS_RANGE]
    assert model.velocityLimit[0] == 3.0  # the original velocity and effort are kept
    assert model.effortLimit[0] == 10.0


def test_sibling_order_matches_pinocchio() -> None:
    """Pinocchio visits sibling joints by name, not in document order."""
    report = check_urdf(DATA / "branched.urdf")
    assert report.actuated_joints == ("alpha", "alpha_tip", "zeta")
    _assert_matches_pinocchio(report)


def _assert_matches_pinocchio(report: UrdfReport) -> None:
    model = pin.buildModelFromXML(report.xml_text)
    assert tuple(model.names)[1:] == report.actuated_joints
    assert model.nq == model.nv == len(report.actuated_joints)


def test_arm6_is_valid_and_loads_in_pinocchio() -> None:
    report = check_urdf(ARM6)
    assert report.actuated_joints == ARM6_JOINTS
    assert report.warnings == ()
    assert 0.8 < report.structural_mass < 1.2
    _assert_matches_pinocchio(report)
    model = pin.buildModelFromXML(report.xml_text)
    for joint in ARM6_JOINTS:
        assert model.existFrame(f"{joint}_actuator")
        assert model.existFrame(f"{joint}_actuator_joint")
    assert model.existFrame("payload")
    assert all(math.isfinite(v) and v > 0 for v in model.effortLimit)


def test_arm6_actuator_frames_sit_on_the_parent_link_at_the_joint() -> None:
    model = pin.buildModelFromXML(check_urdf(ARM6).xml_text)
    for index, joint in enumerate(ARM6_JOINTS, start=1):
        frame = model.frames[model.getFrameId(f"{joint}_actuator")]
        assert frame.parentJoint == index - 1  # the joint that moves J's parent link
        placement = model.jointPlacements[index]  # J's origin in that same joint frame
        assert frame.placement.isApprox(placement)


def _example_robots_dir() -> Path | None:
    """example-robot-data's robots folder: from the distribution's files, else known prefixes."""
    candidates: list[Path] = []
    try:
        files = importlib.metadata.distribution("example-robot-data").files or []
    except importlib.metadata.PackageNotFoundError:
        files = []
    for file in files:
        located = Path(str(file.locate())).as_posix()  # .../cmeel.prefix/share/example-...
        if ERD_ROBOTS in located:
            candidates.append(Path(located[: located.index(ERD_ROBOTS)]))
            break
    site = Path(sysconfig.get_paths()["purelib"])
    candidates += [site / "cmeel.prefix", Path(sys.prefix)]
    return next((c / ERD_ROBOTS for c in candidates if (c / ERD_ROBOTS).is_dir()), None)


REAL_ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", (), 6),
    "panda": (
        "panda_description/urdf/panda.urdf",
        ("panda_finger_joint1", "panda_finger_joint2"),
        7,
    ),
    "z1": ("z1_description/urdf/z1.urdf", (), 7),
    "z1-no-gripper": ("z1_description/urdf/z1.urdf", ("jointGripper",), 6),
}


@pytest.mark.parametrize("robot", list(REAL_ROBOTS))
def test_joint_order_matches_pinocchio_on_real_robots(robot: str) -> None:
    root = _example_robots_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    relative, locked, n_actuated = REAL_ROBOTS[robot]
    report = check_urdf(root / relative, locked_joints=locked)
    assert len(report.actuated_joints) == n_actuated
    assert report.locked_joints == locked
    _assert_matches_pinocchio(report)


def _inertia_matrix(xml_text: str, link: str) -> np.ndarray:
    el = ET.fromstring(xml_text).find(f"link[@name='{link}']/inertial/inertia")
    assert el is not None
    ixx, ixy, ixz, iyy, iyz, izz = (float(el.get(key, "nan")) for key in INERTIA_KEYS)
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def test_zero_velocity_and_effort_are_read_as_not_given() -> None:
    """CAD exporters write velocity="0" effort="0" for "no limit": a warning each, not an error."""
    report = check_urdf(DATA / "limit_zero_velocity.urdf")
    where = f"limit_zero_velocity.urdf:{_fault_line('limit_zero_velocity.urdf')}"
    velocity, effort = report.warnings
    assert f'{where}: <joint name="elbow">: <limit> velocity="0" read as not given' in velocity
    assert 'write velocity="..." in rad/s' in velocity
    assert f'{where}: <joint name="elbow">: <limit> effort="0" read as not given' in effort
    model = pin.buildModelFromXML(report.xml_text)
    assert model.velocityLimit[1] == UNBOUNDED_RATE  # the motor's rating bounds it instead
    assert model.velocityLimit[0] == 3.0


def test_inertia_rounding_noise_is_clipped_with_a_warning() -> None:
    """A principal moment of -1e-12 kg·m² beside 2e-3 is noise: clipped to PSD, link named."""
    original = _inertia_matrix((DATA / "inertia_noise.urdf").read_text(), "fore")
    assert np.linalg.eigvalsh(original)[0] < -5e-13  # the file really is not PSD
    report = check_urdf(DATA / "inertia_noise.urdf")
    (warning,) = report.warnings
    line = _fault_line("inertia_noise.urdf")
    assert f'inertia_noise.urdf:{line}: <link name="fore">: <inertia> misses positive' in warning
    assert "clipped to the nearest PSD matrix" in warning
    repaired = _inertia_matrix(report.xml_text, "fore")
    assert np.linalg.eigvalsh(repaired)[0] >= -1e-18
    assert np.max(np.abs(repaired - original)) < 1e-12


def test_non_psd_inertia_on_a_link_that_never_moves_is_clipped() -> None:
    """TIAGo's antennas: 1e-6 kg, off-diagonals as large as the moments, welded to the base."""
    report = check_urdf(DATA / "inertia_not_psd_static.urdf")
    (warning,) = report.warnings
    line = _fault_line("inertia_not_psd_static.urdf")
    assert f':{line}: <link name="antenna">: <inertia> is not positive semi-definite' in warning
    assert "on a link that never moves: clipped" in warning
    assert np.linalg.eigvalsh(_inertia_matrix(report.xml_text, "antenna"))[0] >= -1e-20
    assert report.actuated_joints == ("shoulder", "elbow")


def test_non_psd_inertia_on_a_moving_link_stays_an_error() -> None:
    with pytest.raises(RobotModelError, match="not positive semi-definite"):
        check_urdf(DATA / "inertia_not_psd.urdf")


def test_a_legged_robot_names_the_joints_to_lock_for_one_limb() -> None:
    with pytest.raises(RobotModelError) as caught:
        check_urdf(DATA / "legs.urdf")
    assert "fix a base link, or design one limb by locking the rest" in caught.value.hint
    assert 'robot.locked_joints = ["right_hip", "right_knee"]' in caught.value.hint
    report = check_urdf(DATA / "legs.urdf", locked_joints=["right_hip", "right_knee"])
    assert report.actuated_joints == ("left_hip", "left_knee")  # one leg alone is an arm


def test_name_words_split_vendor_joint_names() -> None:
    assert name_words("FL_HAA") == {"fl", "haa"}
    assert name_words("leg_left_1_joint") == {"leg", "left", "joint"}
    assert name_words("LHipYaw_joint") == {"l", "hip", "yaw", "joint"}


def test_solo12_is_refused_as_floating_base() -> None:
    root = _example_robots_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    with pytest.raises(RobotModelError) as caught:
        check_urdf(root / "solo_description/robots/solo12.urdf")
    assert "legged, floating-base robot" in caught.value.message
    assert "FL_HAA, FR_HAA, HL_HAA, HR_HAA" in caught.value.message
    assert '"FR_HAA", "FR_HFE", "FR_KFE", "HL_HAA"' in caught.value.hint


def test_tiago_arm_loads_with_its_antennas_repaired() -> None:
    root = _example_robots_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    path = root / "tiago_description/robots/tiago.urdf"
    movable = [j for j in ET.parse(path).getroot().findall("joint") if j.get("type") != "fixed"]
    locked = [j.get("name", "") for j in movable if not j.get("name", "").startswith("arm_")]
    report = check_urdf(path, locked_joints=locked)
    assert report.actuated_joints == tuple(f"arm_{i}_joint" for i in range(1, 8))
    repaired = [w for w in report.warnings if "never moves: clipped" in w]
    assert len(repaired) == 2
    assert all("base_antenna_" in warning for warning in repaired)
    _assert_matches_pinocchio(report)


def test_double_pendulum_with_zero_rates_loads() -> None:
    root = _example_robots_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    report = check_urdf(root / "double_pendulum_description/urdf/double_pendulum_continuous.urdf")
    assert len(report.actuated_joints) == 2
    assert sum("read as not given" in warning for warning in report.warnings) == 4
