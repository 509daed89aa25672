"""The stage chain's parameter vector p, from the problem's description and the scales.

One parameter matrix per stage group of the NLP (`codesign.solvers.fatrop.stage_nlp`), one
column per stage, packed by the group's `ParameterLayout`
(`codesign.solvers.fatrop.parameter_layout`, which lists the blocks) from named values.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import numpy.typing as npt

from codesign.solvers.description import ProblemDescription
from codesign.solvers.fatrop.stage_nlp import StageNlp

Vector = npt.NDArray[np.float64]


def stage_parameters(
    nlp: StageNlp,
    description: ProblemDescription,
    scale: Vector,
    objective_scale: float = 1.0,
    interval_extra: Mapping[str, Vector] | None = None,
) -> Vector:
    """p for `nlp`, given the per-variable scales (in the order of `nlp.groups`).

    `objective_scale` multiplies every task weight, i.e. the whole objective; `interval_extra`
    are the interval stages' extra blocks by name, shared by every interval stage (the
    fixed-design chain's `actuator_blocks`, `codesign.solvers.fatrop.fixed_stages`).
    """
    extra = dict(interval_extra or {})
    lay = nlp.layout
    task_weight = objective_scale * description.weights
    targets = np.array([task.target for task in description.tasks]).T
    matrices = []
    for group in nlp.groups:
        stages = group.stages
        count = stages.size
        task_of = stages // lay.stages_per_task
        values: dict[str, npt.ArrayLike] = {"s_x": scale[lay.state_indices(stages)]}
        if group.next_states is not None:
            values["s_next"] = scale[lay.state_indices(stages + 1)]
        if group.kind is nlp.kinds.final or group.kind is nlp.kinds.boundary:
            values |= {
                "target": targets[:, task_of],
                "weight": task_weight[task_of][None, :],
                "w_t": description.w_t,
                "w_pos": description.w_pos,
            }
        if group.kind is nlp.kinds.boundary:
            following = [description.tasks[i + 1] for i in task_of]
            values["start"] = np.array(
                [np.concatenate([t.start_q, t.start_v]) for t in following]
            ).T
        elif group.kind is not nlp.kinds.final:
            values |= {
                "s_u": scale[group.controls],
                "weight": task_weight[task_of][None, :],
                "payload": description.payload_mass,
                "step_fraction": 1.0 / (lay.points - 1),
                **extra,
            }
        matrices.append(group.kind.parameters.pack(count, values))
    return nlp.pack_parameters(matrices)
