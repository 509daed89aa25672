"""One thread for the BLAS and LAPACK libraries of every process of a local pool.

numpy and scipy each load an OpenBLAS that starts one thread per core. A pool already runs one
process per core, and each process's OpenBLAS threads then compete for the same cores; OpenBLAS
waits for its threads by spinning, so the inner problems' larger KKT solves (6-joint arms) ran
tens of times slower in a pool than alone (docs/decisions.md, "One BLAS thread per pool
process"). One thread also makes a run's floating-point results independent of the machine's
core count. Limits are set through `threadpoolctl`, which reaches the libraries already loaded;
numpy's and scipy's are loaded first, so that none is loaded after the limit.
"""

from __future__ import annotations

import importlib
from typing import Any

from threadpoolctl import threadpool_limits

LINEAR_ALGEBRA_MODULES = ("numpy", "scipy.linalg")
"""Modules whose import loads the BLAS libraries the engine uses (numpy's and scipy's own)."""


def one_blas_thread() -> Any:
    """Limit every BLAS library of this process to one thread, until the returned object's
    `restore_original_limits()`."""
    for module in LINEAR_ALGEBRA_MODULES:
        importlib.import_module(module)
    return threadpool_limits(limits=1, user_api="blas")
