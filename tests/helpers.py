"""Test helpers: bundled robots and the real robots of example-robot-data."""

from __future__ import annotations

import sys
from pathlib import Path

from codesign.model.robot import RobotModel, load_robot

DATA_DIR = Path(__file__).parent / "data"


def example_robot_data_dir() -> Path | None:
    """Folder of example-robot-data's robots, if the package is installed."""
    for prefix in (Path(sys.prefix), Path(sys.base_prefix)):
        for candidate in prefix.glob(
            "lib/python3*/site-packages/cmeel.prefix/share/example-robot-data/robots"
        ):
            return candidate
    return None


# (urdf relative to example-robot-data/robots, payload frame, locked joints)
REAL_ROBOTS = {
    "ur5": ("ur_description/urdf/ur5_robot.urdf", "tool0", ()),
    "panda": (
        "panda_description/urdf/panda.urdf",
        "panda_hand",
        ("panda_finger_joint1", "panda_finger_joint2"),
    ),
    "z1": ("z1_description/urdf/z1.urdf", "gripperStator", ("jointGripper",)),
}


def load_test_robot(name: str) -> RobotModel:
    """A bundled robot by name, or one of REAL_ROBOTS (skips when the package is missing)."""
    if name not in REAL_ROBOTS:
        return load_robot(name)
    root = example_robot_data_dir()
    assert root is not None, "example-robot-data (a test dependency) is not installed"
    relative, payload, locked = REAL_ROBOTS[name]
    return load_robot(root / relative, payload_frame=payload, locked_joints=locked)
