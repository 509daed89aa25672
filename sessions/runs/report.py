"""The run report: every row a run's stage summaries and `summary.json` carry, built once.

The result store keeps each stage's section (`stages.py` passes them to the store) and
`summary.json` writes the same sections (`batch_outputs.build_summary`), so one datum has one
JSON shape wherever it is written. `sessions/SUMMARY_FORMAT.md` documents every key. Values are
plain JSON-ready numbers, strings and lists in SI units (margins in % of the limit, temperatures
in degC).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Sequence
from typing import Any

from codesign.model.design import Design
from codesign.model.thermal import WindingTemperature
from codesign.ocp.results import SolveResult
from codesign.selection.candidates import Candidate, SelectionResult
from codesign.selection.fitted_thermal import FittedTemperature
from codesign.selection.margins import PairMargins
from codesign.simulation.agreement import ENERGY_TOLERANCE, disagreements
from codesign.simulation.reports import SimulationReport
from codesign.studies.compare import Case, CaseComparison, CaseResult
from codesign.studies.flags import MISS_TOLERANCE, DesignFlag, TaskMiss, design_flags, task_misses
from codesign.studies.multistart import MultistartSpread
from codesign.studies.validation import DesignValidation, ValidationResult
from sessions.engine_names import session_text
from sessions.runs.inputs import ProblemInputs
from sessions.runs.rated_rows import rated_extras, search_row


def design_rows(joint_names: Sequence[str], design: Design | None) -> list[dict[str, Any]]:
    """Table II: [{joint, motor_mass_kg, gear_ratio}] per joint, [] without a design."""
    if design is None:
        return []
    return [
        {"joint": name, "motor_mass_kg": float(mass), "gear_ratio": float(ratio)}
        for name, mass, ratio in zip(joint_names, design.motor_mass, design.gear_ratio, strict=True)
    ]


def fitted_design_rows(
    joint_names: Sequence[str], design: Design, fitted: Iterable[FittedTemperature]
) -> list[dict[str, Any]]:
    """`design_rows`, each joint with the winding temperature of its fitted motor (when known)
    and the part number and mass of the catalogue motor whose thermal figures it borrows."""
    rows = design_rows(joint_names, design)
    for item in fitted:
        row = temperature_row(item.temperature) or {}
        row["reference_motor"] = item.reference.part_number
        row["reference_motor_mass_kg"] = item.reference.mass
        rows[item.joint]["winding_temperature"] = row
    return rows


def miss_rows(misses: Iterable[TaskMiss]) -> list[dict[str, Any]]:
    """[{task, index, distance_m, cost}] of the tasks that missed their target."""
    return [
        {"task": m.name, "index": m.index, "distance_m": m.distance, "cost": m.cost} for m in misses
    ]


def design_warning_rows(flags: Iterable[DesignFlag]) -> list[dict[str, Any]]:
    """[{joint, quantity, value, kind, message}] of the design values at a bound or outside the
    fitted data (`codesign.studies.flags`)."""
    return [
        {
            "joint": flag.joint,
            "quantity": flag.quantity,
            "value": flag.value,
            "kind": flag.kind,
            "message": session_text(flag.message),
        }
        for flag in flags
    ]


def solve_row(result: SolveResult) -> dict[str, Any]:
    """Status, effort and the independent residual checks of one solve."""
    return {
        "status": result.status.value,
        "return_code": result.return_code,
        "iterations": result.iterations,
        "wall_s": result.wall_time,
        "solver_s": result.solver_time,
        "evaluation_s": result.evaluation_time,
        "total_cost": result.total_cost,
        "mean_energy_J": result.mean_energy,
        "mean_duration_s": result.mean_duration,
        "mean_cost": result.mean_cost,
        "max_dynamics_residual_Nm": result.max_dynamics_residual,
        "max_constraint_violation": result.max_constraint_violation,
        "power_smoothing_W": result.power_smoothing,
    }


def task_rows(result: SolveResult) -> list[dict[str, Any]]:
    """[{name, energy_J, duration_s, cost, position_error_m}] per task of a solve."""
    return [
        {
            "name": t.name,
            "energy_J": t.energy,
            "duration_s": t.duration,
            "cost": t.cost,
            "position_error_m": t.position_error,
        }
        for t in result.tasks
    ]


def codesign_row(
    inputs: ProblemInputs, result: SolveResult, multistart: MultistartSpread | None = None
) -> dict[str, Any]:
    """The co-design stage: solve row, design, per-task values, misses, design warnings and,
    with more than one start, the multistart spread."""
    row = solve_row(result)
    names = inputs.robot.joint_names
    row["design"] = design_rows(names, result.design)
    row["tasks"] = task_rows(result)
    row["missed_tasks"] = miss_rows(task_misses(result.tasks))
    if result.design is not None:
        flags = design_flags(result.design, inputs.bounds, inputs.actuation, names)
        row["design_warnings"] = design_warning_rows(flags)
    if multistart is not None:
        row["multistart"] = multistart_rows(multistart, names, seed=inputs.multistart.seed)
    return row


def multistart_rows(
    spread: MultistartSpread, joint_names: Sequence[str], *, seed: int
) -> dict[str, Any]:
    """The starts of a multistart co-design: the spread of their costs and every design."""
    return {
        "starts": len(spread.starts),
        "screen_points": spread.screen_points,
        "seed": seed,
        "best_start": spread.best_start,
        "best_cost": spread.best_cost,
        "worst_cost": spread.worst_cost,
        "worst_over_best": spread.worst_over_best,
        "refined_cost": spread.refined_cost,
        "designs": [
            {
                "start": index,
                "usable": usable,
                "cost": cost,
                "initial": design_rows(joint_names, start),
                "final": design_rows(joint_names, final),
            }
            for index, (start, final, cost, usable) in enumerate(
                zip(spread.starts, spread.designs, spread.costs, spread.usable, strict=True)
            )
        ],
    }


def comparison_row(comparison: CaseComparison, joint_names: Sequence[str]) -> dict[str, Any]:
    """The comparison stage: Table I (`case_rows`) and the held-out validation when it ran."""
    row: dict[str, Any] = {"cases": case_rows(comparison)}
    if comparison.validation is not None:
        row["validation"] = validation_rows(comparison.validation, joint_names)
    return row


def case_rows(comparison: CaseComparison) -> dict[str, dict[str, Any]]:
    """Table I: per case that ran, in Table I order, its means over tasks, misses, statuses,
    per-task values and energy split."""
    rows: dict[str, dict[str, Any]] = {}
    for case in Case:
        result = comparison.case(case)
        if result is not None:
            rows[case.value] = case_row(result)
    return rows


def case_row(case: CaseResult) -> dict[str, Any]:
    """One case of Table I (`case_rows`)."""
    row = {
        "energy_J": case.mean_energy,
        "duration_s": case.mean_duration,
        "cost": case.mean_cost,
        "missed": len(case.misses),
        "cost_on_target": case.mean_cost_on_target,
        "miss_tolerance_m": MISS_TOLERANCE,
        "missed_tasks": miss_rows(case.misses),
        "statuses": sorted({status.value for status in case.statuses}),
        "iterations": case.iterations,
        "unusable": list(case.unusable_solves),
        "per_task": {
            "energy_J": case.energy.tolist(),
            "duration_s": case.duration.tolist(),
            "cost": case.cost.tolist(),
        },
    }
    mean = case.mean_energy_split
    if mean is not None:
        splits = [split.as_dict() for split in case.energy_splits]
        row["energy_split_J"] = {**mean.as_dict(), "per_task": splits}
    return row


def validation_rows(validation: ValidationResult, joint_names: Sequence[str]) -> dict[str, Any]:
    """The designs on the held-out tasks: per design its means, misses, design, per-task values."""
    return {
        "seed": validation.seed,
        "tasks": len(validation.tasks),
        "designs": {row.label: validation_row(row, joint_names) for row in validation.rows},
    }


def validation_row(row: DesignValidation, joint_names: Sequence[str]) -> dict[str, Any]:
    """One design on the held-out tasks (`validation_rows`)."""
    return {
        "energy_J": row.mean_energy,
        "duration_s": row.mean_duration,
        "cost": row.mean_cost,
        "missed": len(row.misses),
        "status": row.result.status.value,
        "missed_tasks": miss_rows(row.misses),
        "design": design_rows(joint_names, row.design),
        "per_task": {
            "energy_J": [t.energy for t in row.result.tasks],
            "duration_s": [t.duration for t in row.result.tasks],
            "cost": [t.cost for t in row.result.tasks],
        },
    }


def simulation_row(report: SimulationReport, *, points: int) -> dict[str, Any]:
    """Predicted against simulated energy and cost per task (the paper's Fig. 11), and the
    tasks out of tolerance (`codesign.simulation.agreement`); `points` is the solve's N_p."""
    return {
        "energy_tolerance": ENERGY_TOLERANCE,
        "disagreements": [
            {
                "task": d.name,
                "index": d.index,
                "predicted_energy_J": d.predicted_energy,
                "simulated_energy_J": d.simulated_energy,
                "relative_gap": d.relative_gap,
                "held_energy_J": d.held_energy,
                "held_relative_gap": d.held_relative_gap,
                "cause": d.cause,
                "explanation": d.explanation,
            }
            for d in disagreements(report, points=points)
        ],
        "energy_rel_error_median": report.energy_rel_error_median,
        "energy_rel_error_max": report.energy_rel_error_max,
        "held_energy_rel_error_median": report.held_energy_rel_error_median,
        "held_energy_rel_error_max": report.held_energy_rel_error_max,
        "cost_rel_error_median": report.cost_rel_error_median,
        "cost_rel_error_max": report.cost_rel_error_max,
        "rate_Hz": report.settings.rate,
        "wall_s": report.wall_time,
        "tasks": [
            {
                "name": t.name,
                "predicted_energy_J": t.predicted_energy,
                "simulated_energy_J": t.energy,
                "held_energy_J": t.held_energy,
                "predicted_cost": t.predicted_cost,
                "simulated_cost": t.cost,
                "max_tracking_error_rad": t.max_tracking_error,
                "saturation_s": t.saturation_time,
                "feedback_share": t.feedback_share,
            }
            for t in report.tasks
        ],
    }


HEADLINE_SIMULATION_KEYS = (
    "energy_rel_error_median",
    "energy_rel_error_max",
    "held_energy_rel_error_median",
    "held_energy_rel_error_max",
    "energy_tolerance",
    "disagreements",
)
"""The figures of `simulation_row` that summary.json gives for the run's headline check."""


def headline_simulation_row(report: SimulationReport, *, points: int) -> dict[str, Any]:
    """The headline simulation check as summary.json carries it: the `HEADLINE_SIMULATION_KEYS`
    of its `simulation_row` (the store keeps the whole row of every check)."""
    row = simulation_row(report, points=points)
    return {key: row[key] for key in HEADLINE_SIMULATION_KEYS}


def candidate_rows(
    candidates: Iterable[Candidate], joint_names: Sequence[str]
) -> list[dict[str, Any]]:
    """Catalogue designs (ranked best first, or failed): metrics, parts with their winding
    temperatures and check margins, and the limits their trajectories ride on."""
    return [
        {
            "rank": None if candidate.rank is None else int(candidate.rank),
            "status": None if candidate.status is None else candidate.status.value,
            "cost": float(candidate.total_cost),
            "energy_J": float(candidate.mean_energy),
            "duration_s": float(candidate.mean_duration),
            "actuator_mass_kg": float(candidate.total_mass),
            **rated_extras(candidate),
            "parts": [
                {
                    "joint": joint_names[part.joint],
                    "motor": part.motor.part_number,
                    "gearhead": part.gearhead.part_number,
                    "ratio": part.gearhead.ratio,
                    **_part_margins(candidate, index),
                }
                for index, part in enumerate(candidate.parts)
            ],
            "active_constraints": [c.describe() for c in candidate.active_constraints],
            "limit_violations": list(candidate.limit_violations),
        }
        for candidate in candidates
    ]


def selection_row(selection: SelectionResult, joint_names: Sequence[str]) -> dict[str, Any]:
    """The selection stage: ranked and failed designs, every rejection's reason, what to relax."""
    return {
        "ranked": candidate_rows(selection.candidates, joint_names),
        "failed": candidate_rows(selection.failed, joint_names),
        "rejections": [
            {
                "joint": joint_names[r.joint],
                "motor": r.motor_part,
                "gearhead": r.gearhead_part,
                "reason": r.reason,
            }
            for r in selection.rejections
        ],
        "relax": [session_text(relaxation.describe()) for relaxation in selection.relaxations],
        **search_row(selection, joint_names),
        "wall_s": selection.wall_time,
    }


def selection_checks(
    selection: SelectionResult, joint_names: Sequence[str], ambient: float
) -> dict[str, Any]:
    """Every screened pair's margins, how many pairs each check rejected, and what to relax."""
    passed = {(p.joint, p.motor.part_number, p.gearhead.part_number)
              for options in selection.options_per_joint for p in options}  # fmt: skip
    screened = [
        {
            "joint": joint_names[margins.joint],
            "motor": margins.motor_part,
            "gearhead": margins.gearhead_part,
            "passed": (margins.joint, margins.motor_part, margins.gearhead_part) in passed,
            **margin_rows(margins),
        }
        for margins in selection.screened
    ]
    return {
        "ambient_temperature_C": ambient,
        "screened": screened,
        "rejected_by": rejected_by(selection),
        "relax": [session_text(relaxation.describe()) for relaxation in selection.relaxations],
    }


def rejected_by(selection: SelectionResult) -> dict[str, int]:
    """{check name: pairs it rejected}, most first (a pair failing two checks counts twice)."""
    counts: Counter[str] = Counter()
    seen = set()
    for rejection in selection.rejections:
        key = (rejection.joint, rejection.motor_part, rejection.gearhead_part)
        if rejection.margins is None or key in seen:
            continue
        seen.add(key)
        counts.update(m.check.value for m in rejection.margins.failing())
    return dict(counts.most_common())


def margin_rows(margins: PairMargins) -> dict[str, Any]:
    """{winding_temperature, margins_pct} of one motor-gearhead pair: its temperature row and
    {check name: margin in % of the limit} (None: no catalogue limit)."""
    return {
        "winding_temperature": temperature_row(margins.temperature),
        "margins_pct": {
            m.check.value: (100.0 * m.margin if m.checked else None) for m in margins.margins
        },
    }


def temperature_row(temperature: WindingTemperature | None) -> dict[str, Any] | None:
    """{peak_C, steady_C, max_C, ambient_C, margin_pct, runaway} (None without a prediction).

    A thermal runaway (no steady state) has `runaway` true and infinite peak, steady and margin,
    which summary.json writes as null.
    """
    if temperature is None:
        return None
    return {
        "peak_C": temperature.peak,
        "steady_C": temperature.steady,
        "max_C": temperature.limit,
        "ambient_C": temperature.ambient,
        "margin_pct": 100.0 * temperature.margin,
        "runaway": not math.isfinite(temperature.peak),
    }


def _part_margins(candidate: Candidate, joint: int) -> dict[str, Any]:
    """`margin_rows` of one joint of a candidate ({} when its margins were not computed)."""
    return margin_rows(candidate.margins[joint]) if joint < len(candidate.margins) else {}
