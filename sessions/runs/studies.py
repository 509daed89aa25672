"""Hyperparameter studies (paper Sec. IV-B): sweeps over w_t, N_t and N_p, the single-task
co-designs of Table I row 4, and one co-design per motor family group
(`sessions.runs.family_study`).

Every point is an independent co-design of a modified session, so points run as work units on a
local process pool (default) or a Dask cluster (`codesign.parallel`), the same code either way.
Each finished point is committed to the session's result store as its own stage the moment it
arrives; a rerun of the same study on the same session finds those stages and skips them; a
point whose solve failed is recorded with its status and does not stop the study.
"""

from __future__ import annotations

__all__ = [
    "DEFAULT_VALUES",
    "StudyKind",
    "StudyPoint",
    "StudyResult",
    "check_study_size",
    "run_study",
    "stopped_study",
    "study_csv",
    "study_pool",
    "study_workers",
]

import dataclasses
import hashlib
import re
from collections.abc import Callable, Sequence
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from codesign.errors import CodesignError, TaskError
from codesign.ocp.results import SolveResult, SolveStatus
from codesign.ocp.size import SizeCheck, check_size, estimate_size
from codesign.ocp.workload import MAX_STUDY_POINTS, Workload, check_workload
from codesign.parallel import WorkerPool, default_workers, unit_cancel
from codesign.solvers.solve import solve_problem
from codesign.studies.compare import single_task_codesign
from sessions.engine_names import SIZE_KNOBS, in_session_terms, session_text
from sessions.runs.family_study import FAMILY_GROUPS, family_study_spec
from sessions.runs.inputs import load_session_robot, problem_inputs, problem_setup
from sessions.runs.session_size import session_size
from sessions.runs.study_points import (
    StudyKind,
    StudyPoint,
    StudyResult,
    point_from_summary,
    point_summary,
    study_csv,
)
from sessions.spec import SessionSpec, with_overrides
from sessions.store import ResultStore, open_store, software_versions
from sessions.store_records import RunStatus
from sessions.toml_io import dump_session

DEFAULT_VALUES: dict[StudyKind, tuple[float, ...]] = {
    StudyKind.W_T: tuple(float(v) for v in np.logspace(-1, 4, 11)),
    StudyKind.N_T: (1, 2, 5, 10, 20, 30, 50),
    StudyKind.N_P: (12, 20, 35, 50),
    StudyKind.FAMILIES: tuple(float(i) for i in range(len(FAMILY_GROUPS))),
}


def study_spec(spec: SessionSpec, kind: StudyKind, value: float) -> SessionSpec:
    """The session a study point solves."""
    if kind is StudyKind.W_T:
        return with_overrides(spec, w_t=float(value))
    if kind is StudyKind.N_T:
        return with_overrides(spec, tasks=int(value))
    if kind is StudyKind.N_P:
        return with_overrides(spec, points=int(value))
    if kind is StudyKind.FAMILIES:
        return family_study_spec(spec, int(value))
    return spec


def check_study_values(spec: SessionSpec, kind: StudyKind, values: Sequence[float]) -> None:
    """Refuse, before anything starts, a value no point can be solved with (e.g. N_p = 2).

    Raises:
        CodesignError: The first bad value, named with the engine's reason.
    """
    if kind is StudyKind.SINGLE:
        return
    name = {StudyKind.W_T: "w_t", StudyKind.N_T: "N_t", StudyKind.N_P: "N_p"}[kind]
    for value in values:
        try:
            setup = problem_setup(study_spec(spec, kind, value))
            setup.weights.validate()
            setup.transcription.validate()
        except CodesignError as error:
            # the overrides speak to the CLI ("--points: expected an integer >= 3, got 2")
            cli = re.fullmatch(r"--[\w-]+: expected (.+), got .+", error.message)
            reason = f"{name} must be {cli.group(1)}" if cli else session_text(error.message)
            hint = session_text(error.hint) or "change or remove that value (empty: the defaults)"
            raise type(error)(f"study {name} = {value:g}: {reason}", hint=hint) from None


def check_study_size(
    spec: SessionSpec,
    kind: StudyKind,
    values: Sequence[float] | None = None,
    *,
    workers: int | None = None,
    available: float | None = None,
    knobs: tuple[str, str] = SIZE_KNOBS,
) -> SizeCheck:
    """Refuse a study whose largest point does not fit this machine, before any point runs.

    Points run `workers` at a time (None: one per core; 1: in this process), so that many of
    the largest point must fit at once. `knobs` name what sets N_t and N_p in the advice (the
    CLI's options by default; a front end passes its own field names).

    Raises:
        TaskError: The largest point is too large (`codesign.ocp.size.check_size`).
        RobotModelError: The session's robot cannot be loaded.
    """
    joints = load_session_robot(spec).nv
    if kind is StudyKind.SINGLE:
        values = tuple(range(spec.tasks.count))
        point = dataclasses.replace(
            session_size(spec, joints, workers=1), tasks=1, method="monolithic"
        )
        sizes = {0.0: point}
    elif kind is StudyKind.FAMILIES:  # every group solves the session's problem size
        values = tuple(values if values is not None else DEFAULT_VALUES[kind])
        sizes = {0.0: session_size(spec, joints, workers=1)}
    else:
        values = tuple(values if values is not None else DEFAULT_VALUES[kind])
        sizes = {v: session_size(study_spec(spec, kind, v), joints, workers=1) for v in values}
    value, largest = max(sizes.items(), key=lambda item: estimate_size(item[1]).memory)
    together = min(workers or default_workers(), max(len(values), 1))
    size = dataclasses.replace(largest, copies=largest.copies * together)
    tasks_knob, points_knob = knobs
    point_knobs = {
        StudyKind.N_T: ("the study's N_t values", points_knob),
        StudyKind.N_P: (tasks_knob, "the study's N_p values"),
    }.get(kind, knobs)
    try:
        checked = check_size(size, available=available, knobs=point_knobs)
    except TaskError as error:
        where = "each point" if kind is StudyKind.SINGLE else f"the point {value:g}"
        raise TaskError(f"study {kind.value}, {where}: {error.message}", hint=error.hint) from None
    points_key = knobs[0] if kind is StudyKind.SINGLE else f"the study's {kind.value} values"
    unit = dataclasses.replace(largest, copies=1)
    points = Workload(points_key, len(values), MAX_STUDY_POINTS, unit, codesigns=True)
    check_workload(points, workers=together)
    return checked


def study_point(spec: SessionSpec, kind: StudyKind, value: float) -> StudyPoint:
    """Solve one point (a picklable work unit)."""
    if kind is StudyKind.SINGLE:
        result = single_task_codesign(problem_inputs(spec).problem, int(value))
    elif kind is StudyKind.FAMILIES:
        return family_point(spec, int(value))
    else:
        inputs = problem_inputs(study_spec(spec, kind, value))
        result = solve_problem(inputs.problem, cancel=unit_cancel())
    return _point(value, result)


def family_point(spec: SessionSpec, index: int) -> StudyPoint:
    """One point of the family study; a group that cannot be fitted or bounded is a point with
    the reason as its status, not a failed study."""
    group = FAMILY_GROUPS[index] if 0 <= index < len(FAMILY_GROUPS) else str(index)
    try:
        point_spec = family_study_spec(spec, index)
        inputs = problem_inputs(point_spec)
    except CodesignError as error:
        return dataclasses.replace(
            _point(index, None), status=f"not run: {error.message}", label=group
        )
    low, high = point_spec.design.motor_mass_bounds
    result = solve_problem(inputs.problem, cancel=unit_cancel())
    return dataclasses.replace(_point(index, result), label=f"{group} ({low:.3g}-{high:.3g} kg)")


def _point(value: float, result: SolveResult | None) -> StudyPoint:
    if result is None:
        nan = float("nan")
        return StudyPoint(float(value), "", 0, 0.0, (), (), nan, nan, nan)
    design = result.design
    return StudyPoint(
        value=float(value),
        status=result.status.value,
        iterations=result.iterations,
        wall_time=result.wall_time,
        motor_mass=tuple(float(m) for m in design.motor_mass) if design else (),
        gear_ratio=tuple(float(n) for n in design.gear_ratio) if design else (),
        mean_energy=result.mean_energy,
        mean_duration=result.mean_duration,
        mean_cost=result.mean_cost,
    )


def study_workers(spec: SessionSpec, kind: StudyKind, values: Sequence[float] | None) -> int:
    """Points to solve at once: one per core (at most one per point) when that many of the
    largest point fit in memory together (`check_study_size`), else one."""
    if kind is StudyKind.SINGLE:
        points = spec.tasks.count
    else:
        points = len(values if values is not None else DEFAULT_VALUES[kind])
    workers = max(min(default_workers(), points), 1)
    try:
        check_study_size(spec, kind, values, workers=workers)
    except TaskError:
        return 1
    return workers


def study_pool(
    workers: int | None = None, *, cluster: str | None = None, solve_here: bool = True
) -> WorkerPool:
    """The pool a study runs on: `workers` points at a time.

    With `solve_here` this process solves one of them (it has nothing else to do meanwhile,
    and so the study starts one process fewer); without it every point goes to a worker
    process and this process only passes each finished point on, at once.
    """
    return WorkerPool(workers, cluster=cluster, preload=(__name__,), participate=solve_here)


def run_study(
    spec: SessionSpec,
    kind: StudyKind,
    *,
    values: Sequence[float] | None = None,
    store: ResultStore | None = None,
    workers: int | None = None,
    cluster: str | None = None,
    pool: WorkerPool | None = None,
    solve_here: bool = True,
    on_point: Callable[[int, int, StudyPoint], None] | None = None,
    cancel: Callable[[], bool] | None = None,
) -> StudyResult:
    """Run every point of a study not already in the store; bad input raises before any solve.

    Points run on `pool` (left open) or on a `study_pool` of `workers` (or the Dask `cluster`)
    opened for the study; `solve_here=False` keeps this process out of the solving, so that
    each point reaches `on_point` the moment its worker finishes it (a front end's study
    process: ending it on a cancel then loses no finished point). The points' results do not
    depend on where they ran.
    """
    with ExitStack() as closing:
        closing.enter_context(in_session_terms())
        if pool is None:
            pool = closing.enter_context(
                study_pool(workers, cluster=cluster, solve_here=solve_here)
            )
        return _run_study(spec, kind, values, store, pool, on_point, cancel)


def _run_study(
    spec: SessionSpec,
    kind: StudyKind,
    values: Sequence[float] | None,
    store: ResultStore | None,
    pool: WorkerPool,
    on_point: Callable[[int, int, StudyPoint], None] | None,
    cancel: Callable[[], bool] | None,
) -> StudyResult:
    check_study_size(spec, kind, values, workers=1 if pool.cluster is not None else pool.workers)
    if kind is StudyKind.SINGLE:
        values = tuple(range(spec.tasks.count))
    values = tuple(values if values is not None else DEFAULT_VALUES[kind])
    for value in values:  # every point's session must be valid before the pool starts
        if kind not in (StudyKind.SINGLE, StudyKind.FAMILIES):  # a group failing is a point
            study_spec(spec, kind, value)
    fingerprint = _fingerprint(spec, kind)
    done = _stored_points(store, fingerprint) if store is not None else {}
    todo = [value for value in values if _stage_name(kind, value) not in done]
    if len(todo) > 1:
        pool.start()  # the workers start (import, load) while this process reads its inputs
    inputs = problem_inputs(spec)
    run_id = None
    if store is not None:
        run_id = store.start_run(dump_session(spec), spec.name, software_versions())
    if pool.cluster is not None or pool.workers > 1:  # balancing only matters across workers
        todo = _longest_first(spec, kind, todo)
    points: dict[float, StudyPoint] = {
        value: done[_stage_name(kind, value)] for value in values if value not in todo
    }

    def finished(index: int, point: StudyPoint) -> None:
        points[todo[index]] = point
        if store is not None and run_id is not None:
            summary = {"fingerprint": fingerprint, "kind": kind.value, **point_summary(point)}
            store.finish_stage(
                run_id,
                _stage_name(kind, todo[index]),
                point.status,
                point.wall_time,
                point.iterations,
                summary,
            )
        if on_point is not None:
            on_point(len(points), len(values), point)

    status = RunStatus.FINISHED
    try:
        pool.run(
            study_point,
            [(spec, kind, value) for value in todo],
            on_done=finished,
            cancel=cancel,
        )
        cut_short = any(p.status == SolveStatus.CANCELLED.value for p in points.values())
        if len(points) < len(values) or cut_short:
            status = RunStatus.CANCELLED
    except KeyboardInterrupt:
        status = RunStatus.CANCELLED
        raise
    finally:
        if store is not None and run_id is not None:
            store.finish_run(run_id, status)
    ordered = tuple(points[value] for value in values if value in points)
    return StudyResult(kind, inputs.robot.joint_names, ordered, run_id)


def _longest_first(spec: SessionSpec, kind: StudyKind, values: list[float]) -> list[float]:
    """The points by their expected solve time, longest first, so the last points to finish
    are short ones and no worker waits long for another.

    An N_t or N_p point's time follows its size (`estimate_size`). The points of a w_t sweep
    are of one size, but its ends are the hard ones: a small w_t makes slow, long motions and a
    large one time-optimal motions on the actuator limits (paper session, 5 tasks, 10 points:
    518 and 391 iterations at the ends, 78-179 between), so the sweep is handed out from both
    ends inwards. Other studies keep their order."""
    if kind is StudyKind.W_T:
        ordered = sorted(values)
        return [ordered[i // 2] if i % 2 == 0 else ordered[-1 - i // 2] for i in range(len(values))]
    if kind not in (StudyKind.N_T, StudyKind.N_P):
        return values
    joints = load_session_robot(spec).nv

    def wall_time(value: float) -> float:
        size = session_size(study_spec(spec, kind, value), joints, workers=1)
        return estimate_size(size).wall_time

    return sorted(values, key=wall_time, reverse=True)


def stopped_study(
    spec: SessionSpec,
    kind: StudyKind,
    values: Sequence[float] | None,
    store_path: Path | None,
    received: Sequence[StudyPoint],
    run_id: int | None,
) -> StudyResult:
    """A study as far as it got when its process was ended on a cancel: the points received,
    and those of the same study already in the store at `store_path` (reused ones included);
    the point in progress is lost."""
    robot = load_session_robot(spec)
    if kind is StudyKind.SINGLE:
        values = tuple(range(spec.tasks.count))
    values = tuple(values if values is not None else DEFAULT_VALUES[kind])
    points = {point.value: point for point in received}
    if store_path is not None:
        with open_store(store_path) as store:
            for point in _stored_points(store, _fingerprint(spec, kind)).values():
                points.setdefault(point.value, point)
    ordered = tuple(points[float(v)] for v in values if float(v) in points)
    return StudyResult(kind, robot.joint_names, ordered, run_id)


def _stage_name(kind: StudyKind, value: float) -> str:
    return f"study:{kind.value}:{float(value):.6g}"


def _fingerprint(spec: SessionSpec, kind: StudyKind) -> str:
    """Identifies 'the same study on the same session' across reruns."""
    text = f"{kind.value}\n{dump_session(spec)}"
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _stored_points(store: ResultStore, fingerprint: str) -> dict[str, StudyPoint]:
    found: dict[str, StudyPoint] = {}
    for info in store.list_runs():
        for stage in store.load_run(info.run_id, arrays=False).stages:
            summary = stage.summary
            reusable = summary.get("status") != SolveStatus.CANCELLED.value  # cut short: rerun
            if (
                stage.name.startswith("study:")
                and summary.get("fingerprint") == fingerprint
                and reusable
            ):
                found[stage.name] = point_from_summary(summary)
    return found
