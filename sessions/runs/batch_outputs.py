"""The files a batch run writes into its output folder: `summary.json`, `ranking.csv`, `bom.csv`.

Every file is written atomically (a temporary file in the same folder, flushed to disk, then
renamed over the target), so a reader never sees half a file, and the files of one run are
renamed only once all of them are on disk: a full disk leaves the previous run's files as they
were, never a mix of two runs. A stage that did not run leaves
its part out: no `ranking.csv` without the selection stage, no `bom.csv` without the BOM stage.

summary.json (schema version 1)
-------------------------------
A stable contract: keys are only ever added, never renamed or removed, within one
`schema_version`. All values are SI units; non-finite numbers are written as `null`. A key
marked *(stage)* is absent when that stage did not run (skipped, or the run stopped before it).

```text
{
  "schema_version": 1,
  "session": str,                     # the session's `name`
  "robot": str,                       # the robot's name (URDF robot name)
  "status": str,                      # run status: finished | failed | cancelled
  "tasks": int,                       # N_t, number of tasks
  "points": int,                      # N_p, collocation points per task
  "cases": {                          # (compare) Table I, the cases that ran, means over tasks
    "baseline" | "baseline_to" | "codesign" | "single_task": {
      "energy_J": float, "duration_s": float, "cost": float,
      "missed": int, "cost_on_target": float | null,   # tasks ending > miss_tolerance_m away
      "miss_tolerance_m": float, "missed_tasks": [...],
      "energy_split_J": {             # energy by cause, mean over tasks; sums to energy_J
        "copper": float, "gear_coulomb": float, "viscous": float, "mechanical": float,
        "negative_discarded": float, "total": float,
        "per_task": [{...the same keys...}]   # one per task, in task order
      }
    }
  },
  "multistart": {                     # (codesign, solver.multistart > 1) the starts' spread
    "starts": int, "screen_points": int,   # screen_points 0: every start solved in full
    "seed": int, "best_start": int,
    "best_cost": float, "worst_cost": float, "worst_over_best": float,  # over usable starts,
    "refined_cost": float | null,     # at screen_points when screened; refined: the full
    "designs": [{"start": int, "usable": bool, "cost": float,           # co-design kept
                 "initial": [{"joint", "motor_mass_kg", "gear_ratio"}], "final": [...]}]
  },
  "design": [                         # (codesign, else compare) Table II, one row per joint
    {"joint": str, "motor_mass_kg": float, "gear_ratio": float,
     "winding_temperature": {         # (codesign) predicted for the fitted motor, see below
       "peak_C": float, "steady_C": float, "max_C": float, "ambient_C": float,
       "margin_pct": float,           # share of the allowed rise (max - ambient) left, %
       "runaway": bool,               # no steady state: peak, steady and margin are null
       "reference_motor": str, "reference_motor_mass_kg": float}}   # whose thermal figures
  ],
  "checks": {                         # (codesign) independent re-checks of the solution
    "max_dynamics_residual_Nm": float, "max_constraint_violation": float
  },
  "stages": {                         # every stage that ran, in run order
    "codesign" | "compare" | "select" | "simulate" | "bom": {
      "status": str, "iterations": int, "wall_s": float,
      "reason": str                   # (when it has one) why skipped, not run or none found
    }
  },
  "selection": [                      # (select) ranked catalogue combinations, best first
    {"rank": int, "cost": float,      # cost: total (weighted sum over tasks), the ranking key
     "energy_J": float, "duration_s": float,   # means over tasks
     "actuator_mass_kg": float,       # motors plus gearheads of all joints
     "parts": [{"joint": str, "motor": str, "gearhead": str,    # part numbers
                "winding_temperature": {"peak_C", "steady_C", "max_C", "ambient_C",
                                        "margin_pct", "runaway"} | null,
                "margins_pct": {check: float | null}}]}   # every check, % of its limit
  ],
  "selection_checks": {               # (select) the pre-solve screen of catalogue pairs
    "ambient_temperature_C": float,   # the session's selection.ambient_temperature
    "screened": [{"joint": str, "motor": str, "gearhead": str, "passed": bool,
                  "winding_temperature": {...} | null, "margins_pct": {check: float | null}}],
    "rejected_by": {check: int},      # pairs each check rejected, most first
    "relax": [str]                    # per joint with no pair left: what to relax
  },
  "simulation": {                     # (simulate) simulated vs. predicted energy, relative
    "energy_rel_error_median": float, "energy_rel_error_max": float,
    "energy_tolerance": float,        # relative gap above which a task is flagged
    "disagreements": [                # tasks out of tolerance (gap also > 0.1 J)
      {"task": str, "index": int, "predicted_energy_J": float, "simulated_energy_J": float,
       "relative_gap": float, "cause": "saturation" | "coarse_grid", "explanation": str}
    ]
  },
  "software": {str: str},             # python and package versions the run used
  "run_id": int | null,               # the run's id in the result store
  "store": str | null                 # absolute path of the result store
}
```

Checks (the keys of `margins_pct` and `rejected_by`) are the values of
`codesign.selection.margins.Check`: gearhead peak torque, gearhead continuous torque, gearhead
input speed, motor speed, motor peak torque, motor power, motor voltage, winding temperature. A
margin is ``(limit - value) / limit`` in % (negative: exceeded; null: the catalogue gives no
limit, or a thermal runaway); for the winding temperature it is the share of the allowed rise
over the ambient. The winding temperature is the tasks run one after the other as a duty cycle,
repeated for ever (`codesign.model.thermal`); the co-design's continuous motors borrow the
thermal figures of the catalogue motor nearest in mass (`reference_motor`).

A stage's `status` is a `sessions.runs.stage_outcomes.StageStatus` word: the co-design's solver
status (`converged`, `acceptable`, `max_iter`, `infeasible`, `restoration_failed`, `cancelled`,
`failed`), or `finished` / `skipped` / `not_run` / `no_feasible_design` / `cancelled` for the
other stages; a stage that was skipped, not run or found nothing has a `reason` in words.

ranking.csv has one row per ranked combination: `rank, total_cost, mean_energy_J,
mean_duration_s, actuator_mass_kg`, then for each joint `<joint>_motor`, `<joint>_gearhead`
(part numbers), `<joint>_motor_mass_kg` and `<joint>_gear_ratio`; numbers at full precision,
text that a spreadsheet would run as a formula prefixed with `'`. bom.csv is the BOM stage's
own CSV.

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
    "selection_rows",
    "summary_text",
    "write_atomically",
    "write_batch_outputs",
]

import csv
import io
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from codesign.errors import CodesignError
from codesign.files import write_text_atomically, write_texts_atomically
from codesign.model.design import Design
from codesign.selection.bom import spreadsheet_safe
from codesign.selection.candidates import SelectionResult
from codesign.simulation.agreement import ENERGY_TOLERANCE
from sessions.runs.margin_rows import (
    ambient_temperature,
    fitted_temperature_rows,
    selection_checks,
)
from sessions.runs.output_folder import ensure_folder, out_hint
from sessions.runs.pipeline import PipelineOutcome
from sessions.runs.run_warnings import run_warnings
from sessions.runs.summary_rows import (
    case_rows,
    design_rows,
    json_ready,
    multistart_rows,
    selection_rows,
    validation_rows,
)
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
    if outcome.comparison is not None:
        summary["cases"] = case_rows(outcome.comparison)
        if outcome.comparison.validation is not None:
            summary["validation"] = validation_rows(outcome.comparison.validation)
    design = _design(outcome)
    if design is not None:
        summary["design"] = design_rows(inputs.robot.joint_names, design)
        for joint, row in fitted_temperature_rows(outcome).items():
            summary["design"][joint]["winding_temperature"] = row
    doubts = run_warnings(outcome)
    summary["warnings"] = list(doubts.lines())
    if outcome.codesign is not None and outcome.codesign.design is not None:
        summary["design_warnings"] = [
            {
                "joint": flag.joint,
                "quantity": flag.quantity,
                "value": flag.value,
                "kind": flag.kind,
                "message": flag.message,
            }
            for flag in doubts.design
        ]
    if outcome.multistart is not None:
        summary["multistart"] = multistart_rows(
            outcome.multistart, inputs.robot.joint_names, seed=inputs.multistart.seed
        )
    if outcome.codesign is not None:
        summary["checks"] = {
            "max_dynamics_residual_Nm": outcome.codesign.max_dynamics_residual,
            "max_constraint_violation": outcome.codesign.max_constraint_violation,
        }
    summary["stages"] = _stage_rows(outcome, stored)
    if outcome.selection is not None:
        names = inputs.robot.joint_names
        summary["selection"] = selection_rows(outcome.selection, names)
        summary["selection_checks"] = selection_checks(
            outcome.selection, names, ambient_temperature(outcome)
        )
    simulation = outcome.simulation
    if simulation is not None:
        summary["simulation"] = {
            "energy_rel_error_median": simulation.energy_rel_error_median,
            "energy_rel_error_max": simulation.energy_rel_error_max,
            "energy_tolerance": ENERGY_TOLERANCE,
            "disagreements": [
                {
                    "task": item.name,
                    "index": item.index,
                    "predicted_energy_J": item.predicted_energy,
                    "simulated_energy_J": item.simulated_energy,
                    "relative_gap": item.relative_gap,
                    "cause": item.cause,
                    "explanation": item.explanation,
                }
                for item in doubts.simulation
            ],
        }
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
