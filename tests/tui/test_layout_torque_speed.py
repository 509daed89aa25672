"""The torque-speed plot opens on the co-design and draws the shown design's motor envelope
(voltage limit, no-load speed, peak and nominal torque, P_nom), with the y label and the
legend on lines of their own, outside the chart."""

from __future__ import annotations

import numpy as np
import pytest

from app.main import CodesignApp
from app.widgets.envelope import Envelope
from app.widgets.results_panel import ResultsPanel, trajectory_sources
from app.widgets.torque_speed_plot import VOLTAGE_COLOUR, TorqueSpeedPlot
from codesign.model.actuation import back_emf_torque
from tests.tui.conftest import wait_for
from tests.tui.fake_runner import FakeRunner, RecordedRun


def test_envelope_follows_the_model_limits_and_the_catalogue(recorded_run: RecordedRun) -> None:
    """The drawn voltage lines satisfy the NLP's limit (21) with equality; the model's no-load
    speed of the selected motors is within 3 % of the catalogue's (an independent number)."""
    outcome = recorded_run.outcome
    assert outcome.codesign is not None and outcome.selection is not None
    for actuator in outcome.codesign.actuators:
        envelope = Envelope.of(actuator)
        lines = envelope.voltage_lines((-envelope.peak_torque, envelope.peak_torque), (-1e4, 1e4))
        assert len(lines) == 2
        for (tau, w), sign in zip(lines, (1.0, -1.0), strict=True):
            assert np.allclose(back_emf_torque(actuator, w, tau), sign * envelope.stall_torque)
        assert back_emf_torque(actuator, envelope.no_load_speed, 0.0) == pytest.approx(
            envelope.stall_torque
        )
    winner = outcome.selection.candidates[0]
    for part, actuator in zip(winner.parts, winner.actuators, strict=True):
        model = Envelope.of(actuator).no_load_speed
        assert model == pytest.approx(part.motor.no_load_speed, rel=0.03), part.motor.part_number


async def test_plot_opens_on_the_codesign_with_its_envelope_and_a_legend_outside(
    recorded_run: RecordedRun,
) -> None:
    outcome = recorded_run.outcome
    app = CodesignApp(recorded_run.session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("5")
        panel = app.screen.query_one(ResultsPanel)
        panel.show(outcome)
        await pilot.pause()
        assert panel.source_label == "co-design", "the plot opens on the co-design"
        chart = panel.query_one(TorqueSpeedPlot)
        ylabel = panel.query_one("#torque-speed-ylabel")
        legend = panel.query_one("#torque-speed-legend")
        assert ylabel.region.bottom <= chart.region.y, "y label above the chart"
        assert legend.region.y >= chart.region.bottom, "legend below the chart, off the data"

        def painted() -> str:
            return "\n".join(chart.render_line(y).text for y in range(chart.region.height))

        await wait_for(pilot, lambda: bool(painted().strip()), what="the chart's first paint")
        chart_text = painted()
        assert "speed" not in chart_text, "the y label is not on the x label's line"
        assert "torque" in chart_text, "the x label stays under the chart"
        for joint in range(len(outcome.inputs.robot.joint_names)):
            actuator = trajectory_sources(outcome)["co-design"].actuators[joint]
            envelope = Envelope.of(actuator)
            monitor = chart.plt.monitor
            assert sorted(monitor.vcoord[0]) == pytest.approx(
                sorted(
                    (
                        envelope.peak_torque,
                        envelope.nominal_torque,
                        -envelope.peak_torque,
                        -envelope.nominal_torque,
                    )
                )
            )
            assert sorted(monitor.hcoord[0]) == pytest.approx(
                [-envelope.no_load_speed, envelope.no_load_speed]
            )
            colours = {series[0] for series in monitor.color if series}
            assert VOLTAGE_COLOUR in colours, "the voltage limit lines are drawn"
            text = str(legend.render())
            for wanted in ("voltage limit", "no-load speed", "peak torque", "nominal", "P_nom"):
                assert wanted in text
            assert f"{envelope.no_load_speed:.3g} rad/s" in text
            await pilot.press("right_square_bracket")
            await pilot.pause()
