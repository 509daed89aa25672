"""What "visible" means for the layout tests: on screen and not hidden by a parent's clip."""

from __future__ import annotations

from textual.errors import NoWidget
from textual.screen import Screen
from textual.widget import Widget


def fully_visible(screen: Screen, widget: Widget) -> bool:
    """Whether all of `widget` shows on `screen`: inside the screen, inside every scrolling or
    clipping ancestor's visible area, and the widget painted at its corners is `widget` (or one
    of its children), not something on top of it."""
    region = widget.region
    if not region.width or not region.height or not screen.region.contains_region(region):
        return False
    for ancestor in widget.ancestors:
        if isinstance(ancestor, Widget) and ancestor is not screen:
            if not ancestor.region.contains_region(region):
                return False
    corners = ((region.x, region.y), (region.right - 1, region.bottom - 1))
    for x, y in corners:
        try:
            found, _ = screen.get_widget_at(x, y)
        except NoWidget:  # nothing painted there
            return False
        if found is not widget and widget not in found.ancestors:
            return False
    return True
