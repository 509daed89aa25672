"""The example robots shipped in the package (arm3, arm6): names and files, without Pinocchio.

Sessions resolve `robot.urdf = "arm3"` through here, so reading a session file does not import
the numeric robot model.
"""

from __future__ import annotations

from pathlib import Path

BUNDLED_ROBOTS_DIR = Path(__file__).parent / "robots"


def bundled_robot_names() -> tuple[str, ...]:
    """Names of the example robots shipped with the package ("arm3", ...)."""
    return tuple(sorted(path.stem for path in BUNDLED_ROBOTS_DIR.glob("*.urdf")))


def resolve_robot_source(source: str | Path) -> Path:
    """Map a bundled example name ("arm3") or a path to the URDF file it names."""
    if isinstance(source, str) and source in bundled_robot_names():
        return BUNDLED_ROBOTS_DIR / f"{source}.urdf"
    return Path(source)
