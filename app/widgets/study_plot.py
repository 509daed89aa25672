"""One chart of a hyperparameter study: mean metrics or the design against the varied value.

Each drawing returns its legend as text to show under the chart (`StudyChart`): plotext draws
its legend over the data.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from app.widgets.cached_plot import CachedPlot
from sessions.runs.studies import StudyKind, StudyPoint

X_LABELS = {
    StudyKind.W_T: "log10(w_t)",
    StudyKind.N_T: "N_t (tasks)",
    StudyKind.N_P: "N_p (points per trajectory)",
    StudyKind.SINGLE: "task",
    StudyKind.FAMILIES: "family group (study table order)",
}


def x_value(kind: StudyKind, point: StudyPoint) -> float:
    """Where a point sits on the x axis (w_t on a log scale)."""
    if kind is StudyKind.W_T:
        return math.log10(point.value) if point.value > 0 else math.nan
    return float(point.value)


LINE_COLOURS = (39, 208, 118, 201, 226, 45, 160, 250)
"""xterm-256 colours of the lines, in order (blue, orange, green, magenta, yellow, cyan, ...)."""


def legend_text(labels: Sequence[str]) -> Text:
    """The key of lines drawn in `LINE_COLOURS` order."""
    text = Text()
    for index, label in enumerate(labels):
        colour = LINE_COLOURS[index % len(LINE_COLOURS)]
        text.append("━━\u00a0", style=f"color({colour})")
        text.append(label.replace(" ", "\u00a0") + "   ")  # a key wraps whole, never split
    return text


def _finite(*values: float) -> bool:
    return all(math.isfinite(value) for value in values)


class StudyPlot(CachedPlot):
    """Draws `show_metrics` or `show_design` of a study's points."""

    def on_mount(self) -> None:
        self.empty("no study yet")

    def empty(self, title: str) -> None:
        """An empty chart saying why."""
        self.plt.clear_data()
        self.plt.clear_figure()
        self.plt.title(title)
        self.changed()

    def show_metrics(self, kind: StudyKind, points: Sequence[StudyPoint]) -> Text:
        """Mean energy (left axis) and mean duration, or cost per task for `single` (right);
        returns the legend."""
        plt = self.plt
        plt.clear_data()
        plt.clear_figure()
        second, second_label = (
            ("mean_cost", "cost") if kind is StudyKind.SINGLE else ("mean_duration", "duration, s")
        )
        rows = [
            (x_value(kind, p), p.mean_energy, float(getattr(p, second)))
            for p in points
            if _finite(x_value(kind, p), p.mean_energy, getattr(p, second))
        ]
        title = "energy and cost per task" if kind is StudyKind.SINGLE else "mean energy, duration"
        plt.title(title if rows else f"{title}: no finished points yet")
        plt.xlabel(X_LABELS[kind])
        plt.ylabel("energy, J", yside="left")
        plt.ylabel(second_label, yside="right")
        if rows:
            rows.sort()
            x = [row[0] for row in rows]
            plt.plot(x, [row[1] for row in rows], color=LINE_COLOURS[0], marker="braille")
            plt.plot(
                x,
                [row[2] for row in rows],
                color=LINE_COLOURS[1],
                yside="right",
                marker="braille",
            )
        self.changed()
        return legend_text(("energy, J (left axis)", f"{second_label} (right axis)"))

    def show_design(
        self, kind: StudyKind, points: Sequence[StudyPoint], joint_names: Sequence[str]
    ) -> Text:
        """Motor mass per joint (left panel) and gear ratio per joint (right panel), one line
        per joint in the same colour in both; returns the legend naming the joints.

        Two panels, not two y axes on one: six lines over two scales in a terminal chart could
        not be told apart.
        """
        plt = self.plt
        plt.clear_data()
        plt.clear_figure()
        rows = sorted(
            (
                (x_value(kind, p), p)
                for p in points
                if math.isfinite(x_value(kind, p)) and p.motor_mass and p.gear_ratio
            ),
            key=lambda row: row[0],
        )
        if not rows:
            plt.title("design: no finished points yet")
            plt.xlabel(X_LABELS[kind])
            self.changed()
            return Text()
        rows_x = [row[0] for row in rows]
        joints = len(rows[0][1].motor_mass)
        names = [
            joint_names[j] if j < len(joint_names) else f"joint {j + 1}" for j in range(joints)
        ]
        plt.subplots(1, 2)
        for column, (title, values) in enumerate(
            (("motor mass, kg", "motor_mass"), ("gear ratio", "gear_ratio")), start=1
        ):
            panel = plt.subplot(1, column)  # the figure's own calls would draw on both panels
            panel.title(title)
            panel.xlabel(X_LABELS[kind])
            for joint in range(len(names)):
                panel.plot(
                    rows_x,
                    [getattr(point, values)[joint] for _, point in rows],
                    color=LINE_COLOURS[joint % len(LINE_COLOURS)],
                    marker="braille",
                )
        self.changed()
        return legend_text(names)


class StudyChart(Vertical):
    """A study chart with its legend under it, outside the data."""

    def __init__(self, plot_id: str) -> None:
        super().__init__(id=f"{plot_id}-chart", classes="study-chart")
        self.plot_id = plot_id

    def compose(self) -> ComposeResult:
        yield StudyPlot(id=self.plot_id)
        yield Static("", id=f"{self.plot_id}-legend", classes="study-legend")

    def show_metrics(self, kind: StudyKind, points: Sequence[StudyPoint]) -> None:
        """Draw the metrics chart and its legend."""
        self._legend(self.query_one(StudyPlot).show_metrics(kind, points))

    def show_design(
        self, kind: StudyKind, points: Sequence[StudyPoint], joint_names: Sequence[str]
    ) -> None:
        """Draw the design chart and its legend."""
        self._legend(self.query_one(StudyPlot).show_design(kind, points, joint_names))

    def _legend(self, text: Text) -> None:
        self.query_one(".study-legend", Static).update(text)
