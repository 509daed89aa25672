"""One live line saying what the run is doing now: the time it has taken and, where there is
one, an estimate (the co-design's rough time until the pace of its first outer iterations
revises it, or the pace of done units), then the stage and its phase (two lines under 100
columns)."""

from __future__ import annotations

import time

from textual.widgets import Static

SPINNER = "⠋⠙⠹⠸⠼⠴⠦⠧⠇⠏"
"""Frames of the activity indicator, one per tick."""


def _seconds(value: float) -> str:
    if value < 90:
        return f"{value:.0f} s"
    return f"{value / 60:.0f} min"


class PhaseLine(Static):
    """The run's phase line; the run panel sets it from the run's events and ticks it."""

    def __init__(self, **kwargs: object) -> None:
        super().__init__("Idle: F5 runs the ticked stages", markup=False, **kwargs)  # type: ignore[arg-type]
        self.active = False
        self._title, self._phase, self._detail = "", "", ""
        self._since = time.monotonic()
        self._estimate: float | None = None
        self._units: tuple[int, int] | None = None
        self._paced: tuple[float, float] | None = None
        """(s left, time.monotonic when said) from the co-design's own pace."""
        self._frame = 0

    @property
    def text(self) -> str:
        """The line as shown (without the spinner)."""
        if not self.active:
            return self._phase
        elapsed = time.monotonic() - self._since
        timing = _seconds(elapsed)
        remaining = self._remaining(elapsed)
        if self._paced is not None:
            left, said = self._paced
            left = max(left - (time.monotonic() - said), 0.0)
            timing += f", about {_seconds(left)} left (pace of the first iterations)"
        elif remaining is not None:
            timing += f", about {_seconds(remaining)} left"
        elif self._estimate is not None:
            timing += f" of about {_seconds(self._estimate)} (rough estimate)"
        # The time first: at 80 columns the line wraps, and the clock must stay in view.
        parts = [timing, f"{self._title}: {self._phase}" if self._title else self._phase]
        if self._detail:
            parts.append(self._detail)
        return " · ".join(parts)

    def _remaining(self, elapsed: float) -> float | None:
        """The time the remaining units take at the pace of the done ones (None: none done)."""
        if self._units is None or self._units[0] <= 0:
            return None
        done, total = self._units
        return elapsed / done * (total - done)

    def start(self, title: str, phase: str, *, estimate: float | None = None) -> None:
        """A new phase begins now (its clock restarts)."""
        self.active = True
        self._title, self._phase, self._detail = title, phase, ""
        self._since, self._estimate, self._units = time.monotonic(), estimate, None
        self._paced = None
        self.tick()

    def elapsed(self) -> float:
        """s since the phase began."""
        return time.monotonic() - self._since

    def pace(self, remaining: float) -> None:
        """The phase's time left as of now, from its own pace (`codesign.ocp.pace`): it
        replaces the rough estimate, and counts down until said again."""
        self._paced = (remaining, time.monotonic())
        self.tick()

    def detail(self, text: str, *, units: tuple[int, int] | None = None) -> None:
        """Progress within the phase (an iteration, units done of all)."""
        self._detail = text
        if units is not None:
            self._units = units
        self.tick()

    def stop(self, text: str) -> None:
        """The run ended: a final line, no spinner."""
        self.active = False
        self._phase = text
        self.update(text)

    def tick(self) -> None:
        """Redraw (the clock and the spinner move)."""
        if not self.active:
            return
        self._frame = (self._frame + 1) % len(SPINNER)
        # No layout: the line's height is fixed (app.tcss), and it redraws on every solver
        # iteration and every 0.2 s; a layout each time re-arranges the whole screen.
        self.update(f"{SPINNER[self._frame]} {self.text}", layout=False)
