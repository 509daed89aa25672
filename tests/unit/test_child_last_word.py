"""The child-process runner reads what a child sent just before it exited."""

from __future__ import annotations

import multiprocessing
import threading

import pytest

from codesign.errors import EnvironmentProblem
from sessions.runs import child as child_runner


def test_a_message_still_in_the_pipe_when_the_child_is_gone_is_read() -> None:
    context = multiprocessing.get_context("spawn")
    channel = context.Queue()
    gone = context.Process(target=int)  # exits at once
    gone.start()
    gone.join()
    # The last word arrives after the parent has seen the child dead (a loaded machine).
    late = threading.Timer(3 * child_runner.POLL_PERIOD, channel.put, args=(("error", "x"),))
    late.start()
    try:
        assert child_runner._next_item(channel, gone) == ("error", "x")
    finally:
        late.join()


def test_a_child_gone_without_a_word_is_an_environment_problem() -> None:
    context = multiprocessing.get_context("spawn")
    channel = context.Queue()
    gone = context.Process(target=int)
    gone.start()
    gone.join()
    with pytest.raises(EnvironmentProblem, match="stopped unexpectedly"):
        child_runner._next_item(channel, gone)
