"""What each pipeline stage writes to the result store and to `summary.json`.

Summaries are plain JSON-ready values (numbers, strings, lists) in SI units; arrays are numpy
arrays stored raw. These functions are the one place that decides those layouts.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from codesign.ocp.results import SolveResult
from codesign.selection.ranking import SelectionResult
from codesign.simulation.closed_loop import SimulationReport
from codesign.studies.compare import CaseComparison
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
    return summary


def multistart_rows(
    inputs: ProblemInputs, starts: list, results: list[SolveResult], best: int
) -> dict[str, Any]:
    """Every start of a multistart co-design and the spread of the usable costs."""
    rows = [
        {
            "start": index,
            "initial_motor_mass_kg": start.motor_mass.tolist(),
            "initial_gear_ratio": start.gear_ratio.tolist(),
            "status": result.status.value,
            "total_cost": result.total_cost,
            "design": design_rows(inputs.robot.joint_names, result),
        }
        for index, (start, result) in enumerate(zip(starts, results, strict=False))
    ]
    costs = [r.total_cost for r in results if r.status.usable]
    spread = (max(costs) - min(costs)) / min(costs) if len(costs) > 1 else 0.0
    return {"best": best, "relative_spread": spread, "starts": rows}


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


def comparison_summary(comparison: CaseComparison) -> dict[str, Any]:
    """Table I: mean energy, duration and cost per case, plus per-task values."""
    return {
        "cases": {
            case.case.value: {
                "energy_J": case.mean_energy,
                "duration_s": case.mean_duration,
                "cost": case.mean_cost,
                "statuses": sorted({status.value for status in case.statuses}),
                "iterations": case.iterations,
                "per_task": {
                    "energy_J": case.energy.tolist(),
                    "duration_s": case.duration.tolist(),
                    "cost": case.cost.tolist(),
                },
            }
            for case in comparison.cases
        }
    }


def simulation_summary(report: SimulationReport) -> dict[str, Any]:
    """Predicted against simulated energy and cost per task (the paper's Fig. 11)."""
    return {
        "energy_rel_error_median": report.energy_rel_error_median,
        "energy_rel_error_max": report.energy_rel_error_max,
        "cost_rel_error_median": report.cost_rel_error_median,
        "cost_rel_error_max": report.cost_rel_error_max,
        "rate_Hz": report.settings.rate,
        "wall_s": report.wall_time,
        "tasks": [
            {
                "name": t.name,
                "predicted_energy_J": t.predicted_energy,
                "simulated_energy_J": t.energy,
                "predicted_cost": t.predicted_cost,
                "simulated_cost": t.cost,
                "max_tracking_error_rad": t.max_tracking_error,
                "saturation_s": t.saturation_time,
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
