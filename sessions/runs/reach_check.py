"""Before a run builds anything: can the session's catalogue hold its robot against gravity?

`session_reach` compares each joint's gravity torque at the tasks with the strongest pair the
session's selection can try inside its design bounds (`codesign.selection.reach`), by the
computation selection's own static-load check makes (`codesign.selection.holding`), so a robot
selection would refuse for its static load whatever the co-design ends at is refused here.
`run_pipeline` calls `refuse_out_of_reach` first: when a joint is out of reach and the run would
select parts, the run is refused with one line naming the joints, the shortfall and what to change
(`codesign.errors.OutOfReachError`: the batch exits with code 2, the app shows it in a dialog);
when selection is skipped it is a warning and the co-design runs.

The baseline's peak is the second need: the trapezoidal motions at the initial design, evaluated
without any solve (`evaluate_baseline`, milliseconds). A joint whose baseline peak exceeds the
strongest pair is a warning, not a refusal: trajectory optimisation may slow the motion (free
final time) until the peak fits, so only gravity is a hard bound.
"""

from __future__ import annotations

from codesign.errors import OutOfReachError
from codesign.selection.reach import ReachCheck, check_reach, peak_shortfalls
from codesign.solvers.solve import evaluate_baseline
from sessions.engine_names import session_text
from sessions.runs.inputs import ProblemInputs, selection_settings

__all__ = ["OutOfReachError", "baseline_peak_warnings", "refuse_out_of_reach", "session_reach"]


def session_reach(inputs: ProblemInputs) -> ReachCheck:
    """The session's robot and tasks against its selection families' strongest pair."""
    settings = selection_settings(inputs.spec, workers=1)
    motors = inputs.catalogue.filter_motors(
        settings.motor_families, settings.voltages, bare_only=True, selectable_only=True
    )
    bounds = inputs.bounds
    families = ", ".join(settings.motor_families or ("the EC flat motors",))
    return check_reach(
        inputs.robot,
        inputs.tasks,
        inputs.catalogue,
        motors,
        fits=inputs.fits,
        pairings=settings.extra_pairings,
        payload_mass=inputs.setup.payload_mass,
        mass_bounds=bounds.motor_mass,
        ratio_bounds=bounds.gear_ratio,
        count=settings.neighbours,
        families=families,
    )


def refuse_out_of_reach(inputs: ProblemInputs, *, selecting: bool) -> tuple[str, ...]:
    """Raise when selection would run and a joint is out of reach; else the warnings to show.

    Raises:
        OutOfReachError: `selecting` and a joint's gravity need exceeds the strongest pair.
    """
    reach = session_reach(inputs)
    warnings = tuple(text for text in (reach.model_message(),) if text)
    if reach.ok:
        return (*warnings, *baseline_peak_warnings(inputs, reach))
    if selecting:
        raise OutOfReachError(reach.message(), hint=session_text(reach.hint()))
    return (f"{reach.message()}; the selection is skipped, so the co-design runs", *warnings)


def baseline_peak_warnings(inputs: ProblemInputs, reach: ReachCheck) -> tuple[str, ...]:
    """Joints whose baseline (trapezoid at the initial design) peak exceeds the strongest pair."""
    problem = inputs.problem
    baseline = evaluate_baseline(problem)
    shortfalls = peak_shortfalls(baseline, problem.robot.joint_names, reach.strongest)
    return tuple(
        f"the baseline motion asks more than the catalogue gives: {text}; trajectory optimisation "
        "must slow it down (or choose stronger families)"
        for text in shortfalls
    )
