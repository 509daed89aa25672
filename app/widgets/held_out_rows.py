"""Table I's held-out validation rows: each design's mean on tasks it was not optimised for."""

from __future__ import annotations

from app.formatting import number, percent_change
from codesign.studies.compare import CaseComparison
from codesign.studies.validation import VALIDATION_TITLES


def held_out_rows(comparison: CaseComparison) -> list[tuple[str, str, str, str, str]]:
    """(case, energy, duration, cost, energy vs the held-out baseline) per validated design;
    empty when the run drew no held-out tasks."""
    validation = comparison.validation
    if validation is None:
        return []
    baseline = validation.row("baseline")
    rows = []
    for row in validation.rows:
        missed = f" ({len(row.misses)} missed)" if row.misses else ""
        usable = "" if row.result.status.usable else " (!)"
        title = f"{VALIDATION_TITLES[row.label]}, {len(validation.tasks)} tasks{usable}{missed}"
        change = percent_change(row.mean_energy, baseline.mean_energy) if baseline else "-"
        rows.append(
            (title, number(row.mean_energy), number(row.mean_duration), number(row.mean_cost),
             change)
        )  # fmt: skip
    return rows
