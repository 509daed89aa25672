"""What the designer exports from a run: Table I, the design and the per-task results as CSV or
Markdown, and the BOM, each led by the run's metadata (which run, session, robot, N_t, N_p,
w_t, solver, versions, when), so a file found later says where it came from.

CSV files carry the metadata as leading `# key: value` lines (pandas: `read_csv(comment="#")`);
Markdown files as a list under the title. Numbers keep 6 significant figures, SI units in the
column names.
"""

from __future__ import annotations

import csv
import io
import math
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
    for key, value in metadata:
        buffer.write(f"# {key}: {value}\n")
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    writer.writerows(rows)
    return buffer.getvalue()


def table_csv(table: Table, metadata: Sequence[tuple[str, str]]) -> str:
    """One table as CSV, the metadata first as `# key: value` lines."""
    return _csv_text(metadata, table.columns, table.rows)


def tables_markdown(tables: Sequence[Table], metadata: Sequence[tuple[str, str]]) -> str:
    """Every table as one Markdown document, the metadata first."""
    lines = ["# codesign-tui results", ""]
    lines += [f"- {key}: {value}" for key, value in metadata]
    for table in tables:
        lines += ["", f"## {table.title}", ""]
        lines.append("| " + " | ".join(table.columns) + " |")
        lines.append("|" + "---|" * len(table.columns))
        lines += ["| " + " | ".join(cell or "-" for cell in row) + " |" for row in table.rows]
    return "\n".join(lines) + "\n"


def bom_with_metadata(
    outcome: PipelineOutcome, candidates: Sequence[Candidate], joint_names: Sequence[str]
) -> str:
    """The BOM of `candidates` (`codesign.selection.bom.bom_csv`) led by the run's metadata."""
    lines = "".join(f"# {key}: {value}\n" for key, value in run_metadata(outcome))
    return lines + bom_csv(candidates, joint_names=joint_names)
