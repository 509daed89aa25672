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

from codesign.selection.margins import Check
from sessions.runs.pipeline import PipelineOutcome
from sessions.runs.thermal import ambient_temperature, fitted_temperatures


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
    """A candidate's margin to every limit, one row per check and one column per joint, its
    winding temperature, and, when no candidate was found, what to relax (hidden while there is
    neither)."""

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
            title = f"Margins to the catalogue limits ({ambient_temperature(outcome):g} °C ambient)"
            self.query_one("#margins-title", Label).update(title)
        per_joint = tuple(getattr(candidate, "margins", ()) or ())
        if per_joint:
            table.add_columns("Check", *(names[m.joint] if m.joint < len(names) else str(m.joint)
                                         for m in per_joint))  # fmt: skip
            table.add_row(
                "winding peak / max, °C",
                *(
                    f"{_celsius(m.temperature.peak)} / {_celsius(m.temperature.limit)}"
                    if m.temperature
                    else "-"
                    for m in per_joint
                ),
            )
            for check in Check:
                cells = []
                for joint_margins in per_joint:
                    margin = joint_margins.margin(check)
                    cells.append(
                        "-"
                        if margin is None or not margin.checked
                        else f"{_percent(margin.margin)} ({margin.value:.3g} of "
                        f"{margin.limit:.3g} {check.unit})"
                    )
                table.add_row(check.value, *cells)
        relax = [r.describe() for r in getattr(selection, "relaxations", ()) or ()]
        self.query_one("#margins-relax", Static).update(
            "What to relax: " + "\n".join(relax) if relax else ""
        )
        self.display = bool(relax) or table.row_count > 0
