"""The engine's names as a session spells them: its keys (FORMAT.md) and the CLI's flags.

The engine names what it checks after its own fields (`ProblemSetup.payload_mass`,
`MultistartSettings.starts`); a session sets them through its keys or the CLI's options.
`session_terms` rewrites an engine error in those terms where sessions hand the engine's
errors on (`problem_inputs`, `run_pipeline`, a run's child process); `TASKS_KNOB` and
`POINTS_KNOB` name what sets N_t and N_p in the size advice (`codesign.ocp.size.check_size`).
"""

from __future__ import annotations

import copy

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
}
"""Engine field -> the session key that sets it, for the fields the engine's messages name."""

CLI_OPTIONS = {
    "WorkerPool(cluster=...)": "--cluster",
    "WorkerPool(workers=1)": "--workers 1",
}
"""Engine call -> the CLI option that makes it (the worker pool is the run's, not a key)."""


def session_terms(error: CodesignError) -> CodesignError:
    """`error` with the engine's field names in its message and hint replaced by the session
    keys and CLI options that set them (`SESSION_KEYS`, `CLI_OPTIONS`); the same error when it
    names none."""
    message, hint = error.message, error.hint
    for engine, key in (SESSION_KEYS | CLI_OPTIONS).items():
        message, hint = message.replace(engine, key), hint.replace(engine, key)
    if (message, hint) == (error.message, error.hint):
        return error
    renamed = copy.copy(error)
    renamed.message, renamed.hint, renamed.args = message, hint, (message,)
    return renamed
