"""A selection list whose ticks read `[x]` and `[ ]`, not a coloured block only."""

from __future__ import annotations

from typing import TypeVar

from rich.segment import Segment
from textual.strip import Strip
from textual.widgets import SelectionList
from textual.widgets.option_list import OptionDoesNotExist

Value = TypeVar("Value")

TICKED, UNTICKED = "[x]", "[ ]"


class TickList(SelectionList[Value]):
    """`SelectionList` drawing each option's state as text (three cells, as Textual's button)."""

    def render_line(self, y: int) -> Strip:
        line = super().render_line(y)
        _, scroll_y = self.scroll_offset
        try:
            option = self.get_option_at_index(scroll_y + y)
        except OptionDoesNotExist:
            return line
        segments = list(line)
        if len(segments) < 4:
            return line
        mark = TICKED if option.value in self._selected else UNTICKED
        button = segments[1].style  # carries the option index a click needs
        return Strip([Segment(mark, button), *segments[3:]], line.cell_length)
