"""One status vocabulary for the pipeline's stages."""

from __future__ import annotations

from codesign.ocp.results import SolveStatus
from sessions.runs.stage_outcomes import StageOutcome, StageStatus


def test_every_solve_status_is_a_stage_status_with_the_same_word() -> None:
    for status in SolveStatus:
        assert StageStatus.of_solve(status).value == status.value


def test_only_cancelled_and_failed_stop_the_run() -> None:
    stopping = {status for status in StageStatus if status.stops_run}
    assert stopping == {StageStatus.CANCELLED, StageStatus.FAILED}


def test_a_skipped_stage_says_why() -> None:
    outcome = StageOutcome.skipped("no selected parts")
    assert outcome.status is StageStatus.SKIPPED and outcome.iterations == 0
    assert outcome.summary == {"reason": "no selected parts"} and outcome.arrays == {}
