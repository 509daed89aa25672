"""The files a batch run writes into its output folder: `summary.json`, `ranking.csv`, `bom.csv`.

Every file is written atomically (a temporary file in the same folder, flushed to disk, then
renamed over the target), so a reader never sees half a file, and the files of one run are
renamed only once all of them are on disk: a full disk leaves the previous run's files as they
were, never a mix of two runs. A stage that did not run leaves
its part out: no `ranking.csv` without the selection stage, no `bom.csv` without the BOM stage.

`summary.json` is documented key by key in `sessions/SUMMARY_FORMAT.md`; its sections are the
rows of the run report (`sessions.runs.report`), the same the result store keeps per stage.
`ranking.csv` has one row per ranked combination and `bom.csv` is the BOM stage's own CSV
(columns in SUMMARY_FORMAT.md too).

Only one batch run at a time writes into a folder (`sessions.runs.output_folder`).
"""

from __future__ import annotations

__all__ = [
    "BOM_FILE",
    "RANKING_FILE",
    "SUMMARY_FILE",
    "build_summary",
    "ensure_folder",
    "json_ready",
    "ranking_csv",
    "summary_text",
    "write_atomically",
    "write_batch_outputs",
]

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from codesign.errors import CodesignError
from codesign.files import write_text_atomically, write_texts_atomically
from codesign.model.design import Design
from codesign.selection.bom import spreadsheet_safe
from codesign.selection.candidates import SelectionResult
from sessions.engine_names import session_text
from sessions.runs.output_folder import ensure_folder, out_hint
from sessions.runs.pipeline import PipelineOutcome
from sessions.runs.rated_rows import rated_extras
from sessions.runs.report import (
    candidate_rows,
    case_rows,
    design_warning_rows,
    fitted_design_rows,
    headline_simulation_row,
    multistart_rows,
    selection_checks,
    validation_rows,
)
from sessions.runs.run_warnings import run_warnings
from sessions.runs.thermal import ambient_temperature, fitted_temperatures
from sessions.store import software_versions
from sessions.store_records import StoredRun

SUMMARY_SCHEMA_VERSION = 1
"""Version of the `summary.json` layout documented above."""

SUMMARY_FILE, RANKING_FILE, BOM_FILE = "summary.json", "ranking.csv", "bom.csv"


def build_summary(
    outcome: PipelineOutcome,
    *,
    stored: StoredRun | None = None,
    store_path: Path | None = None,
) -> dict[str, Any]:
    """The `summary.json` document of a run (see the module docstring).

    Args:
        outcome: What `run_pipeline` returned.
        stored: The run as recorded in the store; its stage records (status, iterations, wall
            time) and software versions are used when given.
        store_path: Where the result store is.
    """
    inputs = outcome.inputs
    summary: dict[str, Any] = {
        "schema_version": SUMMARY_SCHEMA_VERSION,
        "session": inputs.spec.name,
        "robot": inputs.robot.name,
        "status": outcome.status.value,
        "tasks": len(inputs.tasks),
        "points": inputs.setup.transcription.points,
    }
    names = inputs.robot.joint_names
    if outcome.comparison is not None:
        summary["cases"] = case_rows(outcome.comparison)
        if outcome.comparison.validation is not None:
            summary["validation"] = validation_rows(outcome.comparison.validation, names)
    design = _design(outcome)
    if design is not None:
        summary["design"] = fitted_design_rows(names, design, fitted_temperatures(outcome))
    doubts = run_warnings(outcome)
    solver = outcome.codesign.warnings if outcome.codesign is not None else ()
    # the co-design's own (a start moved to a stronger design, steps shrunk on failed trials)
    summary["warnings"] = [*(session_text(line) for line in solver), *doubts.lines()]
    if outcome.codesign is not None and outcome.codesign.design is not None:
        summary["design_warnings"] = design_warning_rows(doubts.design)
    if outcome.multistart is not None:
        summary["multistart"] = multistart_rows(
            outcome.multistart, names, seed=inputs.multistart.seed
        )
    if outcome.codesign is not None:
        summary["checks"] = {
            "max_dynamics_residual_Nm": outcome.codesign.max_dynamics_residual,
            "max_constraint_violation": outcome.codesign.max_constraint_violation,
        }
    summary["stages"] = _stage_rows(outcome, stored)
    if outcome.selection is not None:
        summary["selection"] = candidate_rows(outcome.selection.candidates, names)
        summary["selection_checks"] = selection_checks(
            outcome.selection, names, ambient_temperature(outcome)
        )
    if outcome.simulation is not None:
        points = inputs.setup.transcription.points
        summary["simulation"] = headline_simulation_row(outcome.simulation, points=points)
    summary["software"] = dict(stored.info.versions) if stored else software_versions()
    summary["run_id"] = outcome.run_id
    summary["store"] = str(store_path) if store_path is not None else None
    return json_ready(summary)


def ranking_csv(selection: SelectionResult, joint_names: Sequence[str]) -> str:
    """`ranking.csv`: one row per ranked combination (columns in the module docstring)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    header = ["rank", "total_cost", "mean_energy_J", "mean_duration_s", "actuator_mass_kg"]
    for name in joint_names:
        header += [f"{name}_motor", f"{name}_gearhead", f"{name}_motor_mass_kg"]
        header.append(f"{name}_gear_ratio")
    header += ["reoptimised_under_ratings", "ratings_energy_change_J", "ratings_duration_change_s"]
    writer.writerow([spreadsheet_safe(cell) for cell in header])
    for candidate in selection.candidates:
        row: list[Any] = [
            "" if candidate.rank is None else candidate.rank,
            repr(float(candidate.total_cost)),
            repr(float(candidate.mean_energy)),
            repr(float(candidate.mean_duration)),
            repr(float(candidate.total_mass)),
        ]
        for part in candidate.parts:
            motor, gearhead = part.motor, part.gearhead
            row += [spreadsheet_safe(motor.part_number), spreadsheet_safe(gearhead.part_number)]
            row += [repr(motor.mass), repr(gearhead.ratio)]
        rated = rated_extras(candidate)
        row += [
            spreadsheet_safe("; ".join(rated["reoptimised_under_ratings"])),
            repr(rated["ratings_energy_change_J"]),
            repr(rated["ratings_duration_change_s"]),
        ]
        writer.writerow(row)
    return buffer.getvalue()


def write_batch_outputs(
    out_dir: Path, summary: Mapping[str, Any], outcome: PipelineOutcome
) -> tuple[Path, ...]:
    """Write `summary.json` and, when their stages ran, `ranking.csv` and `bom.csv`.

    Args:
        out_dir: The output folder (created if missing).
        summary: The document from `build_summary`.
        outcome: The run, for the ranking and the BOM.

    Returns:
        The files written.

    Raises:
        CodesignError: The folder or a file cannot be written.
    """
    files: dict[str, str] = {SUMMARY_FILE: summary_text(summary)}
    if outcome.selection is not None:
        files[RANKING_FILE] = ranking_csv(outcome.selection, outcome.inputs.robot.joint_names)
    if outcome.bom_csv is not None:
        files[BOM_FILE] = outcome.bom_csv
    ensure_folder(out_dir)
    try:  # together or not at all: a full disk leaves the previous run's set as it was
        return write_texts_atomically({out_dir / name: text for name, text in files.items()})
    except OSError as error:
        raise CodesignError(
            f"{error.filename}: cannot write ({error.strerror or error})", hint=out_hint(error)
        ) from None


def summary_text(summary: Mapping[str, Any]) -> str:
    """The summary as strict JSON text (indented, newline-terminated)."""
    return json.dumps(summary, indent=2, allow_nan=False) + "\n"


def write_atomically(path: Path, text: str) -> None:
    """Write `text` to `path` atomically (`codesign.files.write_text_atomically`).

    Raises:
        CodesignError: The file cannot be written.
    """
    try:
        write_text_atomically(path, text)
    except OSError as error:
        raise CodesignError(
            f"{path}: cannot write ({error.strerror or error})", hint=out_hint(error)
        ) from None


def _design(outcome: PipelineOutcome) -> Design | None:
    """The multi-task design: from the co-design stage, else from the comparison's case 3."""
    if outcome.codesign is not None and outcome.codesign.design is not None:
        return outcome.codesign.design
    return outcome.comparison.codesign_design if outcome.comparison is not None else None


def _stage_rows(outcome: PipelineOutcome, stored: StoredRun | None) -> dict[str, dict[str, Any]]:
    """{stage: {status, iterations, wall_s[, reason]}} from the store's records, else from the
    outcome."""
    if stored is not None:
        rows = {
            record.name: {
                "status": record.status,
                "iterations": record.iterations,
                "wall_s": record.wall_s,
                "reason": str(record.summary.get("reason", "")),
            }
            for record in stored.stages
        }
    else:
        rows = {
            report.stage.value: {
                "status": report.status.value,
                "iterations": report.iterations,
                "wall_s": report.wall_time,
                "reason": report.reason,
            }
            for report in outcome.stages
        }
    for row in rows.values():
        if not row["reason"]:
            del row["reason"]
    return rows


def json_ready(value: Any) -> Any:
    """`value` with every non-finite float replaced by None (strict JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {str(key): json_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(item) for item in value]
    return value
