r"""What the designer exports from a run: Table I, the design and the per-task results as CSV or
Markdown, and the BOM, each led by the run's metadata (which run, session, robot, N_t, N_p,
w_t, solver, versions, when), so a file found later says where it came from.

CSV files carry the metadata as leading `# key: value` lines (pandas: `read_csv(comment="#")`);
Markdown files as a list under the title. Numbers keep 6 significant figures, SI units in the
column names. Text from the user (session and task names, file paths) is escaped so that it can
never end a metadata line, start a comment line in the data or break a Markdown table: control
characters and line separators become `\n`-style escapes, a CSV cell that starts with `#` is
quoted, and `|` in Markdown is `\|`.
"""

from __future__ import annotations

import csv
import io
import math
import unicodedata
from collections.abc import Sequence
from dataclasses import dataclass
from datetime import UTC, datetime

from codesign.selection.bom import bom_csv
from codesign.selection.candidates import Candidate
from codesign.studies.compare import CASE_TITLES
from sessions.runs.pipeline import PipelineOutcome
from sessions.store import software_versions


@dataclass(frozen=True, slots=True)
class Table:
    """One exported table: a title, its columns and its rows (text cells)."""

    name: str
    """File-name part, e.g. "table1"."""
    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]


LINE_BREAKING = frozenset({"Cc", "Zl", "Zp"})
"""Unicode categories escaped in one-line text: control characters and line separators."""


def one_line(text: str) -> str:
    r"""`text` with every control character and line separator escaped as Python writes it
    (`\n`, `\t`, `\x1b`, `\u2028`), so it stays on one line; other text is kept as it is."""
    return "".join(
        repr(char)[1:-1] if unicodedata.category(char) in LINE_BREAKING else char for char in text
    )


def metadata_lines(metadata: Sequence[tuple[str, str]]) -> str:
    """The metadata as `# key: value` lines, each one line whatever its text."""
    return "".join(f"# {one_line(key)}: {one_line(value)}\n" for key, value in metadata)


def _cell(value: float) -> str:
    return "" if math.isnan(value) else f"{value:.6g}"


def run_metadata(outcome: PipelineOutcome) -> tuple[tuple[str, str], ...]:
    """(key, value) pairs saying which run a file comes from."""
    spec, robot = outcome.inputs.spec, outcome.inputs.robot
    solve = outcome.codesign
    versions = software_versions()
    return (
        ("run", str(outcome.run_id) if outcome.run_id is not None else "not stored"),
        ("run status", outcome.status.value),
        ("session", spec.name),
        ("session file", str(spec.source) if spec.source else "bundled example"),
        ("robot", spec.robot.urdf),
        ("joints", ", ".join(robot.joint_names)),
        ("N_t", str(len(outcome.inputs.tasks))),
        ("N_p", str(spec.transcription.points)),
        ("w_t, J/s", f"{spec.weights.w_t:g}"),
        ("co-design solver", spec.solver.codesign_solver),
        ("fixed-design solver", spec.solver.fixed_design_solver),
        ("co-design status", solve.status.value if solve is not None else "not run"),
        ("codesign-tui", versions.get("codesign-tui", "?")),
        ("exported (UTC)", datetime.now(UTC).strftime("%Y-%m-%d %H:%M:%S")),
    )


def result_tables(outcome: PipelineOutcome) -> tuple[Table, ...]:
    """The design, the co-design's tasks and Table I of a run (the ones it has)."""
    tables = []
    solve = outcome.codesign
    if solve is not None and solve.design is not None:
        initial, design = outcome.inputs.initial_design, solve.design
        rows = tuple(
            (
                name,
                _cell(float(initial.motor_mass[i])),
                _cell(float(design.motor_mass[i])),
                _cell(float(initial.gear_ratio[i])),
                _cell(float(design.gear_ratio[i])),
                _cell(float(solve.actuators[i].motor_constant)),
            )
            for i, name in enumerate(outcome.inputs.robot.joint_names)
        )
        columns = (
            "joint",
            "initial_motor_mass_kg",
            "motor_mass_kg",
            "initial_gear_ratio",
            "gear_ratio",
            "motor_constant_Nm_per_sqrtW",
        )
        tables.append(Table("design", "Design per joint", columns, rows))
    if solve is not None:
        rows = tuple(
            (
                task.name,
                _cell(task.energy),
                _cell(task.duration),
                _cell(task.cost),
                _cell(task.position_error),
            )
            for task in solve.tasks
        )
        columns = ("task", "energy_J", "duration_s", "cost", "position_error_m")
        tables.append(Table("tasks", "Tasks of the co-design", columns, rows))
    if outcome.comparison is not None:
        rows = tuple(
            (
                CASE_TITLES[case.case],
                _cell(case.mean_energy),
                _cell(case.mean_duration),
                _cell(case.mean_cost),
            )
            for case in outcome.comparison.cases
        )
        columns = ("case", "mean_energy_J", "mean_duration_s", "mean_cost")
        tables.append(Table("table1", "Table I: mean per task", columns, rows))
    return tuple(tables)


def _csv_text(
    metadata: Sequence[tuple[str, str]],
    columns: Sequence[str],
    rows: Sequence[Sequence[str]],
) -> str:
    buffer = io.StringIO()
    buffer.write(metadata_lines(metadata))
    writer = csv.writer(buffer, lineterminator="\n")
    quoted = csv.writer(buffer, lineterminator="\n", quoting=csv.QUOTE_ALL)
    for row in (columns, *rows):
        cells = [one_line(str(cell)) for cell in row]
        # a line starting with # would read as a comment (and be dropped) where # marks them
        (quoted if cells and cells[0].startswith("#") else writer).writerow(cells)
    return buffer.getvalue()


def table_csv(table: Table, metadata: Sequence[tuple[str, str]]) -> str:
    """One table as CSV, the metadata first as `# key: value` lines."""
    return _csv_text(metadata, table.columns, table.rows)


def tables_markdown(tables: Sequence[Table], metadata: Sequence[tuple[str, str]]) -> str:
    """Every table as one Markdown document, the metadata first."""
    lines = ["# codesign-tui results", ""]
    lines += [f"- {_markdown(key)}: {_markdown(value)}" for key, value in metadata]
    for table in tables:
        lines += ["", f"## {_markdown(table.title)}", ""]
        lines.append("| " + " | ".join(map(_markdown, table.columns)) + " |")
        lines.append("|" + "---|" * len(table.columns))
        lines += [
            "| " + " | ".join(_markdown(cell) or "-" for cell in row) + " |" for row in table.rows
        ]
    return "\n".join(lines) + "\n"


def _markdown(text: str) -> str:
    """`text` as one line of a Markdown list item or table cell (`|` escaped)."""
    return one_line(text).replace("|", "\\|")


def bom_with_metadata(
    outcome: PipelineOutcome, candidates: Sequence[Candidate], joint_names: Sequence[str]
) -> str:
    """The BOM of `candidates` (`codesign.selection.bom.bom_csv`) led by the run's metadata."""
    return metadata_lines(run_metadata(outcome)) + bom_csv(candidates, joint_names=joint_names)
