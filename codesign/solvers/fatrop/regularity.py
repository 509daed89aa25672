"""A NaN or inf in the stage NLP is found before fatrop sees it, and named.

fatrop does not stop on a non-finite evaluation: with a NaN bound row (a continuous joint's
(-inf, inf) range) it spun for 600 s after iteration 0 without calling back into Python, so
neither Ctrl-C nor the cancel gate could stop it. Every NLP function is therefore evaluated once
at the start point; the first non-finite entry becomes a failed result whose message names the
function, the row and where it sits in the stage chain, and the co-design falls back to IPOPT.

The check runs before every solve, so `StartCheck` evaluates the functions on held buffers
(`codesign.solvers.buffered`) and only a start that fails it is evaluated again the slow way, to
name the entry (`first_non_finite`).
"""

from __future__ import annotations

from collections.abc import Mapping

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.solvers.buffered import BufferedFunction
from codesign.solvers.fatrop.layout import StageLayout

CHECKED_FUNCTIONS = ("nlp_f", "nlp_g", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")
"""nlpsol's names of the functions fatrop evaluates, in the order they are checked."""


class StartCheck:
    """`first_non_finite` for one compiled solver's functions, on held buffers."""

    def __init__(self, functions: Mapping[str, ca.Function], layout: StageLayout) -> None:
        self._functions, self._layout = functions, layout
        self._buffered = [BufferedFunction(functions[name]) for name in CHECKED_FUNCTIONS]
        hessian = self._buffered[CHECKED_FUNCTIONS.index("nlp_hess_l")]
        hessian.bind(2, 1.0)  # unit multipliers, as `first_non_finite` takes them
        hessian.bind(3, np.ones(layout.rows))

    def __call__(
        self, x: npt.NDArray[np.float64], parameters: npt.NDArray[np.float64]
    ) -> str | None:
        """As `first_non_finite(functions, layout, x, parameters)`, at a fraction of its cost
        when every output is finite (the usual case)."""
        for function in self._buffered:
            if not all(np.isfinite(out).all() for out in function(x, parameters)):
                return first_non_finite(self._functions, self._layout, x, parameters)
        return None


def first_non_finite(
    functions: Mapping[str, ca.Function],
    layout: StageLayout,
    x: npt.NDArray[np.float64],
    parameters: npt.NDArray[np.float64],
) -> str | None:
    """One line naming the first NaN/inf output at (x, p), or None when all are finite.

    The Hessian is evaluated with unit multipliers, so a non-finite second derivative of any
    row shows; the caller must keep the iteration probe (inside it) from recording the call.
    """
    multipliers = np.ones(layout.rows)
    for name in CHECKED_FUNCTIONS:
        function = functions[name]
        arguments = [x, parameters] + ([1.0, multipliers] if name == "nlp_hess_l" else [])
        for index, output in enumerate(function.call(arguments)):
            values = ca.DM(output)
            if values.is_regular():  # in C++; the nonzeros as a Python list cost 50x more
                continue
            bad = np.flatnonzero(~np.isfinite(np.asarray(values.nonzeros(), dtype=float)))
            if bad.size:
                row, column = _position(values.sparsity(), int(bad[0]))
                what = "NaN" if np.isnan(values.nonzeros()[int(bad[0])]) else "inf"
                where = _where(layout, name, function.name_out(index), row, column)
                return f"{name} output {function.name_out(index)} is {what} at {where}"
    return None


def _position(sparsity: ca.Sparsity, nonzero: int) -> tuple[int, int]:
    rows, columns = sparsity.get_triplet()
    return int(rows[nonzero]), int(columns[nonzero])


def _where(layout: StageLayout, function: str, output: str, row: int, column: int) -> str:
    """Row (and column) in the words of the stage chain."""
    if function in ("nlp_g", "nlp_jac_g") and output in ("g", "jac_g_x"):
        text = f"row {row} ({describe_row(layout, row)})"
        return text if output == "g" else f"{text}, column {column}"
    if function == "nlp_f":
        return "the objective"
    return f"variable {row} ({describe_variable(layout, row)})"


def describe_row(layout: StageLayout, row: int) -> str:
    """Which task, stage and kind of row a constraint row is."""
    stage = int(np.searchsorted(layout.row_offsets, row, side="right") - 1)
    local = row - int(layout.row_offsets[stage])
    task, index = divmod(stage, layout.stages_per_task)
    gap = layout.nx if stage < layout.stages - 1 else 0
    steps = int(layout.step_counts[stage])
    if local < gap:
        kind = "dynamics gap"
    elif local - gap < layout.limit_rows(steps):
        kind = "actuator limit row"
    elif (local - gap - layout.limit_rows(steps)) % (layout.limited_joints + layout.nv) < (
        layout.limited_joints
    ):
        kind = "inner-node position bound"
    else:
        kind = "inner-node speed bound"
    return f"task {task}, stage {index}: {kind}"


def describe_variable(layout: StageLayout, variable: int) -> str:
    """Which task, stage and slot (state or control) a decision variable is."""
    stage = int(np.searchsorted(layout.offsets, variable, side="right") - 1)
    local = variable - int(layout.offsets[stage])
    task, index = divmod(stage, layout.stages_per_task)
    slot = "state" if local < layout.nx else "control"
    return f"task {task}, stage {index}: {slot} {local if local < layout.nx else local - layout.nx}"
