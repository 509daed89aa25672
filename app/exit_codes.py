"""What `codesign-tui` exit codes mean, and the one mapping from errors and outcomes to them."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from enum import IntEnum

import typer

from app.cli_render import report_error, report_line
from codesign.errors import CodesignError, EnvironmentProblem, SelectionError
from sessions.errors import StoreError
from sessions.store_records import RunStatus


class ExitCode(IntEnum):
    """The process exit status of `codesign-tui` (meanings in `EXIT_CODE_MEANINGS`)."""

    OK = 0
    INTERNAL = 1
    BAD_INPUT = 2
    SOLVER_FAILURE = 3
    STORE = 4
    ENVIRONMENT = 5
    INTERRUPTED = 130


EXIT_CODE_MEANINGS: dict[ExitCode, str] = {
    ExitCode.OK: "success",
    ExitCode.INTERNAL: "internal error: a bug in codesign-tui; the message names the file "
    "holding its traceback",
    ExitCode.BAD_INPUT: "bad input: session, robot, catalogue, tasks, --out folder, or usage",
    ExitCode.SOLVER_FAILURE: "solver failure: the co-design did not reach a usable point, "
    "or the run failed",
    ExitCode.STORE: "result store problem: corrupt, locked, or from a newer version",
    ExitCode.ENVIRONMENT: "environment problem: missing dependency, dead worker, no cluster",
    ExitCode.INTERRUPTED: "interrupted (Ctrl-C, SIGTERM, SIGHUP); the run is stored cancelled "
    "with the stages that finished",
}

EXIT_CODES_HELP = "\n".join(
    f"  {code.value:>3}  {meaning}" for code, meaning in EXIT_CODE_MEANINGS.items()
)
"""One line per exit code, for `--help`."""


def exit_code_for(error: BaseException) -> ExitCode:
    """The exit code that reports `error` (a user-facing error, a usage error or Ctrl-C).

    Usage errors are typer's (`typer.TyperException`: bad option, missing argument...).

    Raises:
        TypeError: `error` is none of those (a bug, which should show its traceback).
    """
    if isinstance(error, KeyboardInterrupt | typer.Abort):
        return ExitCode.INTERRUPTED
    if isinstance(error, StoreError):
        return ExitCode.STORE
    if isinstance(error, EnvironmentProblem):
        return ExitCode.ENVIRONMENT
    if isinstance(error, SelectionError):
        return ExitCode.SOLVER_FAILURE
    if isinstance(error, CodesignError | typer.TyperException):
        return ExitCode.BAD_INPUT
    raise TypeError(f"no exit code for {type(error).__name__}") from error


def exit_code_for_run(status: RunStatus, *, codesign_usable: bool | None) -> ExitCode:
    """The exit code of a batch run that returned an outcome.

    Args:
        status: How the run ended.
        codesign_usable: Whether the co-design stage reached a usable point (None: not run).
    """
    if status is RunStatus.CANCELLED:
        return ExitCode.INTERRUPTED
    if status is RunStatus.FAILED or codesign_usable is False:
        return ExitCode.SOLVER_FAILURE
    return ExitCode.OK


@contextmanager
def handled_errors() -> Iterator[None]:
    """Turn a user-facing error or Ctrl-C into one stderr line and the matching exit code."""
    try:
        yield
    except CodesignError as error:
        report_error(str(error))
        raise typer.Exit(exit_code_for(error)) from None
    except KeyboardInterrupt:
        report_line("interrupted", "stopped; stages that finished are kept in the store")
        raise typer.Exit(ExitCode.INTERRUPTED) from None
