"""At 80x24 the tab strip, the footer's run key and the Studies plots all show."""

from __future__ import annotations

from pathlib import Path

from textual.widgets import Static, Tab
from textual.widgets._footer import FooterKey

from app.main import CodesignApp
from app.widgets.studies_panel import StudiesPanel
from sessions.runs.studies import DEFAULT_VALUES, StudyKind, StudyPoint, StudyResult
from tests.tui.fake_runner import FakeRunner
from tests.tui.layout_checks import fully_visible


def _point(value: float) -> StudyPoint:
    return StudyPoint(
        value, "converged", 40, 1.5, (0.3, 0.4, 0.2), (20.0, 30.0, 10.0), 5.0, 0.6, 11.0
    )


async def test_studies_plots_show_without_scrolling_and_legends_sit_outside_the_data(
    quick_session: Path,
) -> None:
    """At 80x24 both Studies plots show whole, 8 rows or more, without scrolling. plotext drew
    its legend over the lines; the keys are lines of their own under the charts, naming the
    joints in the colours of their lines. (One app for both: they showed the same study.)"""
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("8")
        panel = app.screen.query_one(StudiesPanel)
        points = tuple(_point(value) for value in DEFAULT_VALUES[StudyKind.W_T])
        names = ("base_yaw", "shoulder_pitch", "elbow_pitch")
        panel.finished(StudyResult(StudyKind.W_T, names, points, None))
        await pilot.pause()
        for plot_id in ("#studies-plot-metrics", "#studies-plot-design"):
            plot = app.screen.query_one(plot_id)
            assert plot.region.height >= 8, f"{plot_id} is {plot.region.height} rows"
            assert fully_visible(app.screen, plot), f"{plot_id} at {plot.region}, below the fold"
        design = app.screen.query_one("#studies-plot-design")
        legend = app.screen.query_one("#studies-plot-design-legend", Static)
        assert all(name in str(legend.render()).replace("\u00a0", " ") for name in names)
        assert not any(name in str(design.render()) for name in names), "legend over the data"
        assert legend.region.y >= design.region.bottom, "the legend is under the chart"
        assert fully_visible(app.screen, legend)
        metrics = str(app.screen.query_one("#studies-plot-metrics-legend", Static).render())
        metrics = metrics.replace("\u00a0", " ")  # a key's words are held together
        assert "energy, J" in metrics and "duration, s" in metrics


async def test_tab_labels_and_the_footer_show_whole_on_every_tab_at_80_columns(
    quick_session: Path,
) -> None:
    """At 80 columns the eight tab labels show whole; on every tab, F5 and ^s show whole and
    left of the palette hint, and the footer line ends with that hint: the compact footer's
    margin left the last column unpainted, so a letter of a key scrolled under the hint showed
    after it ("^p paletteo" on Tasks, Results and Studies). One app for all three checks (an
    app start each cost ~1.5 s of CPU)."""
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.pause()
        tabs = list(app.screen.query(Tab))
        assert len(tabs) == 8
        for tab in tabs:
            assert tab.region.right <= 80, f"{tab.label.plain!r} cut at {tab.region}"
        for tab in "12345678":
            await pilot.press(tab)
            await pilot.pause()
            screen = app.screen
            keys = {key.key: key for key in screen.query(FooterKey)}
            palette = next(key for key in keys.values() if key.has_class("-command-palette"))
            for wanted in ("f5", "ctrl+s"):
                key = keys[wanted]
                assert fully_visible(screen, key), f"tab {tab}: {wanted} hidden at {key.region}"
                assert key.region.right <= palette.region.x, f"tab {tab}: {wanted} under ^p"
            bottom = screen._compositor.render_strips()[-1]  # the footer's screen line
            text = "".join(segment.text for segment in bottom).rstrip()
            assert text.endswith("▏^p palette"), f"tab {tab}: {text[-16:]!r}"
