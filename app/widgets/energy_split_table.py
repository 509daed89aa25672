"""Where the energy goes: the exact split of every case's energy (mean and per task), in J.

Rows: each case of Table I (its mean over tasks), followed by its tasks. Columns: copper loss,
gear and Coulomb loss, viscous work, net mechanical work, braking power not credited, and the
total (the reported energy; the split sums to it exactly, `codesign.ocp.energy_split`).
"""

from __future__ import annotations

import textwrap

from textual.widgets import DataTable

from app.formatting import number
from codesign.ocp.energy_split import SPLIT_FIELDS, EnergySplit, mean_split
from codesign.studies.compare import CASE_TITLES, CaseComparison

SPLIT_COLUMNS = {
    "copper": "Copper",
    "gear_coulomb": "Gear",
    "viscous": "Visc.",
    "mechanical": "Mech.",
    "negative_discarded": "Brake",
}
"""Column title of each `EnergySplit` field, short so that the table fits 80 columns
(`LEGEND` spells them out)."""
LEGEND = (
    "In J. Gear: gear and Coulomb loss, Visc.: viscous work, Mech.: net mechanical work, "
    "Brake: braking power not credited; Total is the energy reported above."
)
LABEL_WIDTH = 20
"""The case or task column wraps its text at this many characters (it was 37 wide)."""


class EnergySplitTable(DataTable[str]):
    """The energy split of a comparison; `show` fills it."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__(cursor_type="row", zebra_stripes=True, **kwargs)  # type: ignore[arg-type]
        self.add_columns("Case / task", *(SPLIT_COLUMNS[name] for name in SPLIT_FIELDS), "Total")

    def _row(self, label: str, split: EnergySplit) -> None:
        indent = " " * (len(label) - len(label.lstrip()))
        lines = textwrap.wrap(
            label.strip(), LABEL_WIDTH, initial_indent=indent, subsequent_indent=indent
        )
        self.add_row(
            "\n".join(lines),
            *(number(getattr(split, name)) for name in SPLIT_FIELDS),
            number(split.total),
            height=None,  # a long case title or task name takes two lines
        )

    def show(self, comparison: CaseComparison | None) -> None:
        """Fill the table from `comparison` (cleared first; a note when there is nothing)."""
        self.clear()
        cases = [case for case in comparison.cases if case.energy_splits] if comparison else []
        if not cases:
            self.add_row("Table I was not run", *([""] * (len(SPLIT_FIELDS) + 1)))
            return
        for case in cases:
            self._row(f"{CASE_TITLES[case.case]} (mean)", mean_split(case.energy_splits))
            names = [task.name for solve in case.solves for task in solve.tasks]
            for name, split in zip(names, case.energy_splits, strict=False):
                self._row(f"  {name}", split)
