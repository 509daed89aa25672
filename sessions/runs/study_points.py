"""What a study produces: its kind, its points and their stored and CSV forms."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from enum import StrEnum
from typing import Any


class StudyKind(StrEnum):
    """What a study varies."""

    W_T = "wt"
    N_T = "nt"
    N_P = "np"
    SINGLE = "single"
    FAMILIES = "families"


@dataclass(frozen=True, slots=True, eq=False)
class StudyPoint:
    """One point of a study: the value varied and what the co-design found there."""

    value: float
    status: str
    iterations: int
    wall_time: float
    motor_mass: tuple[float, ...]
    """kg per joint."""
    gear_ratio: tuple[float, ...]
    mean_energy: float
    """J."""
    mean_duration: float
    """s."""
    mean_cost: float
    reused: bool = False
    """Found in the store from an earlier run of the same study."""
    label: str = ""
    """What the value stands for when it is an index (the family group and its mass bounds)."""


@dataclass(frozen=True, slots=True, eq=False)
class StudyResult:
    """All points of a study, in the order of their values."""

    kind: StudyKind
    joint_names: tuple[str, ...]
    points: tuple[StudyPoint, ...]
    run_id: int | None


def point_summary(point: StudyPoint) -> dict[str, object]:
    """The point as the store keeps it in its stage summary (`point_from_summary` reads it)."""
    return {
        "value": point.value,
        "status": point.status,
        "iterations": point.iterations,
        "wall_s": point.wall_time,
        "motor_mass_kg": list(point.motor_mass),
        "gear_ratio": list(point.gear_ratio),
        "mean_energy_J": point.mean_energy,
        "mean_duration_s": point.mean_duration,
        "mean_cost": point.mean_cost,
        "label": point.label,
    }


def point_from_summary(summary: Mapping[str, Any]) -> StudyPoint:
    """A stored point again, from the stage summary `point_summary` wrote."""
    return StudyPoint(
        value=float(summary["value"]),
        status=str(summary["status"]),
        iterations=int(summary["iterations"]),
        wall_time=float(summary["wall_s"]),
        motor_mass=tuple(summary["motor_mass_kg"]),
        gear_ratio=tuple(summary["gear_ratio"]),
        mean_energy=float(summary["mean_energy_J"]),
        mean_duration=float(summary["mean_duration_s"]),
        mean_cost=float(summary["mean_cost"]),
        reused=True,
        label=str(summary.get("label", "")),
    )


def study_csv(result: StudyResult) -> str:
    """The study as CSV: value, status, design per joint, mean energy/duration/cost."""
    labelled = result.kind is StudyKind.FAMILIES
    header = ["value", *(["family_group"] if labelled else []), "status", "iterations"]
    header += [f"motor_mass_kg_{name}" for name in result.joint_names]
    header += [f"gear_ratio_{name}" for name in result.joint_names]
    header += ["mean_energy_J", "mean_duration_s", "mean_cost", "reused"]
    lines = [",".join(header)]
    for p in result.points:
        label = [f'"{p.label}"'] if labelled else []
        cells = [f"{p.value:.6g}", *label, f'"{p.status}"' if "," in p.status else p.status]
        cells.append(str(p.iterations))
        cells += [f"{m:.6g}" for m in p.motor_mass] + [f"{n:.6g}" for n in p.gear_ratio]
        cells += [f"{p.mean_energy:.6g}", f"{p.mean_duration:.6g}", f"{p.mean_cost:.6g}"]
        cells.append("yes" if p.reused else "no")
        lines.append(",".join(cells))
    return "\n".join(lines) + "\n"
