"""The real-robot test matrix: public arms from example-robot-data, loaded through sessions.

example-robot-data 6 installs its URDFs under its cmeel prefix and `import example_robot_data`
fails, so the robots folder is found through the installed distribution's files. Each matrix
robot is written as a session TOML the way a user would write one (absolute URDF path, payload
frame, `lock_grippers`), which the tests and `bench/bench_robot_matrix.py` both load.
"""

from __future__ import annotations

import importlib.metadata
import json
from dataclasses import dataclass
from pathlib import Path

ROBOTS_SUFFIX = "share/example-robot-data/robots"


@dataclass(frozen=True, slots=True)
class MatrixRobot:
    """One public arm of the matrix and the session keys it needs."""

    name: str
    urdf: str
    """Path relative to example-robot-data's robots folder."""
    payload_frame: str
    dof: int
    """Actuated joints once the grippers are locked."""
    locked: tuple[str, ...] = ()
    """Joints `lock_grippers` is expected to lock."""
    continuous: bool = False
    """Whether the arm has a continuous joint."""


MATRIX = (
    MatrixRobot("ur5", "ur_description/urdf/ur5_robot.urdf", "tool0", 6),
    MatrixRobot(
        "panda",
        "panda_description/urdf/panda.urdf",
        "panda_hand_tcp",
        7,
        ("panda_finger_joint1", "panda_finger_joint2"),
    ),
    MatrixRobot("z1", "z1_description/urdf/z1.urdf", "gripperStator", 6, ("jointGripper",)),
    MatrixRobot("so100", "so_arm_description/urdf/so100.urdf", "gripper", 5, ("gripper",)),
    MatrixRobot(
        "kinova-j2s6s200",
        "kinova_description/robots/kinova.urdf",
        "j2s6s200_end_effector",
        6,
        continuous=True,
    ),
    MatrixRobot("xarm7", "xarm_description/urdf/xarm7.urdf", "link_eef", 7),
    MatrixRobot(
        "talos-left-arm",
        "talos_data/robots/talos_left_arm.urdf",
        "gripper_left_base_link",
        6,
        ("gripper_left_joint",),
    ),
)
MATRIX_BY_NAME = {robot.name: robot for robot in MATRIX}


def example_robot_data_dir() -> Path | None:
    """example-robot-data's robots folder, from the installed distribution (None: not installed)."""
    try:
        distribution = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        return None
    for file in distribution.files or ():
        posix = file.as_posix()
        if ROBOTS_SUFFIX in posix:
            prefix = posix[: posix.index(ROBOTS_SUFFIX)]
            folder = Path(str(distribution.locate_file(prefix + ROBOTS_SUFFIX)))
            return folder if folder.is_dir() else None
    return None


def write_matrix_session(
    robot: MatrixRobot,
    folder: Path,
    *,
    robots_dir: Path,
    tasks: int = 2,
    seed: int = 4,
    points: int = 12,
    payload_mass: float = 0.1,
    solver: str = "fatrop",
) -> Path:
    """Write `robot`'s session TOML into `folder`, as a user would, and return its path."""
    text = f"""\
# {robot.name} from example-robot-data
schema_version = 1
name = "{robot.name}"

[robot]
urdf = {json.dumps(str(robots_dir / robot.urdf))}
payload_frame = "{robot.payload_frame}"
payload_mass = {payload_mass!r}
lock_grippers = true

[tasks]
generate = {{ count = {tasks}, seed = {seed} }}

[transcription]
points = {points}

[solver]
codesign_solver = "{solver}"
"""
    path = folder / f"{robot.name}-{solver}.toml"
    path.write_text(text, encoding="utf-8")
    return path
