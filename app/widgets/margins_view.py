"""Thermal figures and check margins: the co-design's fitted motors and a selected candidate.

The numbers come from the engine (`codesign.selection.margins`, `codesign.model.thermal`) through
`sessions.runs.report` and `sessions.runs.thermal`; these widgets only lay them out.
"""

from __future__ import annotations

import math
from typing import Any

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import DataTable, Label, Static

from codesign.numbers import fixed, signed_percent
from codesign.selection.margins import Check
from sessions.runs.pipeline import PipelineOutcome
from sessions.runs.thermal import ambient_temperature, fitted_temperatures


def _percent(share: float | None) -> str:
    """A margin (a share of the limit) as a signed percentage; '-' when not checked."""
    if share is None or math.isnan(share):
        return "-"
    return "runaway" if math.isinf(share) else signed_percent(share)


def _celsius(value: float | None) -> str:
    if value is None or math.isnan(value):
        return "-"
    return "runaway" if math.isinf(value) else f"{value:.1f}"


class FittedThermalTable(Vertical):
    """Predicted winding temperature per joint of the co-design's continuous motors (hidden
    until a co-design gives one)."""

    DEFAULT_CSS = "FittedThermalTable { height: auto; display: none; }"

    def compose(self) -> ComposeResult:
        yield Label("Winding temperature (fitted motors)", classes="section-title")
        table: DataTable[str] = DataTable(id="fitted-thermal", cursor_type="row")
        table.add_columns("Joint", "Peak, °C", "Steady, °C", "Max, °C", "Margin", "Figures of")
        yield table

    def show(self, outcome: PipelineOutcome | None) -> None:
        """Fill the table from the outcome's co-design (empty without one)."""
        table = self.query_one("#fitted-thermal", DataTable)
        table.clear()
        found = fitted_temperatures(outcome) if outcome is not None else ()
        self.display = bool(found)
        names = outcome.inputs.robot.joint_names if outcome is not None else ()
        for fitted in found:
            t, reference = fitted.temperature, fitted.reference
            table.add_row(
                names[fitted.joint],
                _celsius(t.peak),
                _celsius(t.steady),
                _celsius(t.limit),
                _percent(t.margin),
                f"{reference.part_number} ({reference.mass:.3g} kg)",
            )


TIGHTEST = "◀"
"""Marks each joint's tightest margin (the title says so: the table fits 80 columns)."""


def margin_rows(joint_margins: Any) -> list[tuple[str, str, str]]:
    """(check, margin, asked of limit) rows of one joint: its winding temperature, then every
    check made, the tightest margin marked (four columns fit 80 columns with any joint count)."""
    temperature = joint_margins.temperature
    rows = [
        (
            "winding steady / peak",
            "",
            f"{_celsius(temperature.steady)} / {_celsius(temperature.peak)} °C"
            if temperature
            else "no thermal data",
        )
    ]
    checked = [
        margin
        for check in Check
        if (margin := joint_margins.margin(check)) is not None and margin.checked
    ]
    finite = [m for m in checked if not math.isnan(m.margin)]
    tightest = min(finite, key=lambda m: m.margin) if finite else None
    for margin in checked:
        mark = f" {TIGHTEST}" if margin is tightest else ""
        rows.append(
            (
                margin.check.value,
                _percent(margin.margin) + mark,
                f"{fixed(margin.value)} of {fixed(margin.limit)} {margin.check.unit}",
            )
        )
    return rows


class MarginsView(Vertical):
    """A candidate's margin to every limit, rows of checks per joint (its winding temperature
    first, the tightest marked), and, when no candidate was found, what to relax (hidden while
    there is neither)."""

    DEFAULT_CSS = "MarginsView { height: auto; display: none; }"

    def compose(self) -> ComposeResult:
        yield Label("Margins to the catalogue limits", id="margins-title", classes="section-title")
        yield DataTable(id="margins-table", cursor_type="row")
        yield Static("", id="margins-relax", markup=False)

    def show(self, outcome: PipelineOutcome | None, candidate: Any | None) -> None:
        """Show `candidate`'s margins (None: none shown) and the selection's relax lines."""
        table: DataTable[str] = self.query_one("#margins-table", DataTable)
        table.clear(columns=True)
        selection = getattr(outcome, "selection", None) if outcome else None
        names = outcome.inputs.robot.joint_names if outcome else ()
        if outcome is not None:
            title = (
                f"Margins to the catalogue limits ({ambient_temperature(outcome):g} °C ambient; "
                f"{TIGHTEST} tightest per joint)"
            )
            self.query_one("#margins-title", Label).update(title)
        per_joint = tuple(getattr(candidate, "margins", ()) or ())
        if per_joint:
            table.add_columns("Joint", "Check", "Margin", "Asked of limit")
            for joint_margins in per_joint:
                joint = names[joint_margins.joint] if joint_margins.joint < len(names) else ""
                for cells in margin_rows(joint_margins):
                    table.add_row(joint, *cells)
                    joint = ""  # the joint on its first row only, so the joints stand out
        relax = [r.describe() for r in getattr(selection, "relaxations", ()) or ()]
        self.query_one("#margins-relax", Static).update(
            "What to relax: " + "\n".join(relax) if relax else ""
        )
        self.display = bool(relax) or table.row_count > 0
