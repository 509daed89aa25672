"""Read a URDF with the line of every element, and collect what is wrong with it, located.

The standard library's expat parser reports where each element starts, so every error and
warning about the file can name its line, element and attribute:
``arm.urdf:42: <joint name="elbow">: <limit> attribute lower="abc" is not a finite number``.
`UrdfChecker` records them while the checks run (`codesign.model.urdf_check`) and raises the
first one in the file as a one-line `RobotModelError`.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from xml.parsers import expat

from codesign.errors import RobotModelError

__all__ = ["UrdfChecker", "describe", "element_name", "read_urdf"]

_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


@dataclass(frozen=True, slots=True)
class _Issue:
    """One error, at the line where the file should be fixed."""

    line: int
    message: str
    hint: str


class UrdfChecker:
    """Collects errors and warnings about one parsed file."""

    def __init__(self, path: Path, root: ET.Element, lines: dict[ET.Element, int]) -> None:
        self.path, self.root, self.lines = path, root, lines
        self.errors: list[_Issue] = []
        self.warnings: list[str] = []

    def _where(self, owner: ET.Element, el: ET.Element | None) -> tuple[int, str]:
        line = self.lines.get(el if el is not None else owner, 0)
        return line, f"{self.path}:{line}: {describe(owner)}"

    def error(self, owner: ET.Element, el: ET.Element | None, text: str, hint: str) -> None:
        """Record an error about `owner`, located at the line of `el` (or of `owner`)."""
        line, where = self._where(owner, el)
        self.errors.append(_Issue(line, f"{where}: {text}", hint))

    def warn(self, owner: ET.Element, el: ET.Element | None, text: str) -> None:
        self.warnings.append(f"{self._where(owner, el)[1]}: {text}")

    def raise_first(self) -> None:
        """Raise the earliest recorded error in the file, if there is one."""
        if not self.errors:
            return
        first = min(self.errors, key=lambda issue: issue.line)
        more = len(self.errors) - 1
        hint = first.hint + (f"; {more} more problem(s) in the file" if more else "")
        raise RobotModelError(first.message, hint=hint)

    def number(self, owner: ET.Element, el: ET.Element, attr: str) -> float | None:
        """The finite number in attribute `attr` of `el`, or None after recording an error."""
        raw = el.get(attr)
        if raw is None:
            self.error(owner, el, f"<{el.tag}> has no attribute {attr}", f'add {attr}="..."')
            return None
        value = float(raw) if _NUMBER.fullmatch(raw.strip()) else math.nan
        if math.isfinite(value):
            return value
        hint = "run xacro first" if "${" in raw else "write a plain decimal number"
        self.error(owner, el, f'<{el.tag}> attribute {attr}="{raw}" is not a finite number', hint)
        return None

    def vector(self, owner: ET.Element, el: ET.Element, attr: str) -> tuple[float, ...] | None:
        """Three finite numbers in attribute `attr` ((0, 0, 0) if absent), or None on error."""
        raw = el.get(attr, "0 0 0")
        parts = raw.split()
        bad = [p for p in parts if not _NUMBER.fullmatch(p) or not math.isfinite(float(p))]
        if len(parts) == 3 and not bad:
            return tuple(float(p) for p in parts)
        problem = f"non-numeric value {bad[0]!r}" if bad else f"{len(parts)} values, expected 3"
        hint = f'write {attr}="x y z" with three plain numbers'
        self.error(owner, el, f'<{el.tag}> attribute {attr}="{raw}" has {problem}', hint)
        return None


def read_urdf(path: Path) -> tuple[ET.Element, dict[ET.Element, int]]:
    """The <robot> root element of the file at `path` and the line where each element starts.

    Raises:
        RobotModelError: The file is missing or unreadable, not XML, or not a <robot> document.
    """
    return _parse(path, _read(path))


def _read(path: Path) -> bytes:
    try:
        return path.read_bytes()
    except FileNotFoundError:
        hint = "check the robot path in the session spec"
        raise RobotModelError(f"robot file not found: {path}", hint=hint) from None
    except OSError as exc:
        hint = "check the path and its permissions"
        raise RobotModelError(f"cannot read robot file {path}: {exc.strerror}", hint=hint) from None


def _parse(path: Path, data: bytes) -> tuple[ET.Element, dict[ET.Element, int]]:
    """Parse a <robot> document with expat, remembering the line where each element starts."""
    builder = ET.TreeBuilder()
    lines: dict[ET.Element, int] = {}
    parser = expat.ParserCreate()

    def start(tag: str, attrs: dict[str, str]) -> None:
        lines[builder.start(tag, attrs)] = parser.CurrentLineNumber

    parser.StartElementHandler = start
    parser.EndElementHandler = builder.end
    parser.CharacterDataHandler = builder.data
    try:
        parser.Parse(data, True)
    except expat.ExpatError as exc:
        where = f"{path}:{exc.lineno}:{exc.offset + 1}"
        message = f"{where}: invalid XML: {expat.ErrorString(exc.code)}"
        raise RobotModelError(message, hint="fix the XML syntax at that position") from None
    root = builder.close()
    if root.tag != "robot":
        message = f"{path}:{lines[root]}: root element is <{root.tag}>, expected <robot>"
        hint = "is this a URDF file? SDF, MJCF and unexpanded xacro are not"
        raise RobotModelError(message, hint=hint)
    return root, lines


def describe(el: ET.Element) -> str:
    name = el.get("name")
    return f'<{el.tag} name="{name}">' if name is not None else f"<{el.tag}>"


def element_name(el: ET.Element) -> str:
    return el.get("name", "")
