"""The sections of `summary.json` (schema in `sessions.runs.batch_outputs`), one function each,
and the strict-JSON clean-up of the whole document."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from codesign.model.design import Design
from codesign.selection.candidates import Candidate, SelectionResult
from codesign.studies.compare import Case, CaseComparison, CaseResult
from codesign.studies.flags import MISS_TOLERANCE
from codesign.studies.multistart import MultistartSpread
from codesign.studies.validation import ValidationResult
from sessions.runs.margin_rows import candidate_part_extras
from sessions.runs.stage_records import miss_rows, validation_means


def case_rows(comparison: CaseComparison) -> dict[str, dict[str, Any]]:
    """Table I: mean energy (J), duration (s), cost and energy split per case that ran, in
    Table I order, with the tasks that missed their target."""
    rows: dict[str, dict[str, Any]] = {}
    for case in Case:
        result = comparison.case(case)
        if result is not None:
            misses = result.misses
            rows[case.value] = {
                "energy_J": result.mean_energy,
                "duration_s": result.mean_duration,
                "cost": result.mean_cost,
                "missed": len(misses),
                "cost_on_target": result.mean_cost_on_target,
                "miss_tolerance_m": MISS_TOLERANCE,
                "missed_tasks": miss_rows(misses),
            }
            split = energy_split_rows(result)
            if split is not None:
                rows[case.value]["energy_split_J"] = split
    return rows


def validation_rows(validation: ValidationResult) -> dict[str, Any]:
    """The held-out validation: seed, task count, and per design its means and misses."""
    return {
        "seed": validation.seed,
        "tasks": len(validation.tasks),
        "designs": {row.label: validation_means(row) for row in validation.rows},
    }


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
                "final": design_rows(joint_names, final) if final is not None else [],
            }
            for index, (start, final, cost, usable) in enumerate(
                zip(spread.starts, spread.designs, spread.costs, spread.usable, strict=True)
            )
        ],
    }


def energy_split_rows(result: CaseResult) -> dict[str, Any] | None:
    """A case's energy split (J): the mean's causes and total, plus "per_task"."""
    mean = result.mean_energy_split
    if mean is None:
        return None
    return {**mean.as_dict(), "per_task": [split.as_dict() for split in result.energy_splits]}


def design_rows(joint_names: Sequence[str], design: Design) -> list[dict[str, Any]]:
    """Table II: motor mass (kg) and gear ratio per joint."""
    return [
        {"joint": name, "motor_mass_kg": float(mass), "gear_ratio": float(ratio)}
        for name, mass, ratio in zip(joint_names, design.motor_mass, design.gear_ratio, strict=True)
    ]


def selection_rows(selection: SelectionResult, joint_names: Sequence[str]) -> list[dict[str, Any]]:
    """The ranked catalogue combinations of a `SelectionResult`, best first."""
    return [
        {
            "rank": None if candidate.rank is None else int(candidate.rank),
            "cost": float(candidate.total_cost),
            "energy_J": float(candidate.mean_energy),
            "duration_s": float(candidate.mean_duration),
            "actuator_mass_kg": float(candidate.total_mass),
            **rated_extras(candidate),
            "parts": [
                {
                    "joint": joint_name(part.joint, joint_names),
                    "motor": part.motor.part_number,
                    "gearhead": part.gearhead.part_number,
                    **candidate_part_extras(candidate, index),
                }
                for index, part in enumerate(candidate.parts)
            ],
        }
        for candidate in selection.candidates
    ]


def rated_extras(candidate: Candidate) -> dict[str, Any]:
    """Whether a candidate's parts were re-optimised under their ratings and what it cost:
    `reoptimised_under_ratings` (each limit its parts exceed on the co-design's motion, empty
    when none), `ratings_energy_change_J` and `ratings_duration_change_s` (the re-optimised
    motion against the co-design's motion on the same parts, task means;
    `Candidate.cost_of_ratings`)."""
    energy, duration = candidate.cost_of_ratings
    return {
        "reoptimised_under_ratings": list(candidate.reoptimised_under_ratings),
        "ratings_energy_change_J": float(energy),
        "ratings_duration_change_s": float(duration),
    }


def joint_name(joint: int | str, joint_names: Sequence[str]) -> str:
    """A joint given by index or by name, as its name."""
    return joint if isinstance(joint, str) else joint_names[int(joint)]


def json_ready(value: Any) -> Any:
    """`value` with every non-finite float replaced by None (strict JSON has no NaN)."""
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, Mapping):
        return {str(key): json_ready(item) for key, item in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(item) for item in value]
    return value
