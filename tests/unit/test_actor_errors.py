"""A Dask worker failing during the decomposed co-design reaches the user as one line."""

from __future__ import annotations

from concurrent.futures import Future

import pytest

from codesign.errors import EnvironmentProblem
from codesign.solvers.decomposed.shares import ActorShares


def test_a_lost_actor_is_an_environment_problem_naming_dask() -> None:
    shares = object.__new__(ActorShares)  # no cluster needed to gather replies
    done: Future[int] = Future()
    done.set_result(1)
    lost: Future[int] = Future()
    lost.set_exception(KeyError("TaskShare-1234"))
    assert shares._gathered([done]) == [1]
    with pytest.raises(EnvironmentProblem, match="a Dask worker of the co-design failed") as raised:
        shares._gathered([done, lost])
    assert "KeyError" in raised.value.message and "\n" not in raised.value.message
    assert "WorkerPool(cluster=...)" in raised.value.hint  # sessions say --cluster
