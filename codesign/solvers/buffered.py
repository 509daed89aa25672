"""A CasADi function evaluated on numpy arrays it holds, without converting to and from DM.

Calling a `casadi.Function` with numpy arguments converts each one to a DM element by element
in Python (`casadi.DM_from_array`) and wraps every output in a new DM: about 0.3 ms per call on
a one-task fixed-design chain (x of 282, p of 1274 entries), ten times the evaluation of its
objective. The solve loop evaluates small functions many times per solve (the start-point check,
the start gradient, the iteration probe's report every iteration), so they go through CasADi's
`Function.buffer()` instead: inputs and outputs are bound once to arrays held here, and a call
copies the inputs in, evaluates and copies the nonzeros out; inputs that stay the same over many
calls (the probe's bounds during a solve) are copied in once (`bind`). The numbers are the same
function's on the same inputs, bit for bit.
"""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np
import numpy.typing as npt

Vector = npt.NDArray[np.float64]


class BufferedFunction:
    """`function` on held buffers: dense inputs, outputs as the nonzeros of each output."""

    def __init__(self, function: ca.Function) -> None:
        for index in range(function.n_in()):
            if not function.sparsity_in(index).is_dense():
                raise ValueError(f"{function.name()}: input {index} is not dense")
        self.function = function
        self._buffer, self._evaluate = function.buffer()
        self._inputs = [np.zeros(function.nnz_in(i)) for i in range(function.n_in())]
        self._outputs = [np.zeros(function.nnz_out(i)) for i in range(function.n_out())]
        # The buffer keeps raw pointers: the arrays live (and keep their size) as long as self.
        for index, values in enumerate(self._inputs):
            self._buffer.set_arg(index, memoryview(values))
        for index, values in enumerate(self._outputs):
            self._buffer.set_res(index, memoryview(values))
        self._lock = threading.Lock()  # one evaluation at a time on the shared buffers

    def bind(self, index: int, values: npt.ArrayLike) -> None:
        """Input `index` is `values` until bound again or given to a call."""
        with self._lock:
            self._copy_in(index, values)

    def __call__(self, *inputs: npt.ArrayLike) -> list[Vector]:
        """The outputs' nonzeros (column-major, fresh arrays) at these leading inputs; the
        inputs after them keep their values (`bind`, or an earlier call).

        An evaluation that reports failure is repeated as a `Function` call, which raises (or
        returns) as it would have without the buffers.
        """
        if len(inputs) > len(self._inputs):
            raise ValueError(
                f"{self.function.name()} takes {len(self._inputs)} inputs, got {len(inputs)}"
            )
        with self._lock:
            for index, values in enumerate(inputs):
                self._copy_in(index, values)
            self._evaluate()
            if self._buffer.ret() != 0:
                outputs = self.function.call([ca.DM(held) for held in self._inputs])
                return [np.array(out.nonzeros(), dtype=float) for out in outputs]
            return [values.copy() for values in self._outputs]

    def _copy_in(self, index: int, values: npt.ArrayLike) -> None:
        held = self._inputs[index]
        values = np.asarray(values, dtype=float).reshape(-1)
        if values.size != held.size:  # copyto would broadcast a lone number
            raise ValueError(
                f"{self.function.name()} input {index} has {held.size} entries, got {values.size}"
            )
        np.copyto(held, values)
