"""Thermal figures and check margins: the co-design's fitted motors and a selected candidate.

The numbers come from the engine (`codesign.selection.margins`, `codesign.model.thermal`) through
`sessions.runs.margin_rows`; these widgets only lay them out.
"""

from __future__ import annotations

import math
from typing import Any

from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import DataTable, Label, Static

from codesign.selection.margins import Check
from sessions.runs.margin_rows import ambient_temperature, fitted_temperatures
from sessions.runs.pipeline import PipelineOutcome


def _percent(share: float | None) -> str:
    """A margin (a share of the limit) as a signed percentage; '-' when not checked."""
    if share is None or math.isnan(share):
        return "-"
    return "runaway" if math.isinf(share) else f"{100.0 * share:+.0f} %"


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


class MarginsView(Vertical):
    """A candidate's margin to every limit per joint, its winding temperature, and, when no
    candidate was found, what to relax (hidden while there is neither)."""

    DEFAULT_CSS = "MarginsView { height: auto; display: none; }"

    def compose(self) -> ComposeResult:
        yield Label("Margins to the catalogue limits", id="margins-title", classes="section-title")
        table: DataTable[str] = DataTable(id="margins-table", cursor_type="row")
        table.add_columns("Joint", "Winding, °C", "Max, °C", "Thermal", "Smallest other margin")
        yield table
        yield Static("", id="margins-relax", markup=False)

    def show(self, outcome: PipelineOutcome | None, candidate: Any | None) -> None:
        """Show `candidate`'s margins (None: none shown) and the selection's relax lines."""
        table = self.query_one("#margins-table", DataTable)
        table.clear()
        selection = getattr(outcome, "selection", None) if outcome else None
        names = outcome.inputs.robot.joint_names if outcome else ()
        if outcome is not None:
            title = f"Margins to the catalogue limits ({ambient_temperature(outcome):g} °C ambient)"
            self.query_one("#margins-title", Label).update(title)
        for joint, margins in enumerate(getattr(candidate, "margins", ()) or ()):
            temperature = margins.margin(Check.WINDING_TEMPERATURE)
            others = [m for m in margins.margins if m.checked and m is not temperature]
            smallest = min(others, key=lambda m: m.margin, default=None)
            table.add_row(
                names[joint] if joint < len(names) else str(joint),
                _celsius(margins.temperature.peak if margins.temperature else None),
                _celsius(margins.temperature.limit if margins.temperature else None),
                _percent(temperature.margin if temperature is not None else None),
                f"{smallest.check.value} {_percent(smallest.margin)}" if smallest else "-",
            )
        relax = [r.describe() for r in getattr(selection, "relaxations", ()) or ()]
        self.query_one("#margins-relax", Static).update(
            "What to relax: " + "\n".join(relax) if relax else ""
        )
        self.display = bool(relax) or table.row_count > 0
