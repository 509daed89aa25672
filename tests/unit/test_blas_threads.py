"""A local pool's processes run their BLAS libraries on one thread each (one process per core
already): its workers, forked or spawned, and this process while the pool is open."""

from __future__ import annotations

import threading

from threadpoolctl import threadpool_info

from codesign.parallel import WorkerPool


def blas_threads() -> list[int]:
    import scipy.linalg  # noqa: F401  (scipy's own OpenBLAS, loaded by the engine's solves)

    return sorted(
        {entry["num_threads"] for entry in threadpool_info() if entry["user_api"] == "blas"}
    )


def test_forked_workers_and_this_process_use_one_blas_thread_while_the_pool_is_open() -> None:
    before = blas_threads()
    with WorkerPool(2) as pool:
        assert pool.run(blas_threads, [(), ()]) == [[1], [1]]
        assert blas_threads() == [1]
    assert blas_threads() == before


def test_spawned_workers_use_one_blas_thread() -> None:
    release = threading.Event()
    beside = threading.Thread(target=release.wait)  # another thread: the pool spawns
    beside.start()
    try:
        with WorkerPool(2) as pool:
            assert pool.run(blas_threads, [(), ()]) == [[1], [1]]
    finally:
        release.set()
        beside.join()
