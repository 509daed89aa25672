"""What each pipeline stage writes to the result store and to `summary.json`.

Summaries are plain JSON-ready values (numbers, strings, lists) in SI units; arrays are numpy
arrays stored raw. These functions are the one place that decides those layouts.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from codesign.ocp.results import SolveResult
from codesign.selection.ranking import SelectionResult
from codesign.simulation.agreement import ENERGY_TOLERANCE, disagreements
from codesign.simulation.closed_loop import SimulationReport
from codesign.studies.compare import CaseComparison
from codesign.studies.flags import MISS_TOLERANCE, design_flags, task_misses
from codesign.studies.multistart import MultistartResult
from codesign.studies.validation import DesignValidation, ValidationResult
from sessions.runs.inputs import ProblemInputs


def design_rows(joint_names: tuple[str, ...], result: SolveResult) -> list[dict[str, Any]]:
    """[{joint, motor_mass_kg, gear_ratio}] of a continuous design, or [] without one."""
    if result.design is None:
        return []
    return [
        {"joint": name, "motor_mass_kg": float(mass), "gear_ratio": float(ratio)}
        for name, mass, ratio in zip(
            joint_names, result.design.motor_mass, result.design.gear_ratio, strict=True
        )
    ]


def solve_summary(result: SolveResult) -> dict[str, Any]:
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


def codesign_summary(inputs: ProblemInputs, result: SolveResult) -> dict[str, Any]:
    """The co-design stage: solve summary, design, per-task metrics."""
    summary = solve_summary(result)
    summary["design"] = design_rows(inputs.robot.joint_names, result)
    summary["tasks"] = [
        {
            "name": t.name,
            "energy_J": t.energy,
            "duration_s": t.duration,
            "cost": t.cost,
            "position_error_m": t.position_error,
        }
        for t in result.tasks
    ]
    summary["missed_tasks"] = miss_rows(task_misses(result.tasks))
    if result.design is not None:
        flags = design_flags(
            result.design, inputs.bounds, inputs.actuation, inputs.robot.joint_names
        )
        summary["design_warnings"] = [
            {
                "joint": flag.joint,
                "quantity": flag.quantity,
                "value": flag.value,
                "kind": flag.kind,
                "message": flag.message,
            }
            for flag in flags
        ]
    return summary


def miss_rows(misses: Any) -> list[dict[str, Any]]:
    """[{task, index, distance_m, cost}] of the tasks that missed their target."""
    return [
        {"task": m.name, "index": m.index, "distance_m": m.distance, "cost": m.cost} for m in misses
    ]


def multistart_rows(inputs: ProblemInputs, multi: MultistartResult) -> dict[str, Any]:
    """Every start of a multistart co-design and the spread of the usable costs: best, worst,
    worst / best (at the screening grid's N_p when the starts were screened)."""
    rows = [
        {
            "start": index,
            "initial_motor_mass_kg": start.motor_mass.tolist(),
            "initial_gear_ratio": start.gear_ratio.tolist(),
            "status": result.status.value,
            "iterations": result.iterations,
            "total_cost": result.total_cost,
            "design": design_rows(inputs.robot.joint_names, result),
        }
        for index, (start, result) in enumerate(zip(multi.starts, multi.results, strict=False))
    ]
    costs = multi.usable_costs
    return {
        "best": multi.best_start,
        "screen_points": multi.screen_points,
        "seed": inputs.multistart.seed,
        "best_cost": min(costs) if costs else None,
        "worst_cost": max(costs) if costs else None,
        "worst_over_best": max(costs) / min(costs) if costs else None,
        "relative_spread": multi.relative_spread,
        "refined_cost": multi.best.total_cost if multi.screen_points else None,
        "starts": rows,
    }


def codesign_arrays(result: SolveResult) -> dict[str, np.ndarray]:
    """Trajectories of every task, stacked: keys q, v, a, tau_m, power, duration."""
    return {
        "q": np.stack([t.q for t in result.tasks]),
        "v": np.stack([t.v for t in result.tasks]),
        "a": np.stack([t.a for t in result.tasks]),
        "tau_m": np.stack([t.tau_m for t in result.tasks]),
        "power": np.stack([t.power for t in result.tasks]),
        "duration": np.array([t.duration for t in result.tasks]),
    }


def comparison_summary(
    comparison: CaseComparison, joint_names: tuple[str, ...] = ()
) -> dict[str, Any]:
    """Table I: mean energy, duration and cost per case, plus per-task values, and the
    held-out validation when it ran."""
    summary = _case_summaries(comparison)
    if comparison.validation is not None:
        summary["validation"] = validation_summary(comparison.validation, joint_names)
    return summary


def validation_means(row: DesignValidation) -> dict[str, Any]:
    """One design on the held-out tasks: its mean energy, duration and cost, misses, status."""
    return {
        "energy_J": row.mean_energy,
        "duration_s": row.mean_duration,
        "cost": row.mean_cost,
        "missed": len(row.misses),
        "status": row.result.status.value,
    }


def validation_summary(validation: ValidationResult, joint_names: tuple[str, ...]) -> dict:
    """The designs on the held-out tasks: means, misses, the design and per-task values."""
    return {
        "seed": validation.seed,
        "tasks": len(validation.tasks),
        "designs": {
            row.label: {
                **validation_means(row),
                "missed_tasks": miss_rows(row.misses),
                "design": [
                    {"joint": name, "motor_mass_kg": float(m), "gear_ratio": float(n)}
                    for name, m, n in zip(
                        joint_names, row.design.motor_mass, row.design.gear_ratio, strict=False
                    )
                ],
                "per_task": {
                    "energy_J": [t.energy for t in row.result.tasks],
                    "duration_s": [t.duration for t in row.result.tasks],
                    "cost": [t.cost for t in row.result.tasks],
                },
            }
            for row in validation.rows
        },
    }


def _case_summaries(comparison: CaseComparison) -> dict[str, Any]:
    return {
        "cases": {
            case.case.value: {
                "energy_J": case.mean_energy,
                "duration_s": case.mean_duration,
                "cost": case.mean_cost,
                "statuses": sorted({status.value for status in case.statuses}),
                "iterations": case.iterations,
                "miss_tolerance_m": MISS_TOLERANCE,
                "missed_tasks": miss_rows(case.misses),
                "cost_on_target": case.mean_cost_on_target,
                "unusable": list(case.unusable_solves),
                "per_task": {
                    "energy_J": case.energy.tolist(),
                    "duration_s": case.duration.tolist(),
                    "cost": case.cost.tolist(),
                },
                **(
                    {"energy_split_J": case.mean_energy_split.as_dict()}
                    if case.mean_energy_split is not None
                    else {}
                ),
            }
            for case in comparison.cases
        }
    }


def simulation_summary(report: SimulationReport, *, points: int) -> dict[str, Any]:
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


def selection_summary(selection: SelectionResult, joint_names: tuple[str, ...]) -> dict[str, Any]:
    """Ranked candidates with parts and metrics, failed solves, and every rejection's reason."""

    def row(candidate: Any) -> dict[str, Any]:
        return {
            "rank": candidate.rank,
            "status": candidate.status.value if candidate.status is not None else None,
            "total_cost": candidate.total_cost,
            "mean_energy_J": candidate.mean_energy,
            "mean_duration_s": candidate.mean_duration,
            "actuator_mass_kg": candidate.total_mass,
            "parts": [
                {
                    "joint": joint_names[i],
                    "motor": p.motor.part_number,
                    "gearhead": p.gearhead.part_number,
                    "ratio": p.gearhead.ratio,
                }
                for i, p in enumerate(candidate.parts)
            ],
            "active_constraints": [c.describe() for c in candidate.active_constraints],
            "limit_violations": list(candidate.limit_violations),
            "peak_winding_temperature_C": [
                None if t is None else t.peak for t in candidate.temperatures
            ],
        }

    return {
        "ranked": [row(candidate) for candidate in selection.candidates],
        "failed": [row(candidate) for candidate in selection.failed],
        "rejections": [
            {
                "joint": joint_names[r.joint],
                "motor": r.motor_part,
                "gearhead": r.gearhead_part,
                "reason": r.reason,
            }
            for r in selection.rejections
        ],
        "relax": [relaxation.describe() for relaxation in selection.relaxations],
        "wall_s": selection.wall_time,
    }
