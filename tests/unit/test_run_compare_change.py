"""History's compare: the Change column is blank whenever the two shown values read the same,
whether they are equal or differ below the shown digits."""

from __future__ import annotations

from sessions.runs.run_records import _change


def test_values_that_read_the_same_leave_change_blank() -> None:
    assert _change(0.1, 0.1) == ""
    assert _change(1.0, 1.0 + 1e-9) == "", "1 and 1 on screen: no '0 %'"
    assert _change(392.046, 392.0461) == ""


def test_values_that_read_differently_get_their_change() -> None:
    assert _change(0.25, 0.5) == "+100.0 %"
    assert _change(2.0, 1.0) == "-50.0 %"
    assert _change("a", "b") == "differs"
