"""One chart of a hyperparameter study: mean metrics or the design against the varied value."""

from __future__ import annotations

import math
from collections.abc import Sequence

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

    def show_metrics(self, kind: StudyKind, points: Sequence[StudyPoint]) -> None:
        """Mean energy (left axis) and mean duration, or cost per task for `single` (right)."""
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
            plt.plot(x, [row[1] for row in rows], label="energy, J", marker="braille")
            plt.plot(
                x, [row[2] for row in rows], label=second_label, yside="right", marker="braille"
            )
        self.changed()

    def show_design(
        self, kind: StudyKind, points: Sequence[StudyPoint], joint_names: Sequence[str]
    ) -> None:
        """Motor mass per joint (left axis) and gear ratio per joint (right axis)."""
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
        rows_x = [row[0] for row in rows]
        plt.title("design: motor mass, gear ratio" + ("" if rows else ": no finished points yet"))
        plt.xlabel(X_LABELS[kind])
        plt.ylabel("motor mass, kg", yside="left")
        plt.ylabel("gear ratio", yside="right")
        if rows:
            joints = len(rows[0][1].motor_mass)
            for joint in range(joints):
                name = joint_names[joint] if joint < len(joint_names) else f"joint {joint + 1}"
                plt.plot(
                    rows_x,
                    [point.motor_mass[joint] for _, point in rows],
                    label=f"m {name}",
                    marker="braille",
                )
                plt.plot(
                    rows_x,
                    [point.gear_ratio[joint] for _, point in rows],
                    label=f"n {name}",
                    yside="right",
                    marker="dot",
                )
        self.changed()
