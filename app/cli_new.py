"""`codesign-tui new ROBOT.urdf`: write a session that co-designs a robot from its URDF alone."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from app.cli_render import report_line
from app.exit_codes import handled_errors
from sessions.new_session import write_new_session

new_app = typer.Typer(add_completion=False, rich_markup_mode=None)


@new_app.command("new")
def new(
    urdf: Annotated[Path, typer.Argument(help="The robot's URDF file.", metavar="ROBOT.urdf")],
    *,
    output: Annotated[
        Path | None,
        typer.Option(
            "-o",
            "--output",
            help="Session file to write (default: ROBOT.toml in the current folder).",
            dir_okay=False,
            show_default=False,
        ),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing file.")] = False,
) -> None:
    """Write a session for a robot from its URDF, ready to run with --batch.

    It picks a leaf link for the payload, locks the grippers and the joints that do not move
    the payload, keeps the motor families strong enough for the worst joint against gravity,
    bounds the motor mass to match and generates joint-space tasks; comments in the file say
    what was chosen and what was left out. A robot with a free base (a floating joint, legs)
    is refused.
    """
    with handled_errors():
        path, session = write_new_session(urdf, output, overwrite=force)
    for warning in session.warnings:
        report_line("warning", warning)
    survey = session.survey
    families = ", ".join(session.families) or "none strong enough (see the file)"
    print(
        f"wrote {path}: {len(survey.actuated_joints)} joints, payload at {survey.payload_frame}, "
        f"families {families}; run it with: codesign-tui --batch {path}"
    )
