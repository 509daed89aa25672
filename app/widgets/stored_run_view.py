"""A reopened stored run in the Results and Selection views: the banner naming the run, and
the rows and text filled from its stored summaries (`sessions.runs.stored_view`)."""

from __future__ import annotations

import re
from collections import Counter

from textual.message import Message
from textual.widgets import DataTable

from app.formatting import number, percent_change
from codesign.selection.feasibility import ACTIVE_TOLERANCE
from sessions.runs.run_warnings import not_optimum_warning
from sessions.runs.stored_view import StoredRunView


class LatestRunRequested(Message):
    """The user wants the latest run back in Results and Selection (key l)."""


def banner_text(view: StoredRunView) -> str:
    """Which run is shown, with the settings it ran with, and the way back."""
    settings = view.results.settings
    return (
        f"Stored run {view.run_id} of {view.started_at:%Y-%m-%d %H:%M} UTC ({view.status}): "
        f"{settings.robot}, N_t {_known(settings.tasks)}, N_p {_known(settings.points)}, "
        f"w_t {number(settings.w_t)}   l: latest run"
    )


def _known(value: int | None) -> str:
    return "?" if value is None else str(value)


def results_status(view: StoredRunView) -> str:
    """The status lines of the Results view for a stored run."""
    stages = "  ".join(
        f"{name} {status.replace('_', ' ')} {wall:.1f}s" for name, status, wall in view.stages
    )
    lines = [f"Run {view.run_id}: {view.status}   {stages or 'no stage finished'}"]
    solve = view.codesign
    if solve:
        lines.append(
            f"Co-design {solve.get('status', '?')} in {solve.get('iterations', '?')} iterations, "
            f"{number(solve.get('wall_s'), 3)} s; total cost {number(solve.get('total_cost'))}; "
            f"max dynamics residual {_exp(solve.get('max_dynamics_residual_Nm'))} N·m; max "
            f"constraint violation {_exp(solve.get('max_constraint_violation'))}"
        )
        warning = not_optimum_warning(
            str(solve.get("status", "")),
            solve.get("iterations"),
            solve.get("max_constraint_violation"),
        )
        if warning:
            lines.append(f"! {warning}")
    lines.extend(f"! {warning}" for warning in view.design_warnings)
    lines.append(
        "The store keeps summaries, not the solves: no torque-speed plot or energy split for "
        "a stored run (o on History loads its settings to run it again)."
    )
    return "\n".join(lines)


def _exp(value: object) -> str:
    return f"{value:.1e}" if isinstance(value, int | float) else "-"


def fill_design(table: DataTable[str], view: StoredRunView) -> None:
    for joint, mass, ratio in view.results.design:
        table.add_row(joint, number(mass, 3), number(ratio, 3), "-", "-")
    if not view.results.design:
        table.add_row("co-design not stored", "", "", "", "")


def fill_tasks(table: DataTable[str], view: StoredRunView) -> None:
    for task in view.tasks:
        table.add_row(
            task.name,
            number(task.energy),
            number(task.duration),
            number(task.cost),
            number(1e3 * task.position_error, 3),
        )


def fill_cases(table: DataTable[str], view: StoredRunView) -> None:
    cases = view.results.cases
    if not cases:
        table.add_row("Table I comparison was not stored", "", "", "", "")
        return
    baseline = cases[0][1]
    for title, energy, duration, cost in cases:
        table.add_row(
            title, number(energy), number(duration), number(cost), percent_change(energy, baseline)
        )


def fill_simulation(table: DataTable[str], view: StoredRunView) -> None:
    if view.simulation_medians is None:
        table.add_row("Simulation was not stored", "", "", "", "", "")
        return
    energy, cost = view.simulation_medians
    table.add_row("median error", f"{energy:.1%}", "", f"{cost:.1%}", "", "")
    for task in view.simulation:
        table.add_row(
            task.name,
            number(task.energy),
            number(task.predicted_energy),
            number(task.cost),
            number(task.predicted_cost),
            "-",
        )


def active_limits_line(described: list[str]) -> str:
    """Which limits the candidate's re-optimised trajectories ride on, saying what was checked
    (`codesign.selection.feasibility.active_constraints`): none is a computed answer."""
    checked = (
        f"motor torque, power and voltage limits within {ACTIVE_TOLERANCE:.1%} on any node of "
        "the re-optimised tasks"
    )
    if not described:
        return f"Active limits: none ({checked})"
    return f"Active limits ({checked}): {'; '.join(described)}"


def reason_kind(reason: str) -> str:
    """What kind of check rejected a pair ("peak joint torque", ...), without joint or numbers."""
    text = reason.split(": ", 1)[-1]
    return re.split(r"\s[\d(|]", text, maxsplit=1)[0]


def selection_text(view: StoredRunView) -> str:
    """The Selection view of a stored run: its ranking, or why nothing was feasible."""
    status = view.selection_status
    if not status:
        return "Selection did not run in this stored run."
    rejected = Counter(reason_kind(r.reason) for r in view.rejections)
    reasons = "; ".join(f"{kind} ({n})" for kind, n in rejected.most_common(4))
    if not view.candidates:
        if view.rejections:
            return (
                f"Selection ran and found no feasible design: all {len(view.rejections)} "
                f"combinations were rejected: {reasons}"
            )
        return f"Selection {status.replace('_', ' ')}: {view.selection_reason or 'no candidate'}"
    lines = [f"{len(view.candidates)} ranked catalogue designs (the store keeps no margins):"]
    for candidate in view.candidates[:3]:
        lines.append(
            f"Rank {candidate.rank}: total cost {number(candidate.total_cost)}, mean energy "
            f"{number(candidate.mean_energy)} J, actuator mass {number(candidate.mass, 3)} kg"
        )
        lines.extend(f"  {part}" for part in candidate.parts)
        lines.append(f"  {active_limits_line(list(candidate.active))}")
        lines.extend(f"  ! Exceeds: {violation}" for violation in candidate.violations)
    if view.rejections:
        lines.append(f"Rejected: {len(view.rejections)} combinations: {reasons}")
    return "\n".join(lines)
