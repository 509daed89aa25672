"""`codesign-tui --batch SESSION --study wt|nt|np|single`: a hyperparameter study, headless.

Points stream into the session's result store as they finish; a rerun skips the points already
there. The table goes to stdout, progress to stderr, and `study_<kind>.csv` into `--out`.
"""

from __future__ import annotations

from rich.table import Table

from app.cli_batch import (
    BatchOptions,
    ResolvedSession,
    resolve_session,
    store_location,
)
from app.cli_render import report_line, stderr_console, stdout_console
from app.exit_codes import ExitCode
from app.hard_stop import HardStop
from app.stop_signals import InterruptFlag
from sessions import SessionSpec, open_store, with_overrides
from sessions.errors import SessionError
from sessions.runs.batch_outputs import ensure_folder, write_atomically
from sessions.runs.output_folder import claimed_output_folder
from sessions.runs.studies import (
    StudyKind,
    StudyPoint,
    StudyResult,
    check_study_size,
    run_study,
    study_csv,
)


def parse_study(value: str) -> StudyKind:
    """The study named on the command line."""
    try:
        return StudyKind(value.strip().lower())
    except ValueError:
        names = ", ".join(kind.value for kind in StudyKind)
        raise SessionError(
            f"--study: unknown study {value!r}", hint=f"use one of {names}"
        ) from None


def run_study_batch(options: BatchOptions, kind: StudyKind) -> ExitCode:
    """Run the study, print its table, write the CSV; the exit code says how it ended."""
    session = resolve_session(options.session)
    spec = with_overrides(
        session.spec, tasks=options.tasks, points=options.points, seed=options.seed, w_t=options.w_t
    )
    workers = 1 if options.cluster else options.workers
    size = check_study_size(spec, kind, workers=workers)  # before the store is opened
    if size.warning and not options.quiet:
        report_line("warning", size.warning)
    with claimed_output_folder(options.out):  # checked and locked before the first point
        return _run_claimed(options, kind, session, spec)


def _run_claimed(
    options: BatchOptions, kind: StudyKind, session: ResolvedSession, spec: SessionSpec
) -> ExitCode:
    store_path = store_location(session.path, options.out)
    if session.bundled:
        ensure_folder(store_path.parent)
    console = stderr_console()

    def progressed(done: int, total: int, point: StudyPoint) -> None:
        if not options.quiet:
            console.print(
                f"study {kind.value}: {done}/{total} value={point.value:.4g} "
                f"{point.status} cost={point.mean_cost:.4g}"
            )

    with (
        open_store(store_path) as store,
        InterruptFlag(lambda: None) as interrupt,
        HardStop(store, kept="finished points"),  # a second stop ends it even inside a build
    ):
        result = run_study(
            spec,
            kind,
            store=store,
            workers=options.workers,
            cluster=options.cluster,
            on_point=progressed,
            cancel=interrupt,
        )
    stdout_console().print(study_table(result))
    if options.out is not None:
        ensure_folder(options.out)
        write_atomically(options.out / f"study_{kind.value}.csv", study_csv(result))
    if interrupt.requested:
        report_line("interrupted", f"study stopped; finished points kept in {store_path}")
        return ExitCode.INTERRUPTED
    return ExitCode.OK


def study_table(result: StudyResult) -> Table:
    """The study's points as a rich table."""
    table = Table(title=f"Study {result.kind.value}")
    first = "family group (motor mass bounds)" if result.kind is StudyKind.FAMILIES else "value"
    for column in (first, "status", "mean energy J", "mean duration s", "mean cost"):
        table.add_column(column, justify="right")
    for name in result.joint_names:
        table.add_column(f"{name} m kg / n", justify="right")
    for p in result.points:
        design = [f"{m:.3f} / {n:.2f}" for m, n in zip(p.motor_mass, p.gear_ratio, strict=True)]
        design += [""] * (len(result.joint_names) - len(design))  # a point that did not run
        table.add_row(
            p.label or f"{p.value:.4g}",
            p.status,
            f"{p.mean_energy:.3f}",
            f"{p.mean_duration:.3f}",
            f"{p.mean_cost:.3f}",
            *design,
        )
    return table
