"""Independent work units on a local process pool (default) or an existing Dask cluster.

Each unit is a picklable top-level function and its picklable arguments; results come back in
submission order whatever order they finish in. `on_done(index, result)` is called as each one
finishes, so callers can stream results into the session store. No home-made scheduler: the
local path is `concurrent.futures.ProcessPoolExecutor` (workers forked from a process with no
other thread, spawned beside threads such as the TUI's: `pool.start_method`), the cluster path
is `dask.distributed.Client`.

A `WorkerPool` keeps its worker processes for as long as it is open, so a whole pipeline run or
study starts them (and each builds its compiled solvers) once, not once per stage. `run_units`
without a pool opens one for the call. `WorkerPool.submit` starts units whose results are
collected later: a run hands its workers the work that does not need its own solve (`ahead`)
while this process solves.
"""

from codesign.parallel.batch import Batch
from codesign.parallel.pool import WorkerPool, run_units
from codesign.parallel.units import (
    POLL_INTERVAL,
    default_workers,
    ignore_interrupts,
    stopped_units_wait,
    unit_cancel,
)

__all__ = [
    "POLL_INTERVAL",
    "Batch",
    "WorkerPool",
    "default_workers",
    "ignore_interrupts",
    "run_units",
    "stopped_units_wait",
    "unit_cancel",
]
