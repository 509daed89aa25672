"""The SQLite result store: round trips, crash safety, concurrency and refusing bad files."""

from __future__ import annotations

import os
import signal
import socket
import sqlite3
import subprocess
import sys
import textwrap
import threading
from pathlib import Path

import numpy as np
import pytest

from codesign.ocp.results import IterationReport
from sessions import (
    RunStatus,
    default_session,
    dump_session,
    open_store,
    store_path_for,
)
from sessions.errors import StoreError
from sessions.store_schema import STORE_VERSION, TABLES

REPO = Path(__file__).parents[2]
VERSIONS = {"python": "3.x", "codesign-tui": "test"}


def child_env() -> dict[str, str]:
    """Environment for helper processes: the repository importable, nothing else changed."""
    return {
        **os.environ,
        "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")]),
    }


def run_child(code: str, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-c", textwrap.dedent(code), *args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=child_env(),
    )


def sample_arrays() -> dict[str, np.ndarray]:
    rng = np.random.default_rng(3)
    return {
        "q": rng.normal(size=(4, 35, 3)),
        "timepts": np.linspace(0.0, 0.5, 35),
        "feasible": np.array([True, False, True]),
        "counts": np.arange(6, dtype=np.int32).reshape(2, 3),
        "scalar": np.array(2.5),
        "fortran": np.asfortranarray(rng.normal(size=(3, 2))),
        "empty": np.zeros((0, 3)),
    }


def write_finished_run(path: Path) -> int:
    """One complete run with two stages, arrays, an iteration log and a BOM file."""
    spec = default_session("quick")
    with open_store(path) as store:
        run = store.start_run(dump_session(spec), spec.name, VERSIONS)
        rows = [
            IterationReport(k, 10.0 / (k + 1), 1e-3, 1e-2, 0.1, 1.0, 0.01 * k) for k in range(5)
        ]
        store.record_iterations(run, "codesign", rows[:3])
        store.record_iterations(run, "codesign", rows[3:])
        summary = {"energy": np.float64(12.5), "design": np.array([0.8, 15.0]), "ok": True}
        store.finish_stage(run, "codesign", "converged", 1.25, 5, summary, sample_arrays())
        store.finish_stage(run, "bom", "finished", 0.01, 0, {"rows": 3})
        store.add_file(run, "bom.csv", "joint,motor\nbase_yaw,EC 45 flat\n")
        store.finish_run(run, RunStatus.FINISHED)
    return run


def test_store_path_sits_next_to_the_session() -> None:
    assert store_path_for(Path("/x/arm.toml")) == Path("/x/arm.sqlite")


def test_run_round_trip_with_arrays_files_and_iterations(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    run_id = write_finished_run(path)
    with open_store(path) as store:
        (info,) = store.list_runs()
        run = store.load_run(run_id)
        lazy = store.load_run(run_id, arrays=False)
        single = store.load_array(run_id, "codesign", "q")
    assert info.run_id == run_id and info.status is RunStatus.FINISHED
    assert info.session_name == "arm3-quick" and info.versions == VERSIONS
    assert info.finished_at is not None and info.finished_at >= info.started_at
    assert (info.pid, info.hostname) == (os.getpid(), socket.gethostname())
    assert run.spec_toml == dump_session(default_session("quick"))
    assert [stage.name for stage in run.stages] == ["codesign", "bom"]
    codesign = run.stage("codesign")
    assert (codesign.status, codesign.wall_s, codesign.iterations) == ("converged", 1.25, 5)
    assert codesign.summary == {"energy": 12.5, "design": [0.8, 15.0], "ok": True}
    for key, expected in sample_arrays().items():
        assert codesign.arrays[key].dtype == expected.dtype
        np.testing.assert_array_equal(codesign.arrays[key], expected)
    np.testing.assert_array_equal(single, sample_arrays()["q"])
    assert lazy.stage("codesign").arrays == {}
    assert run.files == {"bom.csv": "joint,motor\nbase_yaw,EC 45 flat\n"}
    assert [row.iteration for row in run.iterations["codesign"]] == [0, 1, 2, 3, 4]
    expected = IterationReport(2, 10.0 / 3, 1e-3, 1e-2, 0.1, 1.0, 0.02)
    assert run.iterations["codesign"][2] == expected


def test_iterations_keep_nan(tmp_path: Path) -> None:
    """fatrop reports NaN where it logs nothing; SQLite stores NULL and it reads back as NaN."""
    with open_store(tmp_path / "s.sqlite") as store:
        run = store.start_run("", "x", VERSIONS)
        store.record_iterations(
            run, "codesign", [IterationReport(0, 1.0, np.nan, 0.5, 0.1, 0.0, np.nan)]
        )
        store.record_iterations(
            run, "codesign", [IterationReport(1, 0.5, 0.1, 0.2, 0.01, 1.0, 0.3)]
        )
        store.record_iterations(run, "codesign", [])
        rows = store.load_run(run).iterations["codesign"]
    assert rows[0].iteration == 0 and np.isnan(rows[0].primal_infeasibility)
    assert np.isnan(rows[0].elapsed)
    assert rows[1] == IterationReport(1, 0.5, 0.1, 0.2, 0.01, 1.0, 0.3)


def test_the_store_keeps_the_solver_of_every_iteration(tmp_path: Path) -> None:
    """Who made each report, as the run log showed it live: a fatrop solve that failed and was
    solved again with IPOPT reads back as such (store version 2, `iterations.solver`)."""
    reports = [
        IterationReport(0, 1.0, 0.1, 0.2, 0.01, 1.0, 0.3, solver="fatrop"),
        IterationReport(0, 2.0, 0.1, 0.2, 0.01, 1.0, 0.5, solver="ipopt"),
        IterationReport(1, 0.5, 0.1, 0.2, 0.01, 1.0, 0.9, solver="decomposed"),
        IterationReport(2, 0.4, 0.1, 0.2, 0.01, 1.0, 1.0),
    ]
    with open_store(tmp_path / "s.sqlite") as store:
        run = store.start_run("", "x", VERSIONS)
        store.record_iterations(run, "codesign", reports)
    with open_store(tmp_path / "s.sqlite") as store:
        rows = store.load_run(run).iterations["codesign"]
    assert [row.solver for row in rows] == ["fatrop", "ipopt", "decomposed", ""]
    assert rows == tuple(reports)


def test_iteration_buffer_writes_in_batches_and_on_exit(tmp_path: Path) -> None:
    with open_store(tmp_path / "s.sqlite") as store:
        run = store.start_run("", "x", VERSIONS)
        with store.iteration_buffer(run, "codesign", batch_size=4) as log:
            for k in range(6):
                log(IterationReport(k, 1.0, 0.0, 0.0, 0.1, 1.0, 0.0))
            assert len(store.load_run(run).iterations["codesign"]) == 4
        assert len(store.load_run(run).iterations["codesign"]) == 6


def test_a_stage_is_written_once_and_object_arrays_are_refused(tmp_path: Path) -> None:
    with open_store(tmp_path / "s.sqlite") as store:
        run = store.start_run("", "x", VERSIONS)
        store.finish_stage(run, "codesign", "converged", 1.0, 3, {})
        with pytest.raises(StoreError, match="already has a stage 'codesign'"):
            store.finish_stage(run, "codesign", "converged", 1.0, 3, {})
        with pytest.raises(StoreError, match="cannot be stored"):
            store.finish_stage(run, "select", "ok", 1.0, 3, {}, {"bad": np.array([object()])})
        with pytest.raises(StoreError, match="no run with id 99"):
            store.finish_stage(99, "codesign", "converged", 1.0, 3, {})
        assert [stage.name for stage in store.load_run(run).stages] == ["codesign"]


def test_stage_transaction_rolls_back_as_a_whole(tmp_path: Path) -> None:
    with open_store(tmp_path / "s.sqlite") as store:
        run = store.start_run("", "x", VERSIONS)
        with pytest.raises(TypeError):
            store.finish_stage(run, "codesign", "converged", 1.0, 3, {"bad": object()})
        assert store.load_run(run).stages == ()


def test_writes_from_a_worker_thread(tmp_path: Path) -> None:
    with open_store(tmp_path / "s.sqlite") as store:
        run = store.start_run("", "x", VERSIONS)
        rows = [IterationReport(k, 1.0, 0.0, 0.0, 0.1, 1.0, 0.0) for k in range(10)]
        worker = threading.Thread(target=store.record_iterations, args=(run, "codesign", rows))
        worker.start()
        worker.join()
        assert len(store.load_run(run).iterations["codesign"]) == 10


def dead_pid() -> int:
    """The pid of a process that has exited and been reaped."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


def test_runs_of_dead_processes_are_marked_interrupted_on_open(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    with open_store(path) as store:
        ours = store.start_run("", "alive", VERSIONS)
        crashed = store.start_run("", "crashed", VERSIONS)
        reused = store.start_run("", "pid reused", VERSIONS)
        remote = store.start_run("", "other host", VERSIONS)
        done = store.start_run("", "done", VERSIONS)
        store.finish_run(done, "failed")
    with sqlite3.connect(path) as raw:
        raw.execute("UPDATE runs SET pid = ? WHERE id = ?", (dead_pid(), crashed))
        raw.execute("UPDATE runs SET pid_started = 'earlier' WHERE id = ?", (reused,))
        raw.execute("UPDATE runs SET hostname = 'elsewhere', pid = ? WHERE id = ?", (1, remote))
    raw.close()
    with open_store(path) as store:
        status = {info.run_id: info.status for info in store.list_runs()}
    assert status[ours] is RunStatus.RUNNING
    assert status[crashed] is RunStatus.INTERRUPTED
    if Path("/proc/self/stat").exists():
        assert status[reused] is RunStatus.INTERRUPTED
    assert status[remote] is RunStatus.RUNNING
    assert status[done] is RunStatus.FAILED


KILLED_WRITER = """
    import sys
    import numpy as np
    from codesign.ocp.results import IterationReport
    from sessions.store import open_store

    with open_store(sys.argv[1]) as store:
        run = store.start_run("name = 'victim'", "victim", {"python": "x"})
        arrays = {"q": np.ones((35, 3))}
        store.finish_stage(run, "codesign", "converged", 0.5, 7, {"e": 1.0}, arrays)
        k = 0
        while True:
            store.record_iterations(
                run, "select",
                [IterationReport(k + i, 1.0, 1e-3, 1e-3, 0.1, 1.0, 0.0) for i in range(25)],
            )
            k += 25
            if k == 250:
                print(run, flush=True)
"""


def test_kill_9_while_writing_leaves_the_store_sound(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    earlier = write_finished_run(path)
    with open_store(path) as store:
        before = store.load_run(earlier)
    child = run_child(KILLED_WRITER, str(path))
    assert child.stdout is not None
    victim = int(child.stdout.readline())  # it has written 250 rows and keeps going
    os.kill(child.pid, signal.SIGKILL)
    child.wait(timeout=10)
    assert child.returncode == -signal.SIGKILL
    with open_store(path) as store:
        assert store.integrity_check() == "ok"
        after = store.load_run(earlier)
        killed = store.load_run(victim)
    assert after.info == before.info and after.files == before.files
    assert after.iterations == before.iterations and after.spec_toml == before.spec_toml
    for old, new in zip(before.stages, after.stages, strict=True):
        assert (old.name, old.summary, old.wall_s) == (new.name, new.summary, new.wall_s)
        for key, array in old.arrays.items():
            np.testing.assert_array_equal(new.arrays[key], array)
    assert killed.info.status is RunStatus.INTERRUPTED
    np.testing.assert_array_equal(killed.stage("codesign").arrays["q"], np.ones((35, 3)))
    logged = [row.iteration for row in killed.iterations["select"]]
    assert len(logged) >= 250 and len(logged) % 25 == 0
    assert logged == list(range(len(logged)))


CONCURRENT_WRITER = """
    import sys
    from codesign.ocp.results import IterationReport
    from sessions.store import open_store

    with open_store(sys.argv[1]) as store:
        run = store.start_run("", sys.argv[2], {"python": "x"})
        for k in range(200):
            report = IterationReport(k, float(k), 0.0, 0.0, 0.1, 1.0, 0.0)
            store.record_iterations(run, "codesign", [report])
        store.finish_stage(run, "codesign", "converged", 0.1, 200, {"writer": sys.argv[2]})
        store.finish_run(run, "finished")
"""


def test_two_processes_write_to_one_store_at_once(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    open_store(path).close()
    writers = [run_child(CONCURRENT_WRITER, str(path), name) for name in ("a", "b")]
    for writer in writers:
        _, error = writer.communicate(timeout=60)
        assert writer.returncode == 0, error
    with open_store(path) as store:
        runs = store.list_runs()
        assert sorted(info.session_name for info in runs) == ["a", "b"]
        for info in runs:
            stored = store.load_run(info.run_id)
            assert info.status is RunStatus.FINISHED
            assert [row.iteration for row in stored.iterations["codesign"]] == list(range(200))
            assert stored.stage("codesign").summary == {"writer": info.session_name}


def test_random_bytes_are_not_a_database_and_stay_untouched(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    content = np.random.default_rng(0).bytes(8192)
    path.write_bytes(content)
    with pytest.raises(StoreError) as caught:
        open_store(path)
    assert caught.value.message == f"{path}: file is not a database"
    assert path.read_bytes() == content


def test_a_newer_store_is_refused_and_not_rewritten(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    write_finished_run(path)
    with sqlite3.connect(path) as raw:
        raw.execute(f"PRAGMA user_version = {STORE_VERSION + 1}")
    raw.close()
    content = path.read_bytes()
    with pytest.raises(StoreError, match=r"written by a newer codesign-tui .*; upgrade"):
        open_store(path)
    assert path.read_bytes() == content


def test_a_store_with_missing_tables_is_corrupt(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    open_store(path).close()
    with sqlite3.connect(path) as raw:
        raw.execute("DROP TABLE iterations")
    raw.close()
    with pytest.raises(StoreError, match="corrupt: missing tables iterations"):
        open_store(path)


def test_another_programs_database_is_refused(tmp_path: Path) -> None:
    path = tmp_path / "other.sqlite"
    with sqlite3.connect(path) as raw:
        raw.execute("CREATE TABLE notes (text TEXT)")
    raw.close()
    with pytest.raises(StoreError, match="not a codesign-tui result store"):
        open_store(path)


def test_a_store_locked_beyond_the_timeout_says_so(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    with open_store(path, busy_timeout=0.2) as store:
        holder = sqlite3.connect(path, isolation_level=None)
        holder.execute("BEGIN IMMEDIATE")
        try:
            with pytest.raises(StoreError) as caught:
                store.start_run("", "x", VERSIONS)
        finally:
            holder.execute("ROLLBACK")
            holder.close()
        assert caught.value.message == (
            f"{path}: store is locked by another process; wait or close it"
        )
        assert store.start_run("", "x", VERSIONS) == 1


def test_missing_folder_is_a_store_error(tmp_path: Path) -> None:
    with pytest.raises(StoreError, match=str(tmp_path / "absent")):
        open_store(tmp_path / "absent" / "s.sqlite")


def test_notes_deletion_and_final_status(tmp_path: Path) -> None:
    path = tmp_path / "s.sqlite"
    run = write_finished_run(path)
    with open_store(path) as store:
        store.set_note(run, "paper settings")
        assert store.list_runs()[0].note == "paper settings"
        with pytest.raises(ValueError, match="final status"):
            store.finish_run(run, "running")
        store.delete_run(run)
        assert store.list_runs() == []
    with sqlite3.connect(path) as raw:
        counts = [raw.execute(f"SELECT COUNT(*) FROM {t}").fetchone()[0] for t in TABLES]
    raw.close()
    assert counts == [0] * len(TABLES)
