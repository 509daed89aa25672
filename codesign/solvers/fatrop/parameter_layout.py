"""The stage chain's parameter layouts: named blocks, packed and read in one place.

Each kind of stage (`codesign.solvers.fatrop.stage_functions`) reads its parameter vector
through one `ParameterLayout`; `codesign.solvers.fatrop.parameters` packs the numbers through
the same object, so the order of the blocks is written down once, here:

- interval stage (s intervals): s_x (nx), s_u (s nv), s_next (nx), weight, payload,
  step_fraction = 1/(N_p - 1), then a fixed-design chain's `ACTUATOR_BLOCKS`;
- boundary stage: s_x, s_next, start = the next task's (q_0, v_0) (2 nv), then `TERMINAL_BLOCKS`;
- final stage: s_x, then `TERMINAL_BLOCKS`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import casadi as ca
import numpy as np
import numpy.typing as npt

from codesign.ocp.transcription import ACTUATOR_FIELDS

Blocks = tuple[tuple[str, int], ...]

TERMINAL_BLOCKS: Blocks = (("target", 3), ("weight", 1), ("w_t", 1), ("w_pos", 1))
"""What a task's terminal cost reads (`codesign.ocp.transcription.terminal_cost`)."""


def actuator_blocks(nv: int) -> Blocks:
    """A fixed-design interval stage's blocks after the co-design's (see
    `codesign.solvers.fatrop.fixed_stages`): the packed actuators, the torque-row and speed-row
    factors and the RMS weight per joint."""
    return (
        ("actuators", nv * len(ACTUATOR_FIELDS)),
        ("torque_factor", nv),
        ("speed_factor", nv),
        ("rms_weight", nv),
    )


@dataclass(frozen=True, slots=True)
class ParameterLayout:
    """Named blocks of one stage kind's parameter vector, in order."""

    blocks: Blocks

    @property
    def size(self) -> int:
        return sum(size for _, size in self.blocks)

    def slices(self) -> dict[str, slice]:
        """Where each block sits in the vector."""
        out, offset = {}, 0
        for name, size in self.blocks:
            out[name] = slice(offset, offset + size)
            offset += size
        return out

    def views(self, par: ca.SX) -> dict[str, ca.SX]:
        """The blocks of the symbolic vector `par` by name."""
        if par.numel() != self.size:
            raise ValueError(f"parameter vector of {par.numel()} entries, layout has {self.size}")
        return {name: par[where] for name, where in self.slices().items()}

    def pack(self, count: int, values: Mapping[str, npt.ArrayLike]) -> npt.NDArray[np.float64]:
        """The (size, count) parameter matrix of `count` stages, one column per stage.

        Each block's value is a (size, count) matrix, or one column (shape (size,), a scalar for
        a block of 1) that every stage shares.
        """
        missing = {name for name, _ in self.blocks} ^ set(values)
        if missing:
            raise ValueError(f"parameter blocks missing or unknown: {sorted(missing)}")
        rows = []
        for name, size in self.blocks:
            value = np.asarray(values[name], dtype=float)
            if value.ndim < 2:
                value = np.tile(value.reshape(size, 1), (1, count))
            if value.shape != (size, count):
                raise ValueError(
                    f"parameter block {name}: shape {value.shape}, expected {(size, count)}"
                )
            rows.append(value)
        return np.vstack(rows)


def interval_layout(nv: int, nx: int, steps: int, extra: Blocks = ()) -> ParameterLayout:
    """An interval stage of `steps` intervals, state size `nx`, then the `extra` blocks."""
    shared = (("s_x", nx), ("s_u", steps * nv), ("s_next", nx))
    scalars = (("weight", 1), ("payload", 1), ("step_fraction", 1))
    return ParameterLayout((*shared, *scalars, *extra))


def boundary_layout(nv: int, nx: int) -> ParameterLayout:
    """A task's last node before the next task (state size `nx`)."""
    return ParameterLayout((("s_x", nx), ("s_next", nx), ("start", 2 * nv), *TERMINAL_BLOCKS))


def final_layout(nx: int) -> ParameterLayout:
    """The last task's last node."""
    return ParameterLayout((("s_x", nx), *TERMINAL_BLOCKS))
