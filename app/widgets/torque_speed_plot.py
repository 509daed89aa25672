"""Motor speed against motor torque for every task at one joint, with power isolines."""

from __future__ import annotations

import numpy as np

from app.widgets.cached_plot import CachedPlot
from app.widgets.isolines import ISOLINE_LEVELS, isoline
from codesign.ocp.results import SolveResult

ISOLINE_COLOURS = ("blue", "cyan", "green", "gray", "yellow", "orange", "red", "magenta", "white")


def _window(values: np.ndarray) -> tuple[float, float]:
    low, high = float(np.min(values)), float(np.max(values))
    span = max(high - low, 1e-6)
    return low - 0.1 * span, high + 0.1 * span


class TorqueSpeedPlot(CachedPlot):
    """Draws one joint of one solve; `show` redraws."""

    def on_mount(self) -> None:
        self.show(None, 0, "")

    def show(
        self,
        result: SolveResult | None,
        joint: int,
        title: str,
        *,
        motor_constant: float | None = None,
    ) -> None:
        """Plot joint `joint` of `result` (None: an empty chart saying why), with the power
        isolines of `motor_constant` (K_m; None: that of the result's actuator)."""
        plt = self.plt
        plt.clear_data()
        plt.clear_figure()
        plt.xlabel("motor torque, N·m")
        plt.ylabel("motor speed, rad/s")
        if result is None or not result.tasks:
            plt.title(title or "no trajectories to plot")
            self.changed()
            return
        plt.title(title)
        torque = np.concatenate([task.tau_m[:, joint] for task in result.tasks])
        speed = np.concatenate([task.motor_speed[:, joint] for task in result.tasks])
        torque_range, speed_range = _window(torque), _window(speed)
        if motor_constant is None:
            motor_constant = float(result.actuators[joint].motor_constant)
        for level, colour in zip(ISOLINE_LEVELS, ISOLINE_COLOURS, strict=True):
            for index, (tau, w) in enumerate(
                isoline(motor_constant, level, torque_range, speed_range)
            ):
                label = f"{level:g} W" if index == 0 else None
                plt.plot(tau.tolist(), w.tolist(), color=colour, label=label, marker="braille")
        for task in result.tasks:
            plt.scatter(
                task.tau_m[:, joint].tolist(), task.motor_speed[:, joint].tolist(), marker="dot"
            )
        plt.xlim(*torque_range)
        plt.ylim(*speed_range)
        self.changed()
