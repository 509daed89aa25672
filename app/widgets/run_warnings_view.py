"""The Results tab's warnings: what a solver status does not say, one explained line each.

It lists what `sessions.runs.run_warnings` found (a design at its bounds or outside the catalogue
fits, tasks that missed their target, why a Table I case carries `(!)`, tasks whose 10 kHz
simulation disagrees with the prediction), and gives the other tables the short marks that
point at those lines.
"""

from __future__ import annotations

from textual.widgets import Static

from sessions.runs.run_warnings import RunWarnings

UNUSABLE_NOTE = "(!) after a Table I case: one of its solves did not reach a usable point"
"""What the `(!)` of a Table I row means, shown with the reasons whenever a row carries one."""

KIND_MARKS = {
    "at_lower_bound": "at lower bound",
    "at_upper_bound": "at upper bound",
    "outside_fits": "outside fits",
}


SHORT_MARKS = {
    "at_lower_bound": "min",
    "at_upper_bound": "max",
    "outside_fits": "fits",
}
"""The design table's cell marks (the warnings above the table say each in full): the table
fits 80 columns with six joints."""


def design_mark(warnings: RunWarnings, joint: str, quantity: str) -> str:
    """` (!) max, fits` for a design cell with warnings (at its upper bound, outside the
    fitted data), else ``."""
    kinds = [
        SHORT_MARKS[flag.kind]
        for flag in warnings.design
        if flag.joint == joint and flag.quantity == quantity
    ]
    return f" (!) {', '.join(dict.fromkeys(kinds))}" if kinds else ""


def simulation_mark(warnings: RunWarnings, index: int) -> str:
    """` (!)` after the name of a simulated task out of tolerance, else ``."""
    return " (!)" if any(item.index == index for item in warnings.simulation) else ""


def task_miss_mark(warnings: RunWarnings, index: int) -> str:
    """` (!) missed` after a co-design task that ended away from its target, else ``."""
    return " (!) missed" if any(m.index == index for m in warnings.codesign_misses) else ""


def missed_mark(warnings: RunWarnings, case: object) -> str:
    """` (N missed)` after a Table I case with tasks away from their target, else ``."""
    for found, misses in warnings.case_misses:
        if found is case:
            return f" ({len(misses)} missed)"
    return ""


class RunWarningsView(Static):
    """Every warning of the shown run, or that there are none."""

    DEFAULT_CSS = """
    RunWarningsView {
        height: auto;
        color: $warning;
        margin: 0 0 1 0;
    }
    """

    def __init__(self, **kwargs: object) -> None:
        super().__init__("", markup=False, **kwargs)  # type: ignore[arg-type]
        self.lines: tuple[str, ...] = ()
        self.display = False  # nothing to say until a run is shown

    def show(self, warnings: RunWarnings | None) -> None:
        """Show `warnings` (None: no run shown)."""
        self.lines = warnings.lines() if warnings is not None else ()
        self.display = warnings is not None
        if warnings is None:
            self.update("")
            return
        if not self.lines:
            self.update(
                "No warnings: every task reached its target, the design is inside its "
                "bounds and the fitted data, and the simulation agrees with the "
                "prediction."
            )
            return
        text = [f"Warnings ({len(self.lines)}):", *(f"! {line}" for line in self.lines)]
        if warnings.unusable:
            text.append(UNUSABLE_NOTE)
        self.update("\n".join(text))
