"""Solver convergence: objective, primal and dual infeasibility against iteration (log scale)."""

from __future__ import annotations

import math
from collections.abc import Sequence

from app.widgets.cached_plot import CachedPlot
from app.widgets.study_plot import LINE_COLOURS, legend_text
from codesign.ocp.results import IterationReport

SERIES = (
    ("objective", "objective"),
    ("primal_infeasibility", "inf_pr"),
    ("dual_infeasibility", "inf_du"),
)
"""(IterationReport attribute, label) of the lines, in `LINE_COLOURS` order."""
OUTER_SERIES = (
    ("objective", "objective"),
    ("primal_infeasibility", "violation"),
    ("dual_infeasibility", "proj_grad"),
    ("step_size", "radius"),
)
"""The decomposed co-design's outer iterations (`app.widgets.iteration_log`)."""
LEGEND = legend_text([label for _, label in SERIES])
"""The key shown under the chart (plotext draws its own over the data)."""
OUTER_LEGEND = legend_text([label for _, label in OUTER_SERIES])


def series_of(solver: str) -> tuple[tuple[str, str], ...]:
    """The lines drawn for `solver`'s iterations."""
    return OUTER_SERIES if solver == "decomposed" else SERIES


def legend_of(solver: str) -> str:
    return OUTER_LEGEND if solver == "decomposed" else LEGEND


MAX_POINTS = 150
"""Points per series drawn at most (a terminal plot has no more columns than that)."""


def _positive_series(
    log: Sequence[IterationReport], attribute: str
) -> tuple[list[int], list[float]]:
    """Iterations and log10 of the values, where a value is finite and > 0.

    Long logs are thinned to about MAX_POINTS (keeping the last) so a redraw stays cheap.
    """
    stride = max(1, len(log) // MAX_POINTS)
    picked = [*log[::stride], log[-1]] if log else []
    points = [(r.iteration, float(getattr(r, attribute))) for r in picked]
    kept = [(k, math.log10(v)) for k, v in points if math.isfinite(v) and v > 0.0]
    return [k for k, _ in kept], [v for _, v in kept]


class ConvergencePlot(CachedPlot):
    """Plots one stage's iteration log as log10 values; `show_log` redraws (callers throttle).

    plotext's own log axis prints raw decimals, hence log10 values on a linear axis.
    """

    def __init__(self, **kwargs: object) -> None:
        super().__init__(**kwargs)  # type: ignore[arg-type]
        self.title = "Convergence"
        self.shown = ""
        """The title of the chart drawn last."""

    def on_mount(self) -> None:
        self.show_log("", ())

    def show_log(self, stage: str, log: Sequence[IterationReport], solver: str = "") -> None:
        """Draw the log of `stage` (empty: an empty chart with its labels) in the lines of
        `solver`'s iterations."""
        plt = self.plt
        plt.clear_data()
        plt.clear_figure()
        self.shown = f"{stage or 'no run yet'}: solver convergence"
        plt.title(self.shown)
        plt.xlabel("iteration")
        plt.ylabel("log10")
        for index, (attribute, _) in enumerate(series_of(solver)):
            iterations, values = _positive_series(log, attribute)
            if iterations:
                plt.plot(iterations, values, color=LINE_COLOURS[index], marker="braille")
        self.changed()
