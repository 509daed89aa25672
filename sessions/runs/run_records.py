"""Stored runs as a user reads them: what each was started with, its stored results, and two
runs side by side (the History view shows these; nothing here touches a UI).

A run's settings come from the session text it was started with (the store keeps a snapshot),
read by the session parser; a text the parser no longer accepts (a URDF since moved, an older
hand edit) is read key by key instead, unknown values shown as unknown, so every run lists.
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from codesign.errors import CodesignError
from codesign.numbers import signed_percent
from codesign.studies.compare import CASE_TITLES, Case
from sessions.runs.run_diff import parts_rows, setting_differences
from sessions.store_records import StoredRun
from sessions.toml_io import session_from_text

STUDY_STAGE_PREFIX = "study:"
"""Stages of a study's points are named "study:<kind>:<value>" (`sessions.runs.studies`)."""
STUDY_VARIES = {"wt": "w_t", "nt": "N_t", "np": "N_p", "single": "single task"}
"""What each study kind varies, as History names it (a kind not listed: its own name)."""


@dataclass(frozen=True, slots=True)
class StudyMark:
    """A stored run that holds a study's points rather than pipeline stages."""

    kind: str
    """The study kind's value ("wt", "nt", "np", "single", "families")."""
    points: int
    """Points this run solved and stored (points reused from earlier runs are not in it)."""

    @property
    def varies(self) -> str:
        """What it varies: "w_t", "N_t", "N_p", "single task", "families"."""
        return STUDY_VARIES.get(self.kind, self.kind)

    def __str__(self) -> str:
        return f"study {self.varies}, {self.points} point{'' if self.points == 1 else 's'}"


def study_mark(run: StoredRun) -> StudyMark | None:
    """The study `run` holds (None: a pipeline run, or one stopped before its first stage)."""
    names = [stage.name for stage in run.stages]
    if not names or not all(name.startswith(STUDY_STAGE_PREFIX) for name in names):
        return None
    return StudyMark(names[0].split(":")[1], len(names))


@dataclass(frozen=True, slots=True)
class RunSettings:
    """The settings that tell runs apart: robot, N_t, N_p, w_t (None: not readable)."""

    robot: str
    """The bundled robot's name or the URDF's file name."""
    tasks: int | None
    points: int | None
    w_t: float | None
    """J/s."""


def run_settings(spec_toml: str, base_dir: Path | None = None) -> RunSettings:
    """What a stored run was started with."""
    try:
        spec = session_from_text(spec_toml, "stored run", base_dir=base_dir)
    except CodesignError:
        return _raw_settings(spec_toml)
    return RunSettings(
        _robot_name(spec.robot.urdf),
        spec.tasks.count,
        spec.transcription.points,
        spec.weights.w_t,
    )


def _robot_name(urdf: str) -> str:
    return Path(urdf).name if urdf.endswith(".urdf") else urdf


def _raw_settings(spec_toml: str) -> RunSettings:
    """The settings read key by key from a text the parser refuses."""
    try:
        data = tomllib.loads(spec_toml)
    except tomllib.TOMLDecodeError:
        return RunSettings("?", None, None, None)

    def table(name: str) -> Mapping[str, Any]:
        value = data.get(name, {})
        return value if isinstance(value, Mapping) else {}

    tasks = table("tasks")
    listed, generate = tasks.get("list", []), tasks.get("generate", {})
    count = len(listed) if isinstance(listed, list) else 0
    if isinstance(generate, Mapping) and isinstance(generate.get("count"), int):
        count += generate["count"]
    points, w_t = table("transcription").get("points"), table("weights").get("w_t")
    return RunSettings(
        _robot_name(str(table("robot").get("urdf", "?"))),
        count or None,
        points if isinstance(points, int) else None,
        float(w_t) if isinstance(w_t, int | float) else None,
    )


@dataclass(frozen=True, slots=True)
class RunResults:
    """A stored run's results, as its stage summaries hold them."""

    settings: RunSettings
    design: tuple[tuple[str, float, float], ...]
    """(joint, motor mass in kg, gear ratio) of the co-design; empty if it did not finish."""
    cases: tuple[tuple[str, float, float, float], ...]
    """Table I: (case title, mean energy J, mean duration s, mean cost)."""
    tasks: tuple[tuple[str, float, float, float], ...]
    """Per task of the co-design: (name, energy J, duration s, cost)."""
    codesign_status: str
    """The co-design stage's status ("" when it did not finish)."""
    setting_changes: tuple[tuple[str, object, object], ...] = ()
    """Against another run (`against`): (key, this run's value, the other's) for every other
    setting that differs (`sessions.runs.run_diff`); empty otherwise."""
    parts_changes: tuple[tuple[str, object, object], ...] = ()
    """Against another run: the parts each selected, per joint."""


def _float(value: object) -> float:
    return float(value) if isinstance(value, int | float) else math.nan


def run_results(run: StoredRun, base_dir: Path | None = None) -> RunResults:
    """The results of `run` from its stored stage summaries."""
    stored = {stage.name: stage for stage in run.stages}
    codesign = stored["codesign"].summary if "codesign" in stored else {}
    design = tuple(
        (str(row["joint"]), _float(row.get("motor_mass_kg")), _float(row.get("gear_ratio")))
        for row in codesign.get("design", [])
    )
    tasks = tuple(
        (str(t["name"]), _float(t.get("energy_J")), _float(t.get("duration_s")), _float(t["cost"]))
        for t in codesign.get("tasks", [])
    )
    compare = stored["compare"].summary if "compare" in stored else {}
    cases = tuple(
        (
            CASE_TITLES[Case(key)] if key in Case._value2member_map_ else key,
            _float(case.get("energy_J")),
            _float(case.get("duration_s")),
            _float(case.get("cost")),
        )
        for key, case in compare.get("cases", {}).items()
    )
    status = stored["codesign"].status if "codesign" in stored else ""
    return RunResults(run_settings(run.spec_toml, base_dir), design, cases, tasks, status)


@dataclass(frozen=True, slots=True)
class ComparedRow:
    """One quantity of two runs side by side."""

    quantity: str
    first: str
    second: str
    change: str
    """second - first, relative where both are numbers ("" when not comparable)."""


def _cell(value: object) -> str:
    if value is None:
        return "?"
    if isinstance(value, float):
        return "-" if math.isnan(value) else f"{value:.4g}"
    return str(value)


def _change(first: object, second: object) -> str:
    numbers = all(isinstance(v, int | float) and not isinstance(v, bool) for v in (first, second))
    if not numbers or first == second:
        return "" if numbers or first == second else "differs"
    if _cell(first) == _cell(second):
        return ""  # a difference the shown digits hide: blank, as for equal values
    a, b = float(first), float(second)  # type: ignore[arg-type]
    if math.isnan(a) or math.isnan(b):
        return ""
    if a == 0.0:
        return f"{b - a:+.4g}"
    return signed_percent((b - a) / abs(a), 1)


def against(first: StoredRun, second: StoredRun, base_dir: Path | None = None) -> RunResults:
    """The results of `first` with what its settings and selected parts differ in from
    `second`'s (`compare_runs` lists those after robot, N_t, N_p and w_t)."""
    return replace(
        run_results(first, base_dir),
        setting_changes=tuple(setting_differences(first.spec_toml, second.spec_toml)),
        parts_changes=tuple(parts_rows(first, second)),
    )


def compare_runs(first: RunResults, second: RunResults) -> tuple[ComparedRow, ...]:
    """Settings (robot, N_t, N_p, w_t, then every other one that differs), co-design status,
    design per joint, selected parts and Table I of two runs, side by side."""
    rows: list[tuple[str, object, object]] = [
        ("robot", first.settings.robot, second.settings.robot),
        ("N_t", first.settings.tasks, second.settings.tasks),
        ("N_p", first.settings.points, second.settings.points),
        ("w_t, J/s", first.settings.w_t, second.settings.w_t),
        *first.setting_changes,
        (
            "co-design",
            first.codesign_status or "not finished",
            second.codesign_status or "not finished",
        ),
    ]
    rows += _keyed(first.design, second.design, ("motor mass, kg", "gear ratio"))
    rows += first.parts_changes
    rows += _keyed(first.cases, second.cases, ("energy, J", "duration, s", "cost"))
    return tuple(ComparedRow(q, _cell(a), _cell(b), _change(a, b)) for q, a, b in rows)


def _keyed(
    first: Sequence[tuple[Any, ...]], second: Sequence[tuple[Any, ...]], names: tuple[str, ...]
) -> list[tuple[str, object, object]]:
    """Rows keyed by their first cell (a joint, a case), for both runs (None where absent)."""
    a = {row[0]: row[1:] for row in first}
    b = {row[0]: row[1:] for row in second}
    keys = [*a, *(key for key in b if key not in a)]
    return [
        (f"{key}: {name}", a[key][i] if key in a else None, b[key][i] if key in b else None)
        for key in keys
        for i, name in enumerate(names)
    ]
