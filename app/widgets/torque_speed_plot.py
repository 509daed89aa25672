"""Motor speed against motor torque for every task at one joint, inside the motor's envelope
(voltage limit, no-load speed, peak and nominal torque, P_nom) and over power isolines.

The y label and the legend are lines of their own above and below the chart: plotext puts both
axis labels on the bottom line and its legend over the data.
"""

from __future__ import annotations

import numpy as np
from rich.text import Text
from textual.app import ComposeResult
from textual.containers import Vertical
from textual.widgets import Static

from app.formatting import number
from app.widgets.cached_plot import CachedPlot
from app.widgets.envelope import Envelope, data_window
from app.widgets.isolines import ISOLINE_LEVELS, isoline
from codesign.model.actuation import ActuatorParameters
from codesign.ocp.results import SolveResult

ISOLINE_COLOURS = (19, 25, 31, 244, 37, 43, 49, 85, 121)
"""xterm-256 colours of the isolines, blue (negative power) through grey (0 W) to green."""
TASK_COLOUR = 201
VOLTAGE_COLOUR = 196
PEAK_COLOUR = 208
NOMINAL_COLOUR = 226
POWER_COLOUR = 255
Y_LABEL = "↑ motor speed ω_m, rad/s"
X_LABEL = "motor torque τ_m, N·m →"


def _swatch(text: Text, colour: int, mark: str, label: str) -> None:
    text.append(f"{mark} ", style=f"color({colour})")
    text.append(f"{label}   ")


def legend(envelope: Envelope | None, tasks: int, zoomed: bool) -> Text:
    """The key of the chart, wrapped under it (the numbers of every limit, drawn or not)."""
    text = Text()
    if envelope is None:
        return text
    _swatch(text, TASK_COLOUR, "•", f"{tasks} task{'s' if tasks != 1 else ''}")
    _swatch(
        text,
        VOLTAGE_COLOUR,
        "━",
        f"voltage limit |τ+K_m²ω| ≤ {number(envelope.stall_torque, 3)} N·m, "
        f"no-load speed {number(envelope.no_load_speed, 3)} rad/s",
    )
    _swatch(text, PEAK_COLOUR, "┃", f"peak torque ±{number(envelope.peak_torque, 3)} N·m")
    _swatch(text, NOMINAL_COLOUR, "┃", f"nominal ±{number(envelope.nominal_torque, 3)} N·m")
    _swatch(text, POWER_COLOUR, "━", f"P_nom {number(envelope.nominal_power, 3)} W")
    if zoomed:
        text.append("isolines ")
        for level, colour in zip(ISOLINE_LEVELS, ISOLINE_COLOURS, strict=True):
            text.append(f"{level:g} ", style=f"color({colour})")
        text.append("W   ")
    text.append(
        "z: the whole envelope" if zoomed else "z: zoom on the data, with power isolines",
        style="dim",
    )
    return text


class TorqueSpeedPlot(CachedPlot):
    """The chart of one joint of one solve; `show` redraws."""

    def on_mount(self) -> None:
        self.show(None, 0, "")

    def show(
        self,
        result: SolveResult | None,
        joint: int,
        title: str,
        *,
        actuator: ActuatorParameters | None = None,
        zoomed: bool = False,
    ) -> Envelope | None:
        """Plot joint `joint` of `result` (None: an empty chart saying why) with the envelope and
        isolines of `actuator` (None: the result's own); the window holds the whole envelope, or
        only the data when `zoomed`. Returns the envelope drawn."""
        plt = self.plt
        plt.clear_data()
        plt.clear_figure()
        plt.xlabel(X_LABEL)
        if result is None or not result.tasks:
            plt.title(title or "no trajectories to plot")
            self.changed()
            return None
        envelope = Envelope.of(actuator if actuator is not None else result.actuators[joint])
        torque = np.concatenate([task.tau_m[:, joint] for task in result.tasks])
        speed = np.concatenate([task.motor_speed[:, joint] for task in result.tasks])
        if zoomed:
            torque_range, speed_range = data_window(torque), data_window(speed)
        else:
            torque_range, speed_range = envelope.window(torque, speed)
        self._isolines(envelope, torque_range, speed_range, zoomed=zoomed)
        self._limits(envelope, torque_range, speed_range)
        for task in result.tasks:
            plt.scatter(
                task.tau_m[:, joint].tolist(),
                task.motor_speed[:, joint].tolist(),
                marker="dot",
                color=TASK_COLOUR,
            )
        plt.xlim(*torque_range)
        plt.ylim(*speed_range)
        self.changed()
        return envelope

    def _isolines(
        self,
        envelope: Envelope,
        torque_range: tuple[float, float],
        speed_range: tuple[float, float],
        *,
        zoomed: bool,
    ) -> None:
        """The P_nom limit; zoomed on the data, the power isolines too (over the whole envelope
        they would hide it)."""
        levels = (
            *(zip(ISOLINE_LEVELS, ISOLINE_COLOURS, strict=True) if zoomed else ()),
            (envelope.nominal_power, POWER_COLOUR),
        )
        for level, colour in levels:
            for tau, w in isoline(envelope.motor_constant, level, torque_range, speed_range):
                self.plt.plot(tau.tolist(), w.tolist(), color=colour, marker="braille")

    def _limits(
        self,
        envelope: Envelope,
        torque_range: tuple[float, float],
        speed_range: tuple[float, float],
    ) -> None:
        plt = self.plt
        for tau, w in envelope.voltage_lines(torque_range, speed_range):
            plt.plot(tau.tolist(), w.tolist(), color=VOLTAGE_COLOUR, marker="braille")
        for speed in (-envelope.no_load_speed, envelope.no_load_speed):
            if speed_range[0] <= speed <= speed_range[1]:
                plt.horizontal_line(speed, color=VOLTAGE_COLOUR)
        for torque, colour in (
            (envelope.peak_torque, PEAK_COLOUR),
            (envelope.nominal_torque, NOMINAL_COLOUR),
        ):
            for value in (-torque, torque):
                if torque_range[0] <= value <= torque_range[1]:
                    plt.vertical_line(value, color=colour)


class TorqueSpeedView(Vertical):
    """The y label, the chart and the legend; `show` takes what `TorqueSpeedPlot.show` takes."""

    def compose(self) -> ComposeResult:
        yield Static(Y_LABEL, id="torque-speed-ylabel", classes="hint")
        yield TorqueSpeedPlot(id="torque-speed-chart")
        yield Static("", id="torque-speed-legend")

    def show(
        self,
        result: SolveResult | None,
        joint: int,
        title: str,
        *,
        actuator: ActuatorParameters | None = None,
        zoomed: bool = False,
    ) -> None:
        """Redraw the chart and its legend."""
        chart = self.query_one(TorqueSpeedPlot)
        envelope = chart.show(result, joint, title, actuator=actuator, zoomed=zoomed)
        tasks = len(result.tasks) if result is not None else 0
        self.query_one("#torque-speed-legend", Static).update(legend(envelope, tasks, zoomed))
