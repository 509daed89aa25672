"""The stage chain's parameter vector p, from the problem's description and the scales.

One parameter matrix per stage group of the NLP (`codesign.solvers.fatrop.stage_nlp`), one
column per stage, with the rows `codesign.solvers.fatrop.stage_functions` reads:

- interval stage: scales of its state, controls and next state; task weight; payload mass;
  1/(N_p - 1);
- boundary stage: scales of its state and the next; the next task's start (q_0, v_0); the tail;
- final stage: scales of its state; the tail;

where the tail is the task's [target (3), weight, w_t, w_pos].
"""

from __future__ import annotations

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
    interval_tail: Vector | None = None,
) -> Vector:
    """p for `nlp`, given the per-variable scales (in the order of `nlp.groups`).

    `objective_scale` multiplies every task weight, i.e. the whole objective; `interval_tail`
    ends every interval stage's parameters (the fixed-design chain's actuators and ratings,
    `codesign.solvers.fatrop.fixed_stages`).
    """
    tail = np.zeros(0) if interval_tail is None else np.asarray(interval_tail, dtype=float)
    lay = nlp.layout
    task_weight = objective_scale * description.weights
    tails = np.array(
        [
            np.concatenate([task.target, [weight, description.w_t, description.w_pos]])
            for task, weight in zip(description.tasks, task_weight, strict=True)
        ]
    ).T
    matrices = []
    for group in nlp.groups:
        stages = group.stages
        states = scale[lay.state_indices(stages)]
        next_states = (
            scale[lay.state_indices(stages + 1)] if group.next_states is not None else None
        )
        task_of = stages // lay.stages_per_task
        if group.kind is nlp.kinds.final:
            matrices.append(np.vstack([states, tails[:, task_of]]))
        elif group.kind is nlp.kinds.boundary:
            following = [description.tasks[i + 1] for i in task_of]
            starts = np.array([np.concatenate([t.start_q, t.start_v]) for t in following]).T
            matrices.append(np.vstack([states, next_states, starts, tails[:, task_of]]))
        else:
            count = stages.size
            rows = [
                states,
                scale[group.controls],
                next_states,
                task_weight[task_of][None, :],
                np.full((1, count), description.payload_mass),
                np.full((1, count), 1.0 / (lay.points - 1)),
                np.tile(tail[:, None], (1, count)),
            ]
            matrices.append(np.vstack(rows))
    return nlp.pack_parameters(matrices)
