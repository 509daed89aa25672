"""A stored run's results laid out for the designer's Results and Selection views (reopening a
past run): its settings, co-design, Table I, simulation check and ranking, read from the stage
summaries the pipeline stored (`sessions.runs.report` decides their layout). Runs stored before
the report had one layout keep theirs: their ranked designs (`total_cost`, `mean_energy_J`,
`mean_duration_s`) and multistart spread (`starts` as a list) are read as today's rows.

The store keeps summaries and the co-design's trajectories, not the solves themselves, so a
reopened run has no torque-speed plot and no candidate margins; the views say so.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from datetime import datetime
from pathlib import Path
from typing import Any

from codesign.ocp.results import SolveStatus
from sessions.runs.run_records import STUDY_STAGE_PREFIX, RunResults, run_results
from sessions.store import open_store
from sessions.store_records import RunStatus, StoredRun


def _float(value: object) -> float:
    return float(value) if isinstance(value, int | float) else math.nan


@dataclass(frozen=True, slots=True)
class StoredTask:
    """One task of the stored co-design."""

    name: str
    energy: float
    """J."""
    duration: float
    """s."""
    cost: float
    position_error: float
    """m."""


@dataclass(frozen=True, slots=True)
class StoredSimulatedTask:
    """One task of the stored simulation check."""

    name: str
    energy: float
    """Simulated, J."""
    predicted_energy: float
    """J."""
    cost: float
    predicted_cost: float


@dataclass(frozen=True, slots=True)
class StoredCandidate:
    """One ranked catalogue design of the stored selection."""

    rank: int
    total_cost: float
    mean_energy: float
    """J."""
    mean_duration: float
    """s."""
    mass: float
    """Actuator mass, kg."""
    parts: tuple[str, ...]
    """Per joint: "joint: motor <part> + gearhead <part>, ratio <n>"."""
    active: tuple[str, ...]
    """The limits its trajectories ride on, described."""
    violations: tuple[str, ...]


@dataclass(frozen=True, slots=True)
class StoredRejection:
    """A catalogue motor or pair the stored selection left out, and why."""

    joint: str
    motor_part: str
    gearhead_part: str
    reason: str


@dataclass(frozen=True, slots=True)
class StoredRunView:
    """What the Results and Selection views show of a stored run."""

    run_id: int
    started_at: datetime
    """UTC."""
    status: str
    """The run's status (finished, cancelled, ...)."""
    results: RunResults
    """Settings, design, Table I and per-task results (`run_records.run_results`)."""
    stages: tuple[tuple[str, str, float], ...]
    """(stage, status, wall time in s) of every stored stage, in run order."""
    codesign: Mapping[str, Any]
    """The co-design's solve summary (status, iterations, wall_s, residuals; empty if none)."""
    tasks: tuple[StoredTask, ...]
    design_warnings: tuple[str, ...]
    simulation: tuple[StoredSimulatedTask, ...]
    simulation_medians: tuple[float, float] | None
    """Median relative error of energy and of cost (None: the check did not run)."""
    selection_status: str
    """The selection stage's status ("" when it did not run)."""
    selection_reason: str
    candidates: tuple[StoredCandidate, ...]
    rejections: tuple[StoredRejection, ...]
    multistart: Mapping[str, Any]
    """The co-design's multistart spread as `sessions.runs.report.multistart_rows` lays it out
    (empty with one start)."""


def _first(row: Mapping[str, Any], *keys: str) -> object:
    """The value of the first of `keys` that `row` has (today's name first, then older ones)."""
    return next((row[key] for key in keys if key in row), None)


def _candidate(row: Mapping[str, Any]) -> StoredCandidate:
    parts = tuple(
        f"{p['joint']}: motor {p['motor']} + gearhead {p['gearhead']}, ratio {p['ratio']:.4g}"
        for p in row.get("parts", [])
    )
    return StoredCandidate(
        int(row.get("rank") or 0),
        _float(_first(row, "cost", "total_cost")),
        _float(_first(row, "energy_J", "mean_energy_J")),
        _float(_first(row, "duration_s", "mean_duration_s")),
        _float(row.get("actuator_mass_kg")),
        parts,
        tuple(str(text) for text in row.get("active_constraints", [])),
        tuple(str(text) for text in row.get("limit_violations", [])),
    )


_USABLE = frozenset(status.value for status in SolveStatus if status.usable)


def stored_multistart(codesign: Mapping[str, Any]) -> Mapping[str, Any]:
    """The stored co-design's multistart rows (empty with one start).

    A run stored before the run report kept `best`, `relative_spread` and `starts` as a list of
    {start, initial_motor_mass_kg, initial_gear_ratio, status, iterations, total_cost, design};
    it is converted to today's rows.
    """
    multistart = codesign.get("multistart", {})
    if not isinstance(multistart.get("starts"), list):
        return multistart
    names = [row["joint"] for row in codesign.get("design", [])]
    designs = [
        {
            "start": start["start"],
            "usable": start["status"] in _USABLE,
            "cost": start["total_cost"],
            "initial": [
                {"joint": name, "motor_mass_kg": mass, "gear_ratio": ratio}
                for name, mass, ratio in zip(
                    names, start["initial_motor_mass_kg"], start["initial_gear_ratio"], strict=True
                )
            ],
            "final": start["design"],
        }
        for start in multistart["starts"]
    ]
    return {
        "starts": len(designs),
        "screen_points": multistart.get("screen_points"),
        "seed": multistart.get("seed"),
        "best_start": multistart.get("best"),
        "best_cost": multistart.get("best_cost"),
        "worst_cost": multistart.get("worst_cost"),
        "worst_over_best": multistart.get("worst_over_best"),
        "refined_cost": multistart.get("refined_cost"),
        "designs": designs,
    }


def stored_view(run: StoredRun, base_dir: Path | None = None) -> StoredRunView:
    """The views of `run` (loaded with or without its arrays)."""
    stored = {stage.name: stage for stage in run.stages}

    def summary(name: str) -> Mapping[str, Any]:
        return stored[name].summary if name in stored else {}

    codesign, simulation, select = summary("codesign"), summary("simulate"), summary("select")
    tasks = tuple(
        StoredTask(
            str(t.get("name", "")),
            _float(t.get("energy_J")),
            _float(t.get("duration_s")),
            _float(t.get("cost")),
            _float(t.get("position_error_m")),
        )
        for t in codesign.get("tasks", [])
    )
    simulated = tuple(
        StoredSimulatedTask(
            str(t.get("name", "")),
            _float(t.get("simulated_energy_J")),
            _float(t.get("predicted_energy_J")),
            _float(t.get("simulated_cost")),
            _float(t.get("predicted_cost")),
        )
        for t in simulation.get("tasks", [])
    )
    medians = (
        (
            _float(simulation.get("energy_rel_error_median")),
            _float(simulation.get("cost_rel_error_median")),
        )
        if "simulate" in stored and simulation.get("tasks")
        else None
    )
    return StoredRunView(
        run_id=run.info.run_id,
        started_at=run.info.started_at,
        status=run.info.status.value,
        results=run_results(run, base_dir),
        stages=tuple((stage.name, stage.status, stage.wall_s) for stage in run.stages),
        codesign={k: v for k, v in codesign.items() if not isinstance(v, list | dict)},
        tasks=tasks,
        design_warnings=tuple(
            str(w.get("message", "")) for w in codesign.get("design_warnings", [])
        ),
        simulation=simulated,
        simulation_medians=medians,
        selection_status=stored["select"].status if "select" in stored else "",
        selection_reason=str(select.get("reason", "")),
        candidates=tuple(_candidate(row) for row in select.get("ranked", [])),
        rejections=tuple(
            StoredRejection(
                str(r.get("joint", "")),
                str(r.get("motor", "")),
                str(r.get("gearhead", "")),
                str(r.get("reason", "")),
            )
            for r in select.get("rejections", [])
        ),
        multistart=stored_multistart(codesign),
    )


def is_pipeline_run(run: StoredRun) -> bool:
    """Whether `run` stored pipeline stages (a study stores only its points)."""
    return any(not stage.name.startswith(STUDY_STAGE_PREFIX) for stage in run.stages)


def load_stored_view(store_path: Path, run_id: int | None = None) -> StoredRunView | None:
    """Run `run_id` of the store at `store_path` as views; None: its latest finished run with
    pipeline stages (studies and runs stopped before their first stage are passed over), or
    its latest such run when none finished. None when the store does not exist or holds no
    such run.

    Raises:
        CodesignError: The store cannot be read, or has no run `run_id`.
    """
    if not store_path.exists():
        return None
    with open_store(store_path) as store:
        if run_id is not None:
            return stored_view(store.load_run(run_id, arrays=False), store_path.parent)
        latest: StoredRun | None = None
        for info in sorted(store.list_runs(), key=lambda info: -info.run_id):
            run = store.load_run(info.run_id, arrays=False)
            if not is_pipeline_run(run):
                continue
            if info.status is RunStatus.FINISHED:
                return stored_view(run, store_path.parent)
            latest = latest or run
    return stored_view(latest, store_path.parent) if latest is not None else None


def runs_after(store_path: Path, run_id: int) -> tuple[tuple[int, str], ...]:
    """(run id, status) of the pipeline runs stored after `run_id`, newest first (those that
    did not finish, when `run_id` is the latest finished one)."""
    if not store_path.exists():
        return ()
    with open_store(store_path) as store:
        infos = sorted(store.list_runs(), key=lambda info: -info.run_id)
        return tuple(
            (info.run_id, info.status.value)
            for info in infos
            if info.run_id > run_id and is_pipeline_run(store.load_run(info.run_id, arrays=False))
        )
