"""`codesign-tui --batch`: run the whole pipeline headless, print results, write the output files.

The first Ctrl-C, SIGTERM or SIGHUP asks the run to stop at the solver's next iteration:
`run_pipeline` marks the run `cancelled` in the store and keeps every stage that finished (exit
130). During the C compile or the fatrop build, which cannot look at a cancel, it ends the run at
once (`app.hard_stop`). A second one stops at once.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from app.cli_progress import ProgressPrinter
from app.cli_render import OutputFormat, print_summary, report_line, stderr_console, stdout_console
from app.exit_codes import ExitCode, exit_code_for_run
from app.hard_stop import HardStop
from app.stop_signals import InterruptFlag
from codesign.errors import CodesignError, EnvironmentProblem
from codesign.studies.compare import Case
from sessions import (
    SessionSpec,
    StoredRun,
    default_session,
    load_session,
    open_store,
    store_path_for,
    with_overrides,
)
from sessions.errors import SessionError
from sessions.runs.batch_outputs import build_summary, ensure_folder, write_batch_outputs
from sessions.runs.inputs import check_session_size
from sessions.runs.output_folder import claimed_output_folder
from sessions.runs.pipeline import (
    PipelineOutcome,
    Stage,
    StageReport,
    run_pipeline,
)
from sessions.runs.thermal import thermal_warnings
from sessions.toml_io import DEFAULTS_DIR

DEFAULT_SESSION = "arm3_paper"
"""The bundled session used when none is given."""


@dataclass(frozen=True, slots=True)
class BatchOptions:
    """The batch run's command-line options, parsed."""

    session: str | None = None
    out: Path | None = None
    tasks: int | None = None
    points: int | None = None
    seed: int | None = None
    w_t: float | None = None
    validate_tasks: int | None = None
    skip: frozenset[Stage | Case] = frozenset()
    workers: int | None = None
    cluster: str | None = None
    quiet: bool = False
    output: OutputFormat = OutputFormat.TABLE
    study: str | None = None


@dataclass(frozen=True, slots=True)
class ResolvedSession:
    """A session as named on the command line."""

    spec: SessionSpec
    path: Path
    """The TOML file it came from."""
    bundled: bool
    """Shipped with the package: its store must not go into the package folder."""


def resolve_session(argument: str | None) -> ResolvedSession:
    """Load a session file, or a bundled session by name (`None`: the default one).

    Raises:
        SessionError: The file is missing or invalid, or no bundled session has that name.
    """
    if argument is None or _is_bundled_name(argument):
        spec = default_session(argument or DEFAULT_SESSION)
    else:
        spec = load_session(argument)
    path = spec.source or DEFAULTS_DIR / f"{argument or DEFAULT_SESSION}.toml"
    return ResolvedSession(spec, path, _inside(path, DEFAULTS_DIR))


def session_file(argument: str | None) -> Path | None:
    """The TOML file the TUI should open: a path as given, a bundled name resolved, or None."""
    if argument is None:
        return None
    return DEFAULTS_DIR / f"{argument}.toml" if _is_bundled_name(argument) else Path(argument)


def store_location(session_path: Path, out: Path | None) -> Path:
    """The result store: next to a user's session file; in `out` (or here) for a bundled one."""
    if not _inside(session_path, DEFAULTS_DIR):
        return store_path_for(session_path)
    return (out or Path.cwd()) / f"{session_path.stem}.sqlite"


def resolve_store(argument: str | None, out: Path | None) -> Path:
    """The store named by a session argument (file, bundled name, None) or a `.sqlite` path.

    The session is not loaded, so the runs of a session that no longer validates can be listed.

    Raises:
        SessionError: Neither the session file nor the store exists.
    """
    if argument is not None and Path(argument).suffix == ".sqlite":
        return Path(argument).expanduser().absolute()
    path = session_file(argument) or DEFAULTS_DIR / f"{DEFAULT_SESSION}.toml"
    path = path.expanduser().absolute()
    if not path.is_file():
        raise SessionError(f"{path}: session file not found", hint="check the path")
    return store_location(path, out)


def parse_skip(values: Iterable[str]) -> frozenset[Stage | Case]:
    """Stages (or the `single_task` comparison case) named in `--skip` (comma-separated).

    Raises:
        SessionError: A name is not a stage.
    """
    names = [name.strip() for value in values for name in value.split(",") if name.strip()]
    known: dict[str, Stage | Case] = {stage.value: stage for stage in Stage}
    known[Case.SINGLE_TASK.value] = Case.SINGLE_TASK
    unknown = [name for name in names if name not in known]
    if unknown:
        raise SessionError(
            f"--skip: unknown stage {', '.join(map(repr, unknown))}",
            hint=f"choose from {','.join(known)}",
        )
    return frozenset(known[name] for name in names)


def run_batch(options: BatchOptions) -> ExitCode:
    """Run the pipeline on the session, print results on stdout and write `--out` files.

    Raises:
        CodesignError: Bad input (before any solve), a store problem, or an environment problem.
        KeyboardInterrupt: A second Ctrl-C.
    """
    session = resolve_session(options.session)
    spec = with_overrides(
        session.spec,
        tasks=options.tasks,
        points=options.points,
        seed=options.seed,
        w_t=options.w_t,
        validate_tasks=options.validate_tasks,
    )
    size = check_session_size(
        spec,
        workers=1 if options.cluster else options.workers,
        selection=Stage.SELECT not in options.skip,
    )
    if size.warning and not options.quiet:
        report_line("warning", size.warning)
    store_path = store_location(session.path, options.out)
    with claimed_output_folder(options.out):  # before the first stage: a bad --out costs nothing
        if session.bundled:
            ensure_folder(store_path.parent)
        outcome, stored = _run_with_store(spec, store_path, options)
        summary = build_summary(outcome, stored=stored, store_path=store_path.absolute())
        if not options.quiet:
            for warning in (  # the inputs' warnings were printed before the first stage
                *thermal_warnings(outcome),
                *summary["warnings"],
            ):
                report_line("warning", warning)
        if options.out is not None:  # first: stdout may be a pipe that closes early (| head)
            _write_outputs(options.out, summary, outcome, store_path)
        print_summary(stdout_console(), summary, options.output)
    usable = outcome.codesign.status.usable if outcome.codesign is not None else None
    code = exit_code_for_run(outcome.status, codesign_usable=usable)
    if code is ExitCode.INTERRUPTED:
        where = store_path.absolute()
        report_line(
            "interrupted", f"run {outcome.run_id} cancelled; finished stages kept in {where}"
        )
    elif code is ExitCode.SOLVER_FAILURE:
        report_line("error", f"run {outcome.run_id} {_failure(outcome.stages)}")
    return code


def _write_outputs(
    out: Path, summary: dict[str, Any], outcome: PipelineOutcome, store_path: Path
) -> None:
    """`write_batch_outputs`, its error saying that the run itself is safe in the store."""
    try:
        write_batch_outputs(out, summary, outcome)
    except CodesignError as error:
        kept = (
            f"run {outcome.run_id} ({outcome.status.value}) is kept in {store_path.absolute()}"
            if outcome.run_id
            else ""
        )
        message = f"{error.message}; {kept}" if kept else error.message
        raise CodesignError(message, hint=error.hint) from None


def _run_with_store(
    spec: SessionSpec, store_path: Path, options: BatchOptions
) -> tuple[PipelineOutcome, StoredRun | None]:
    """Run the pipeline with progress on stderr and Ctrl-C as a cancel; return it as stored."""
    progress = ProgressPrinter(stderr_console(), quiet=options.quiet)
    with (
        open_store(store_path) as store,
        InterruptFlag(progress.notice) as interrupt,
        HardStop(store) as hard_stop,  # a stop during the solver build ends the run at once
    ):
        try:
            outcome = run_pipeline(
                spec,
                store=store,
                skip=options.skip,
                on_event=hard_stop.watching(progress),
                cancel=interrupt,
                workers=options.workers,
                cluster=options.cluster,
                on_warnings=progress.warnings,
            )
        except EnvironmentProblem:
            if interrupt.requested:  # a worker died of the same Ctrl-C
                raise KeyboardInterrupt from None
            raise
        stored = store.load_run(outcome.run_id, arrays=False) if outcome.run_id else None
    return outcome, stored


def _failure(stages: tuple[StageReport, ...]) -> str:
    """Which stage ended the run badly, for the one-line report."""
    stage, status = (stages[-1].stage, stages[-1].status) if stages else (Stage.CODESIGN, "failed")
    return f"ended with {stage.value} {status} (see the store for the solver log)"


def _is_bundled_name(argument: str) -> bool:
    """A bare name (no folder, no suffix) of a bundled session, and no such file here."""
    plain = Path(argument)
    bundled = DEFAULTS_DIR / f"{argument}.toml"
    return plain.name == argument and not plain.suffix and not plain.exists() and bundled.is_file()


def _inside(path: Path, folder: Path) -> bool:
    return path.resolve().is_relative_to(folder.resolve())
