"""The `codesign-tui` console script: the Textual app, `--batch` runs, and inspection commands.

`codesign-tui [SESSION]` opens the app; `codesign-tui --batch [SESSION] ...` runs headless;
`codesign-tui catalogue ...` and `codesign-tui runs ...` inspect. A root command with an
optional positional SESSION cannot also be a click group (the group would read `catalogue` as a
session), so `run` dispatches by the first argument. Importing this module starts no work:
spawned worker processes re-import it.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any

import typer

from app.cli_batch import (
    BatchOptions,
    parse_skip,
    resolve_store,
    run_batch,
    session_file,
)
from app.cli_catalogue import catalogue_app
from app.cli_new import new_app
from app.cli_render import OutputFormat, print_records, report_error, report_line, stdout_console
from app.cli_study import parse_study, run_study_batch
from app.exit_codes import EXIT_CODES_HELP, ExitCode, exit_code_for, handled_errors
from app.internal_error import report_internal_error
from codesign.errors import EnvironmentProblem
from sessions import ResultStore, RunInfo, open_store

PROG = "codesign-tui"
SUBCOMMANDS = ("catalogue", "runs", "new")

ROOT_EPILOG = f"""\b
Commands (run `{PROG} COMMAND --help`):
  catalogue fit                    fits of motor parameters on motor mass
  catalogue list motors|gearheads  the catalogue's parts
  runs [SESSION]                   the runs in a session's result store
  new ROBOT.urdf [-o SESSION]      a session for a robot from its URDF

\b
Exit codes:
{EXIT_CODES_HELP}
"""

root_app = typer.Typer(add_completion=False, rich_markup_mode=None)
tools_app = typer.Typer(add_completion=False, rich_markup_mode=None)
tools_app.add_typer(catalogue_app)
tools_app.registered_commands.extend(new_app.registered_commands)

SessionArgument = Annotated[
    str | None,
    typer.Argument(
        help="Session TOML file, or a bundled session name (arm3_paper, arm6_paper, quick). "
        "Default: arm3_paper, the paper's 3-DoF study.",
        metavar="SESSION",
        show_default=False,
    ),
]
OutDirOption = Annotated[
    Path | None,
    typer.Option(
        "--out",
        help="Folder for summary.json, ranking.csv and bom.csv, and for a bundled session's "
        "result store (default: no files; the store goes to the current folder).",
        file_okay=False,
        show_default=False,
    ),
]


@root_app.command(epilog=ROOT_EPILOG)
def root(
    session: SessionArgument = None,
    *,
    batch: Annotated[
        bool, typer.Option("--batch", help="Run the whole pipeline headless (no app).")
    ] = False,
    out: OutDirOption = None,
    tasks: Annotated[
        int | None, typer.Option("--tasks", help="Number of tasks N_t.", show_default=False)
    ] = None,
    points: Annotated[
        int | None,
        typer.Option("--points", help="Collocation points N_p per task.", show_default=False),
    ] = None,
    seed: Annotated[
        int | None, typer.Option("--seed", help="Seed of the task generator.", show_default=False)
    ] = None,
    w_t: Annotated[
        float | None,
        typer.Option("--w-t", help="Weight on task duration, J/s.", show_default=False),
    ] = None,
    validate_tasks: Annotated[
        int | None,
        typer.Option(
            "--validate-tasks",
            metavar="N",
            help="Validate the baseline, multi-task and single-task designs on N held-out "
            "tasks drawn with another seed (tasks.validation_count; 0: off).",
            show_default=False,
        ),
    ] = None,
    skip: Annotated[
        list[str] | None,
        typer.Option(
            "--skip",
            help="Stages to leave out, comma-separated: codesign,compare,select,simulate,bom;"
            " single_task leaves out only the comparison's one-co-design-per-task case.",
            metavar="STAGES",
            show_default=False,
        ),
    ] = None,
    workers: Annotated[
        int | None,
        typer.Option(
            "--workers",
            min=1,
            metavar="N",
            help="Local worker processes (default: one per core).",
            show_default=False,
        ),
    ] = None,
    cluster: Annotated[
        str | None,
        typer.Option("--cluster", help="Dask scheduler, tcp://host:port.", show_default=False),
    ] = None,
    study: Annotated[
        str | None,
        typer.Option(
            "--study",
            help="Run a study instead of the pipeline: wt (w_t sweep), nt (N_t sweep), "
            "np (N_p sweep), single (one co-design per task) or families (one co-design per "
            "motor family group, fitted and selected on that group).",
            show_default=False,
        ),
    ] = None,
    quiet: Annotated[bool, typer.Option("--quiet", "-q", help="No progress on stderr.")] = False,
    output: Annotated[
        OutputFormat,
        typer.Option("--format", help="Format of the results on stdout.", case_sensitive=False),
    ] = OutputFormat.TABLE,
) -> None:
    """Co-design robot actuators with the motions of many tasks.

    Without --batch, open the terminal app on SESSION. With --batch, run the whole pipeline
    (co-design, four-case comparison, component selection, simulation check, BOM) headless:
    progress on stderr, results on stdout, the run in the session's result store (next to the
    session file), and summary.json / ranking.csv / bom.csv in --out. Ctrl-C stops the run
    cleanly, keeping the stages that finished.
    """
    batch_only = {
        "--out": out,
        "--tasks": tasks,
        "--points": points,
        "--seed": seed,
        "--w-t": w_t,
        "--validate-tasks": validate_tasks,
        "--skip": skip,
        "--workers": workers,
        "--cluster": cluster,
        "--study": study,
    }
    if not batch:
        given = [name for name, value in batch_only.items() if value is not None]
        if given or quiet or output is not OutputFormat.TABLE:
            report_error(f"{', '.join(given) or '--quiet/--format'}: only with --batch")
            raise typer.Exit(ExitCode.BAD_INPUT)
        with handled_errors():
            open_app(session)
        return
    with handled_errors():
        options = BatchOptions(
            session=session,
            out=out,
            tasks=tasks,
            points=points,
            seed=seed,
            w_t=w_t,
            validate_tasks=validate_tasks,
            skip=parse_skip(skip or ()),
            workers=workers,
            cluster=cluster,
            quiet=quiet,
            output=output,
            study=study,
        )
        if study is not None:
            code = run_study_batch(options, parse_study(study))
        else:
            code = run_batch(options)
    raise typer.Exit(code)


def open_app(session: str | None) -> None:
    """Run the Textual app (imported only now, so batch runs never load Textual).

    Raises:
        EnvironmentProblem: The app cannot be imported.
    """
    try:
        from app.main import CodesignApp
    except ModuleNotFoundError as error:
        raise EnvironmentProblem(
            f"the terminal app cannot start: module {error.name!r} is missing",
            hint=f"reinstall codesign-tui, or use {PROG} --batch",
        ) from None
    CodesignApp(session_file(session)).run()


RUN_COLUMNS = (
    ("run_id", "run"),
    ("session_name", "session"),
    ("status", "status"),
    ("started_at", "started (UTC)"),
    ("finished_at", "finished (UTC)"),
    ("stages", "stages"),
    ("hostname", "host"),
)


@tools_app.command("runs")
def runs(
    session: Annotated[
        str | None,
        typer.Argument(
            help="Session TOML file, bundled session name, or result store (.sqlite). "
            "Default: the bundled arm3_paper session.",
            metavar="SESSION",
            show_default=False,
        ),
    ] = None,
    *,
    out: Annotated[
        Path | None,
        typer.Option(
            "--out",
            help="Folder holding a bundled session's store (as given to --batch --out; "
            "default: the current folder).",
            file_okay=False,
            show_default=False,
        ),
    ] = None,
    output: Annotated[
        OutputFormat,
        typer.Option("--format", help="Output format on stdout.", case_sensitive=False),
    ] = OutputFormat.TABLE,
) -> None:
    """List the runs stored for a session: status, times and how each stage ended."""
    with handled_errors():
        path = resolve_store(session, out)
        if not path.is_file():
            report_line("note", f"no runs yet: {path} does not exist")
            return
        with open_store(path) as store:
            records = [_run_record(store, info) for info in store.list_runs()]
    print_records(stdout_console(), records, RUN_COLUMNS, output, title=f"Runs in {path}")


def _run_record(store: ResultStore, info: RunInfo) -> dict[str, Any]:
    """One run's row: its header and `stage:status` for each stage it stored."""
    stored = store.load_run(info.run_id, arrays=False)
    return {
        "run_id": info.run_id,
        "session_name": info.session_name,
        "status": info.status.value,
        "started_at": info.started_at.isoformat(timespec="seconds"),
        "finished_at": info.finished_at.isoformat(timespec="seconds") if info.finished_at else "",
        "stages": [f"{stage.name}:{stage.status}" for stage in stored.stages],
        "hostname": info.hostname,
    }


def run(argv: Sequence[str] | None = None) -> int:
    """Run `codesign-tui` with `argv` (default: the process arguments); return the exit code."""
    args = list(sys.argv[1:] if argv is None else argv)
    app = tools_app if args and args[0] in SUBCOMMANDS else root_app
    command = typer.main.get_command(app)
    try:
        result = command.main(args=args, prog_name=PROG, standalone_mode=False)
    except typer.TyperException as error:  # usage: bad option, missing argument, ...
        context = getattr(error, "ctx", None)
        where = context.command_path if context is not None else PROG
        report_error(f"{error.format_message()} (see {where} --help)")
        return int(exit_code_for(error))
    except typer.Abort:
        report_line("interrupted", "stopped")
        return int(ExitCode.INTERRUPTED)
    except Exception as error:  # none of the above: a bug (one line, the traceback in a file)
        return int(report_internal_error(error))
    return int(result) if isinstance(result, int) else int(ExitCode.OK)


def main() -> None:
    """Console-script entry point."""
    sys.exit(run())
