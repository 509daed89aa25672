"""The order in which a study hands its points to several workers: the long ones first."""

from __future__ import annotations

from sessions import default_session, with_overrides
from sessions.runs.studies import StudyKind, _longest_first


def test_a_wt_sweep_goes_from_both_ends_inwards() -> None:
    values = [10.0, 0.1, 1e4, 1.0, 100.0]
    assert _longest_first(default_session(), StudyKind.W_T, values) == [0.1, 1e4, 1.0, 100.0, 10.0]


def test_task_counts_go_largest_first_and_keep_every_point() -> None:
    spec = with_overrides(default_session(), tasks=3)
    ordered = _longest_first(spec, StudyKind.N_T, [1.0, 20.0, 5.0])
    assert ordered == [20.0, 5.0, 1.0]
