"""The Selection tab shows a ranked candidate whole at 80x24 (gearhead, ratio and masses of
every joint, no horizontal scroll) and every rejection reason uncut at 80 and 160 columns."""

from __future__ import annotations

import pytest
from textual.widget import Widget

from app.main import CodesignApp
from app.widgets.selection_panel import SelectionPanel
from tests.tui.fake_runner import FakeRunner, RecordedRun


def _text(widget: Widget) -> str:
    """What the widget paints, line by line (wrapped as on screen)."""
    return "\n".join(widget.render_line(y).text for y in range(widget.region.height))


def _words_in_order(words: list[str], text: str) -> bool:
    """Whether `words` appear consecutively in `text` (line breaks being spaces)."""
    painted = text.split()
    return any(painted[k : k + len(words)] == words for k in range(len(painted)))


@pytest.mark.parametrize("size", [(80, 24), (160, 48)])
async def test_candidate_shows_every_part_and_whole_rejections(
    recorded_run: RecordedRun, size: tuple[int, int]
) -> None:
    outcome = recorded_run.outcome
    assert outcome.selection is not None and outcome.selection.candidates
    app = CodesignApp(recorded_run.session, runner=FakeRunner())
    async with app.run_test(size=size) as pilot:
        await pilot.press("6")
        panel = app.screen.query_one(SelectionPanel)
        panel.show(outcome)
        await pilot.pause()
        await pilot.pause()  # the candidate's sections appear, then lay out
        shown = []
        for rank in range(min(3, len(outcome.selection.candidates))):
            candidate = panel.shown
            assert candidate is outcome.selection.candidates[rank]
            parts = panel.query_one("#selection-parts")
            text = _text(parts)
            for part in candidate.parts:
                for wanted in (
                    outcome.inputs.robot.joint_names[part.joint],
                    part.motor.part_number,
                    f"{part.motor.mass:.3f} kg",
                    part.gearhead.part_number,
                    f"ratio {part.gearhead.ratio:.4g}:1",
                    f"{part.gearhead.mass:.3f} kg",
                ):
                    assert wanted in text, f"rank {rank + 1}: {wanted!r} not shown in\n{text}"
            assert parts.region.right <= panel.region.right, "parts wider than the view"
            shown.append(text)
            await pilot.press("n")
            await pilot.pause()
        assert panel.max_scroll_x == 0, "no horizontal scrolling"
        if len(shown) > 1:
            assert len(set(shown)) == len(shown), "each rank shows its own parts"
        rejections = _text(panel.query_one("#selection-rejections"))
        assert outcome.selection.rejections, "the recorded run rejects some parts"
        for rejection in outcome.selection.rejections:
            assert _words_in_order(rejection.reason.split(), rejections), rejection.reason


async def test_without_a_candidate_no_empty_headings_show(recorded_run: RecordedRun) -> None:
    """Not run (or nothing feasible): the comparison and parts sections are hidden."""
    app = CodesignApp(recorded_run.session, runner=FakeRunner())
    async with app.run_test(size=(80, 24)) as pilot:
        await pilot.press("6")
        panel = app.screen.query_one(SelectionPanel)
        hidden = list(panel.query(".candidate-only, .selection-ran"))
        assert hidden and not any(widget.display for widget in hidden)
        panel.show(recorded_run.outcome)
        await pilot.pause()
        assert all(widget.display for widget in hidden), "a candidate shows them"
        panel.show(None)
        await pilot.pause()
        assert not any(widget.display for widget in hidden)
