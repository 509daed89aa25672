"""The Results tab's multistart line: how far the co-design's starts ended apart."""

from __future__ import annotations

from textual.widgets import Static

from app.formatting import number
from codesign.studies.multistart import MultistartSpread


def multistart_text(spread: MultistartSpread | None) -> str:
    """The spread of the starts and each start's design, or `` for a single start."""
    if spread is None:
        return ""
    grid = spread.screen_points
    how = f"screened at N_p = {grid}, the best refined in full" if grid else "each in full"
    lines = [
        f"Multistart: {len(spread.starts)} starts ({how}); best {number(spread.best_cost)}, "
        f"worst {number(spread.worst_cost)}, worst/best {spread.worst_over_best:.4f}"
        + (f"; refined {number(spread.refined_cost)}" if spread.refined_cost is not None else "")
    ]
    for index, (final, cost, usable) in enumerate(
        zip(spread.designs, spread.costs, spread.usable, strict=True)
    ):
        design = "no design"
        if final is not None:
            pairs = zip(final.motor_mass, final.gear_ratio, strict=True)
            design = "  ".join(f"{m:.2f} kg / {n:.3g}" for m, n in pairs)
        mark = "*" if index == spread.best_start else " "
        lines.append(f" {mark} start {index}: {number(cost) if usable else 'not usable'}  {design}")
    return "\n".join(lines)


class MultistartView(Static):
    """The multistart spread of the shown run (empty for a single start)."""

    DEFAULT_CSS = """
    MultistartView {
        height: auto;
    }
    """

    def __init__(self, **kwargs: object) -> None:
        super().__init__("", markup=False, **kwargs)  # type: ignore[arg-type]
        self.display = False

    def show(self, spread: MultistartSpread | None) -> None:
        """Show `spread` (None: nothing)."""
        self.update(multistart_text(spread))
        self.display = spread is not None
