"""The decomposed co-design's rough time estimate against the runs it was fitted to."""

from __future__ import annotations

import pytest

from codesign.ocp.size import ProblemSize, estimate_size

MEASURED = [
    # (joints, tasks, points, wall s): bench_codesign.py --method decomposed, 2 workers,
    # 2026-12-25 (docs/decisions.md, "The decomposed estimate")
    (3, 5, 35, 2.8),
    (3, 50, 35, 8.1),
    (3, 200, 35, 29.6),
    (6, 5, 35, 17.2),
    (6, 10, 35, 25.5),
    (6, 20, 35, 29.7),
    (6, 50, 35, 58.6),
    (6, 10, 25, 14.8),  # the bundled arm6_paper's co-design in its batch run
]


@pytest.mark.parametrize(("joints", "tasks", "points", "wall"), MEASURED)
def test_the_estimate_is_within_a_third_of_each_run(joints, tasks, points, wall) -> None:
    size = ProblemSize(tasks, points, joints, method="decomposed", workers=2)
    assert estimate_size(size).wall_time == pytest.approx(wall, rel=0.35)


def test_more_workers_shorten_it_and_more_joints_lengthen_it() -> None:
    one = ProblemSize(200, 35, 3, method="decomposed", workers=1)
    two = ProblemSize(200, 35, 3, method="decomposed", workers=2)
    six = ProblemSize(200, 35, 6, method="decomposed", workers=2)
    times = [estimate_size(size).wall_time for size in (one, two, six)]
    assert times[0] > 1.8 * times[1] - 2.2 and times[2] > 4 * times[1]


def test_the_monolithic_estimate_is_unchanged_by_the_method_fields() -> None:
    plain = ProblemSize(50, 35, 3)
    assert plain.method == "monolithic"
    spread = ProblemSize(50, 35, 3, workers=8)
    assert estimate_size(spread).wall_time == estimate_size(plain).wall_time
