"""One pipeline stage's progress: name, bar and status."""

from __future__ import annotations

from textual.app import ComposeResult
from textual.containers import Horizontal
from textual.widgets import Label, ProgressBar


def status_words(status: str) -> str:
    """An engine status as words: "max_iter" -> "max iter"."""
    return str(status).replace("_", " ")


class StageRow(Horizontal):
    """Progress of one stage; the screen calls `start`, `advance` and `finish`."""

    def __init__(self, stage: str, title: str) -> None:
        super().__init__(id=f"stage-{stage}", classes="stage-row")
        self.stage, self.stage_title = stage, title
        self._status = "idle"
        self.ended = False
        """Whether the stage ended (finished, or marked as never run) since the run began."""

    def compose(self) -> ComposeResult:
        yield Label(self.stage_title, classes="stage-name")
        yield ProgressBar(total=1, show_eta=False, show_percentage=False, classes="stage-bar")
        yield Label("idle", classes="stage-status")

    @property
    def status(self) -> str:
        """The status word shown (e.g. "waiting", "running", "skipped")."""
        return self._status

    def mark(self, status: str) -> None:
        """Show a final word without progress (e.g. "not run")."""
        self._set(status, 1, 0)
        self.ended = True

    def _set(
        self, status: str, total: float | None, progress: float, *, layout: bool = False
    ) -> None:
        self._status = status
        bar = self.query_one(ProgressBar)
        bar.update(total=total, progress=progress)
        self.query_one(".stage-status", Label).update(status, layout=layout)

    def reset(self, skipped: bool) -> None:
        """Before a run: waiting, or skipped by the user's choice."""
        self._set("skipped" if skipped else "waiting", 1, 0)
        self.ended = False

    def start(self) -> None:
        """The stage began (indeterminate until it reports units)."""
        self._set("running", None, 0)

    def iterate(self, iteration: int) -> None:
        """Show the latest IPOPT iteration number."""
        self._status = "running"
        self.query_one(".stage-status", Label).update(f"iter {iteration}", layout=False)

    def advance(self, done: int, total: int, message: str) -> None:
        """The stage finished `done` of `total` units."""
        self._set(f"{done}/{total} {message}".strip(), max(total, 1), done)

    def finish(self, status: str, wall_time: float) -> None:
        """The stage ended with the engine's status, in words ("no_feasible_design" reads
        "no feasible design"; the label wraps rather than cut it)."""
        self._set(f"{status_words(status)} {wall_time:.1f}s", 1, 1, layout=True)
        self.ended = True
