"""Toasts (issue 27): at most two at once, none over a dialog (five covered a dialog's buttons),
every notification in the log."""

from __future__ import annotations

from pathlib import Path

from textual.widgets._toast import Toast

from app.dialogs.confirm_dialog import ConfirmDialog
from app.main import CodesignApp
from tests.tui.fake_runner import FakeRunner


def _toasts(app: CodesignApp) -> list[str]:
    return [str(toast._notification.message) for toast in app.screen.query(Toast)]


async def test_toasts_two_at_most_and_none_over_a_dialog(quick_session: Path) -> None:
    app = CodesignApp(quick_session, runner=FakeRunner())
    async with app.run_test(size=(80, 24), notifications=True) as pilot:
        for k in range(5):
            app.notify(f"notice {k}", timeout=60)
        await pilot.pause()
        await pilot.pause()
        assert _toasts(app) == ["notice 3", "notice 4"]
        app.push_screen(ConfirmDialog("Sure?", "A question", "Do it"))
        await pilot.pause()
        await pilot.pause()
        assert isinstance(app.screen, ConfirmDialog)
        assert _toasts(app) == [], "the toasts raised before the dialog stay off it"
        app.notify("during the dialog", timeout=60)
        await pilot.pause()
        assert _toasts(app) == []
        await pilot.press("n")
        await pilot.pause()
        await pilot.pause()
        assert _toasts(app) == ["notice 3", "notice 4"], "back on the screen below"
    assert [item.message for item in app.notification_log][-6:] == [
        *(f"notice {k}" for k in range(5)),
        "during the dialog",
    ]
    assert not app.notification_log[-1].shown
