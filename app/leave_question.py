"""The question asked before leaving a session (quit, open another) while work would be lost,
worded from what would be lost *now*: a run or study that ends while the question is open
changes it (`ConfirmDialog.reword`), so it never offers to cancel work that has ended."""

from __future__ import annotations

from collections.abc import Callable, Sequence

UNSAVED = "drop its unsaved changes"
RUN_GOING_ON = "cancel its run going on"
STUDY_GOING_ON = "cancel its study going on"
_ENDED = {RUN_GOING_ON: "run", STUDY_GOING_ON: "study"}


def leave_question(action: str, asked: Sequence[str], lost: Sequence[str]) -> tuple[str, str]:
    """(title, message) asking to `action` (e.g. "Quit this session") and lose `lost`.

    Args:
        action: What the user asked for, a capitalised phrase without the question mark.
        asked: What was lost when the question was first asked (`EditingScreen.lost_on_leave`).
        lost: What would be lost now.
    """
    ended = [_ENDED[what] for what in asked if what in _ENDED and what not in lost]
    prefix = f"The {' and the '.join(ended)} ended meanwhile. " if ended else ""
    if not lost:
        return "Nothing going on now", f"{prefix}{action}?"
    title = "Unsaved changes" if list(lost) == [UNSAVED] else "Work going on"
    return title, f"{prefix}{action} and {' and '.join(lost)}?"


def question_source(
    action: str, lost_now: Callable[[], list[str]]
) -> Callable[[], tuple[str, str]]:
    """A function giving the question's current wording (for `ConfirmDialog(reword=...)`)."""
    asked = lost_now()
    return lambda: leave_question(action, asked, lost_now())
