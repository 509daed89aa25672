"""A PlotextPlot that rebuilds its picture only when its data, size or theme changed."""

from __future__ import annotations

from rich.console import RenderableType
from rich.text import Text
from textual_plotext import PlotextPlot


class CachedPlot(PlotextPlot):
    """PlotextPlot rebuilds the chart on every render, which every layout of the screen asks
    for; a build takes tens of ms, so this keeps the last picture until `changed` is called."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self._version = 0
        self._cached: tuple[tuple[object, ...], Text] | None = None

    def changed(self) -> None:
        """The data changed: rebuild at the next render."""
        self._version += 1
        self.refresh()

    def render(self) -> RenderableType:
        """The cached picture, or a fresh build when data, size or theme changed."""
        key = (self._version, self.size, self.app.theme, self.theme)
        if self._cached is None or self._cached[0] != key:
            picture = super().render()
            assert isinstance(picture, Text)
            self._cached = (key, picture)
        return self._cached[1]
