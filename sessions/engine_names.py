"""The engine's names as a session spells them: its keys (FORMAT.md) and the CLI's flags.

The engine names what it checks after its own fields and arguments (`ProblemSetup.payload_mass`,
`load_robot.payload_frame`); a session sets them through its keys or the CLI's options.
`session_terms` rewrites an engine error in those terms, `session_text` a warning, where
sessions hand the engine's words on (`in_session_terms`: `problem_inputs`, `run_pipeline`, a
run's child process, a study, the robot, tasks and catalogue a session loads, the settings
form's checks; `session_text`: robot warnings, design flags, reach hints, the search's stop).
`tests/unit/test_engine_names.py` scans codesign/ so that no message names a session key.
`TASKS_KNOB` and `POINTS_KNOB` name what sets N_t and N_p in the size advice
(`codesign.ocp.size.check_size`)."""

from __future__ import annotations

import copy
import re
from collections.abc import Iterator
from contextlib import contextmanager

from catalogues.errors import CodesignError

TASKS_KNOB = "--tasks/tasks.generate.count"
POINTS_KNOB = "--points/transcription.points"
SIZE_KNOBS = (TASKS_KNOB, POINTS_KNOB)
"""What sets N_t and N_p, named in the size advice of a batch run (the CLI's options first)."""

SESSION_KEYS = {
    "ProblemSetup.payload_mass": "robot.payload_mass",
    "MultistartSettings.starts": "solver.multistart",
    "MultistartSettings.screen_points": "solver.multistart_points",
    "SolverOptions.codesign_solver": "solver.codesign_solver",
    "DesignBounds.motor_mass": "design.motor_mass_bounds",
    "DesignBounds.gear_ratio": "design.gear_ratio_bounds",
    "CodesignProblem.initial_design.motor_mass": "design.initial_motor_mass",
    "CodesignProblem.initial_design.gear_ratio": "design.initial_gear_ratio",
    "actuation_from_catalogue.gearhead_mass": "design.gearhead_mass",
    "load_robot.payload_frame": "robot.payload_frame",
    "load_robot.actuator_frames": "robot.actuator_frames",
    "load_robot.locked_joints": "robot.locked_joints",
    "load_robot.lock_grippers = True": "robot.lock_grippers = true",
    "load_robot.lock_grippers = False": "robot.lock_grippers = false",
    "load_robot.lock_grippers": "robot.lock_grippers",
    "random_tasks.space": "tasks.generate.space",
    "load_catalogue.extra_files": "catalogue.extra_files",
    "SelectionSettings.motor_families": "catalogue.selection_families",
    "SelectionSettings.voltages": "catalogue.voltages",
    "SelectionSettings.max_designs": "selection.max_designs",
    "SelectionSettings.limit_tolerance": "selection.limit_tolerance",
    "CostWeights.w_t": "weights.w_t",
    "CostWeights.w_pos": "weights.w_pos",
    "Transcription.points": "transcription.points",
    "Transcription.initial_duration": "transcription.initial_duration",
    "Transcription.power_smoothing": "transcription.power_smoothing",
    "Transcription.friction_smoothing": "transcription.friction_smoothing",
    "Transcription.duration_bounds": "transcription.duration_bounds",
    "Transcription.baseline_accel_fraction": "transcription.baseline_accel_fraction",
    "SimulationSettings.rate": "simulation.rate",
    "SimulationSettings.position_gain": "simulation.position_gain",
    "SimulationSettings.velocity_gain": "simulation.velocity_gain",
}
"""Engine name -> the session key that sets it, for the names the engine's messages use: a
field is `Class.field`, a function's argument `function.argument` (`load_robot.payload_frame`;
with a value, as Python writes it: `load_robot.lock_grippers = True`)."""

CLI_OPTIONS = {
    "WorkerPool(cluster=...)": "--cluster",
    "WorkerPool(workers=1)": "--workers 1",
}
"""Engine call -> the CLI option that makes it (the worker pool is the run's, not a key)."""

_RENAMES = SESSION_KEYS | CLI_OPTIONS
_ENGINE_NAME = re.compile(
    r"(?<![\w.])("
    + "|".join(re.escape(name) for name in sorted(_RENAMES, key=len, reverse=True))
    + r")(?!\w)"
)
"""One engine name, whole (`DesignBounds.motor_mass` is not the start of a longer name); the
longest first, so a name with its value wins over the bare name."""


def session_text(text: str) -> str:
    """`text` (an engine message, hint or warning) with each engine name replaced by the
    session key or CLI option that sets it."""
    return _ENGINE_NAME.sub(lambda match: _RENAMES[match.group(1)], text)


def session_terms(error: CodesignError) -> CodesignError:
    """`error` with the engine's names in its message and hint replaced by the session keys
    and CLI options that set them (`SESSION_KEYS`, `CLI_OPTIONS`); the same error when it
    names none."""
    message, hint = session_text(error.message), session_text(error.hint)
    if (message, hint) == (error.message, error.hint):
        return error
    renamed = copy.copy(error)
    renamed.message, renamed.hint, renamed.args = message, hint, (message,)
    return renamed


@contextmanager
def in_session_terms() -> Iterator[None]:
    """Re-raise an engine error from the block in the session's terms (`session_terms`);
    where sessions hand the engine's errors on."""
    try:
        yield
    except CodesignError as error:
        renamed = session_terms(error)
        if renamed is error:
            raise
        raise renamed from None
