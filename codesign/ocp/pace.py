"""The decomposed co-design's time left, revised from the pace of its own outer iterations.

The a-priori estimate (`codesign.ocp.size.decomposed_time`) holds on arm3 and arm6 but is 3-17x
low on real arms, whose inner solves need 2-5x the inner iterations per task: nothing known
before the solve predicts that. What does hold on every robot measured is the outer iteration
count (8-13, flat in the tasks), so once a few outer iterations are done their pace says the
rest: time left = (expected outer iterations - done) x the median time of the warm iterations
so far. Iteration 0 is left out: it holds the workers' solver builds, the cold solves of every
task from both IK branches and, on the real arms, the retries from stronger designs (UR3 10 x
35: 187 s of a 233 s co-design, then 2-6 s per warm iteration), so it says nothing about a warm
one. The median, not the mean, as one warm iteration can be several times the others (arm3 50
x 35: the first 6.6 s, the next 2.3-2.8 s).

Until then, iteration 0's own pace says something: once half of its tasks are solved at the
initial design, the whole co-design takes about `WHOLE_OVER_FIRST` x elapsed x tasks / solved
(`first_iteration_estimate`). Real arms spend most of their time in iteration 0 (the Z1 at
10 x 35: 56-70 of 82-95 s), where the a-priori figure is 3-18x low; iteration 0 there has
rounds (its tasks solved at the initial design, then those without a usable solution again at
stronger designs), and the task progress restarts with each, so the pace is that of its first
round. The calibration: docs/decisions.md, "The estimate from half of iteration 0's tasks".
"""

from __future__ import annotations

import itertools
import math
import statistics
from collections.abc import Sequence
from dataclasses import dataclass

from codesign.ocp.results import IterationReport

OUTER_SOLVER = "decomposed"
"""`IterationReport.solver` of the decomposed co-design's outer iterations."""
EXPECTED_OUTER_ITERATIONS = 12
"""Outer iterations a decomposed co-design is expected to take: 8-13 on arm3, arm6, the UR3,
Z1, Kinova and TIAGo arms (16 once, arm6 at 10 tasks); 12 sits in the upper part, so the
revision errs long (an early stop costs less than a late one surprises)."""
WARM_ITERATIONS_NEEDED = 3
"""Warm outer iterations (after iteration 0) before the pace is trusted: the first warm one
can be far from the next ones either way (arm6 20 x 35: 4.2 s, then 7-10 s; arm3 50 x 35: 6.6
s, then 2.3-2.8 s), so three, for a median that one of them cannot pull."""
AT_LEAST_LEFT = 2
"""Outer iterations still expected once `EXPECTED_OUTER_ITERATIONS` have been done."""
WHOLE_OVER_FIRST = 2.1
"""A decomposed co-design's whole time against elapsed x tasks / solved at `FIRST_ITERATION_SHARE`
of the first round's tasks, measured on 2 workers over 9 runs (arm3 and arm6_paper at two
sizes each, the UR3, Z1, Kinova, TIAGo arm and xArm7 at 10 x 35; docs/decisions.md, "The
estimate from half of iteration 0's tasks"): from 1.19 (UR3) to 3.73 (Z1, whose first tasks
were its easy ones and which needed three rounds), so the geometric middle puts each within
1.8x."""
FIRST_ITERATION_SHARE = 0.5
"""Share of the first round's tasks solved before its pace is used. At a quarter the first ones
carry the workers' solver builds and are a few tasks of one worker: the same runs then spread
over 0.76-3.07, so no factor put all of them within 2x (the UR3 and arm6_paper at 10 tasks
landed 2.0x long with the Z1 2.0x short)."""
FIRST_ITERATION_MIN_TASKS = 4
"""Fewer tasks than this: no estimate from iteration 0 (too few to pace; such runs are short)."""


@dataclass(frozen=True, slots=True)
class PaceEstimate:
    """The time a running decomposed co-design still needs, as of its latest outer iteration."""

    remaining: float
    """s after the latest outer iteration."""
    elapsed: float
    """s since the co-design started, at the latest outer iteration."""
    done: int
    """Outer iterations done (the latest one's number)."""
    per_iteration: float
    """Median wall time of the warm outer iterations so far, s."""

    @property
    def total(self) -> float:
        """The co-design's whole time, s, as the pace says."""
        return self.elapsed + self.remaining


def pace_estimate(reports: Sequence[IterationReport]) -> PaceEstimate | None:
    """The time left of the latest decomposed co-design in `reports` (a solve's iteration log,
    any reports between may be missing), or None before its pace is known.

    Reports of other solvers are ignored; an iteration 0 starts a new co-design (the next
    start of a multistart run), so only the reports after the last one count.
    """
    outer = [r for r in reports if r.solver == OUTER_SOLVER]
    starts = [index for index, report in enumerate(outer) if report.iteration == 0]
    if not starts:
        return None
    latest_run = outer[starts[-1] :]
    latest = latest_run[-1]
    done = latest.iteration
    if done < WARM_ITERATIONS_NEEDED:
        return None
    per_iteration = _median_iteration(latest_run)
    left = max(EXPECTED_OUTER_ITERATIONS - done, AT_LEAST_LEFT)
    return PaceEstimate(left * per_iteration, latest.elapsed, done, per_iteration)


def _median_iteration(run: Sequence[IterationReport]) -> float:
    """The median wall time of one warm outer iteration, s, over `run` (iteration 0 first): each
    gap between two reports counts once per iteration it spans (a gap over reports that a
    front end did not get is spread evenly over them)."""
    times: list[float] = []
    for before, after in itertools.pairwise(run):
        count = after.iteration - before.iteration
        if count > 0:
            times += [max(after.elapsed - before.elapsed, 0.0) / count] * count
    return float(statistics.median(times))


def moved_much(shown: float, now: float, factor: float = 2.0) -> bool:
    """Whether an estimate of the whole time moved by more than `factor` since it was shown
    (a front end says it again only then)."""
    if shown <= 0 or now <= 0:
        return shown != now
    return max(now / shown, shown / now) > factor


@dataclass(frozen=True, slots=True)
class FirstIterationEstimate:
    """The time a decomposed co-design needs, from the pace of its iteration 0's tasks."""

    remaining: float
    """s after `elapsed`."""
    elapsed: float
    """s since the co-design started."""
    solved: int
    """Tasks of iteration 0 solved."""
    tasks: int
    """Tasks of iteration 0."""

    @property
    def total(self) -> float:
        """The co-design's whole time, s, as the pace says."""
        return self.elapsed + self.remaining


def first_iteration_estimate(
    solved: int, tasks: int, elapsed: float
) -> FirstIterationEstimate | None:
    """The co-design's time left while its iteration 0 runs, `solved` of its `tasks` solved
    `elapsed` s after it started; None while too few are solved to pace (see the module)."""
    if tasks < FIRST_ITERATION_MIN_TASKS or solved >= tasks or elapsed <= 0.0:
        return None
    if solved < max(math.ceil(FIRST_ITERATION_SHARE * tasks), 1):
        return None
    whole = elapsed * tasks / solved * WHOLE_OVER_FIRST
    return FirstIterationEstimate(whole - elapsed, elapsed, solved, tasks)
