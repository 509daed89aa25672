"""A session for a robot nobody has set up yet, written from its URDF alone (`codesign-tui new`).

`new_session` surveys the URDF (`codesign.model.robot_survey`: payload frame, grippers and the
joints that do not move the payload locked, a free base refused), keeps the motor families whose
strongest pair holds the worst joint against gravity (`sessions.new_families`), bounds the motor
mass to the kept families' motors, and generates joint-space tasks. The text is the canonical
session (`sessions.toml_io.dump_session`) with comments saying what was chosen and what was left
out; it is loaded back and its problem inputs built before it is returned, so a session this
writes loads and validates as it stands.
"""

from __future__ import annotations

import math
import os
import textwrap
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

from codesign.files import write_text_atomically
from codesign.model.robot_survey import RobotSurvey, survey_robot
from sessions.engine_names import in_session_terms, session_text
from sessions.errors import SessionError
from sessions.new_families import FamilyStrength, JointNeed, family_strengths, worst_joint
from sessions.runs.inputs import ProblemInputs, problem_inputs
from sessions.runs.reach_check import session_reach
from sessions.spec import SessionSpec
from sessions.toml_io import dump_session, session_from_text

NEW_TASKS = 5
"""Generated tasks: enough for a multi-task design, few enough for a first run in minutes."""
NEW_POINTS = 20
"""Collocation points N_p per task for that first run."""
PAYLOAD_MASS = 0.25
"""kg, the paper's payload."""
LOWEST_MOTOR_MASS = 0.1
"""kg, the paper's lower motor-mass bound, raised if a catalogue fit needs it."""
INITIAL_MOTOR_MASS = 0.8
"""kg, the paper's initial motor mass, clipped into the bounds."""
FAMILY_PASSES = 4
"""Most rounds of the gravity check: each round's kept families set the gearhead mass (the
median of their gearheads) and so the next round's worst torque; the UR3 settles in two."""
_WIDTH = 98


@dataclass(frozen=True, slots=True)
class NewSession:
    """A session written for a new robot, and what a user should know about it."""

    text: str
    """The session TOML, with comments."""
    spec: SessionSpec
    """The same session, loaded back."""
    survey: RobotSurvey
    families: tuple[str, ...]
    """Motor family groups kept (empty: none holds the worst joint; the catalogue's default)."""
    warnings: tuple[str, ...]
    """E.g. that the run will be refused because no family holds a joint."""


def new_session(
    urdf: Path, session_path: Path, *, tasks: int = NEW_TASKS, points: int = NEW_POINTS
) -> NewSession:
    """Write the text of a session for the URDF at `urdf`, to be saved at `session_path`.

    Raises:
        RobotModelError: The URDF is invalid or has a free base (one line says what to fix).
        CodesignError: The written session fails to load (a bug: it is checked before return).
    """
    with in_session_terms():
        survey = survey_robot(urdf)
    base_dir = session_path.parent

    def written(families: tuple[str, ...], bounds: tuple[float, float]) -> SessionSpec:
        return _spec(
            survey, base_dir, session_path, tasks=tasks, points=points, families=families,
            bounds=bounds,
        )  # fmt: skip

    spec = written((), (LOWEST_MOTOR_MASS, 1.0))
    inputs = problem_inputs(spec)
    strengths = family_strengths(inputs.catalogue)
    families: tuple[str, ...] | None = None
    for _ in range(FAMILY_PASSES):  # the need moves with the kept families' gearhead mass
        need = worst_joint(inputs)
        kept = tuple(strength for strength in strengths if strength.holds(need))
        if families == tuple(strength.group for strength in kept):
            break
        families = tuple(strength.group for strength in kept)
        bounds = _motor_mass_bounds(kept)
        inputs = problem_inputs(written(families, bounds))
        bounds = _fit_covering(bounds, inputs)
        spec = written(families, bounds)
        inputs = problem_inputs(spec)
    reach = session_reach(inputs)
    warnings = () if reach.ok else (f"{reach.message()}; {session_text(reach.hint())}",)
    comments = _comments(survey, need, strengths, kept, tuple(spec.design.motor_mass_bounds))
    text = _with_comments(dump_session(spec, base_dir=base_dir), comments)
    checked = session_from_text(text, str(session_path), base_dir=base_dir)
    problem_inputs(checked)
    kept_groups = tuple(strength.group for strength in kept)
    survey_warnings = tuple(session_text(warning) for warning in survey.warnings)
    return NewSession(text, checked, survey, kept_groups, (*survey_warnings, *warnings))


def _spec(
    survey: RobotSurvey,
    base_dir: Path,
    session_path: Path,
    *,
    tasks: int,
    points: int,
    families: tuple[str, ...] = (),
    bounds: tuple[float, float] = (LOWEST_MOTOR_MASS, 1.0),
) -> SessionSpec:
    """The session as TOML text a user could have written, parsed (so it is validated)."""
    initial = min(max(INITIAL_MOTOR_MASS, bounds[0]), bounds[1])
    text = "\n".join(
        [
            "schema_version = 1",
            f"name = {_quoted(survey.path.stem)}",
            "[robot]",
            f"urdf = {_quoted(_path_text(survey.path, base_dir))}",
            f"payload_frame = {_quoted(survey.payload_frame)}",
            f"payload_mass = {PAYLOAD_MASS!r}",
            f"locked_joints = [{', '.join(map(_quoted, survey.locked_joints))}]",
            f"lock_grippers = {'true' if survey.gripper_joints else 'false'}",
            f"notes = {_quoted(_notes(survey, tasks, points))}",
            "[tasks]",
            f'generate = {{ count = {tasks}, seed = 7, space = "joint" }}',
            "[transcription]",
            f"points = {points}",
            "[design]",
            f"initial_motor_mass = {initial!r}",
            f"motor_mass_bounds = [{bounds[0]!r}, {bounds[1]!r}]",
            "[catalogue]",
            f"motor_families = [{', '.join(map(_quoted, families))}]",
        ]
    )
    return session_from_text(text + "\n", str(session_path), base_dir=base_dir)


def _notes(survey: RobotSurvey, tasks: int, points: int) -> str:
    joints = len(survey.actuated_joints)
    return (
        f"Written by `codesign-tui new` from {survey.path.name}: {joints} joints sized, payload "
        f"at {survey.payload_frame}. {tasks} joint-space tasks at N_p {points}, a first run in "
        "minutes; raise tasks.generate.count and transcription.points for the study."
    )


def _quoted(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"')
    return f'"{escaped}"'


def _path_text(path: Path, base_dir: Path) -> str:
    """The URDF's path relative to the session's folder when it lies below it, else absolute."""
    resolved, folder = path.resolve(), base_dir.resolve()
    if resolved.is_relative_to(folder):
        return os.path.relpath(resolved, folder)
    return str(resolved)


def _motor_mass_bounds(kept: Iterable[FamilyStrength]) -> tuple[float, float]:
    """The paper's lower bound up to the heaviest motor of the kept families (0.01 kg steps)."""
    heaviest = max((strength.motor_masses[1] for strength in kept), default=1.0)
    return LOWEST_MOTOR_MASS, math.ceil(heaviest * 100.0) / 100.0


def _fit_covering(bounds: tuple[float, float], inputs: ProblemInputs) -> tuple[float, float]:
    """`bounds` with the lower one above every mass where a catalogue fit turns non-positive."""
    lowest = max(
        (f.zero_mass for f in inputs.fits.fits if f.slope > 0.0 and math.isfinite(f.zero_mass)),
        default=0.0,
    )
    low = max(bounds[0], math.ceil(lowest * 100.0 + 1.0) / 100.0)
    return (low, max(bounds[1], low + 0.1))


def _comments(
    survey: RobotSurvey,
    need: JointNeed,
    strengths: tuple[FamilyStrength, ...],
    kept: tuple[FamilyStrength, ...],
    bounds: tuple[float, float],
) -> dict[str, str]:
    """Comment text to put above each key, by the key's line start."""
    comments = {
        "payload_frame =": "payload_frame: a leaf link (past a locked finger, the gripper it hangs "
        "from); the leaf links, the most joints from the "
        f"base first: {', '.join(survey.payload_candidates)}",
        "motor_families =": _family_comment(need, strengths, kept),
        "motor_mass_bounds =": f"motor_mass_bounds: from {bounds[0]:g} kg to the heaviest motor "
        "of those families",
    }
    locked = []
    if survey.unsupported_joints:
        locked.append(
            f"{', '.join(survey.unsupported_joints)} (not revolute: the method sizes revolute "
            "joints only)"
        )
    if survey.off_limb_joints:
        locked.append(f"{', '.join(survey.off_limb_joints)} (they do not move the payload)")
    if locked:
        comments["locked_joints ="] = "locked at zero: " + "; ".join(locked)
    if survey.gripper_joints:
        comments["lock_grippers ="] = f"gripper joints: {', '.join(survey.gripper_joints)}"
    return comments


def _family_comment(
    need: JointNeed, strengths: tuple[FamilyStrength, ...], kept: tuple[FamilyStrength, ...]
) -> str:
    worst = (
        f"{need.joint_name}, {need.torque:.3g} N·m against gravity at {need.where} "
        f"({PAYLOAD_MASS:g} kg payload, lightest motors)"
    )
    weak = [strength.describe() for strength in strengths if strength not in kept]
    if not kept:
        return (
            f"no motor family of the catalogue holds the worst joint, {worst}: the run is "
            f"refused before the co-design; the strongest pair of each: {', '.join(weak)}"
        )
    text = f"the families whose strongest pair holds the worst joint, {worst}: "
    text += ", ".join(strength.describe() for strength in kept)
    if weak:
        text += f"; left out, too weak for {need.joint_name}: {', '.join(weak)}"
    return text


def _with_comments(text: str, comments: dict[str, str]) -> str:
    """`text` with each comment wrapped into `#` lines above the first line it names."""
    lines = []
    for line in text.splitlines():
        for start, comment in comments.items():
            if line.startswith(start):
                wrapped = textwrap.wrap(comment, _WIDTH - 2, break_on_hyphens=False)
                lines.extend(f"# {part}" for part in wrapped)
        lines.append(line)
    return "\n".join(lines) + "\n"


def default_session_path(urdf: Path) -> Path:
    """Where `codesign-tui new ROBOT.urdf` writes without -o: ROBOT.toml in the current folder."""
    return Path.cwd() / f"{Path(urdf).stem}.toml"


def write_new_session(
    urdf: Path, session_path: Path | None = None, *, overwrite: bool = False
) -> tuple[Path, NewSession]:
    """Write a new robot's session (`new_session`) to `session_path`, atomically.

    Raises:
        SessionError: The file exists (and `overwrite` is off) or cannot be written.
        RobotModelError: The URDF is invalid or has a free base.
    """
    path = Path(session_path) if session_path is not None else default_session_path(urdf)
    if path.exists() and not overwrite:
        raise SessionError(
            f"{path}: already exists", hint="give another path with -o, or --force to replace it"
        )
    if not path.parent.is_dir():
        raise SessionError(f"{path}: no folder {path.parent}", hint="create the folder first")
    session = new_session(Path(urdf), path)
    try:
        write_text_atomically(path, session.text)
    except OSError as error:
        raise SessionError(f"{path}: cannot write the session: {error.strerror}") from None
    return path, session
