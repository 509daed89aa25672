"""The co-design's winding temperatures: its continuous motors with the thermal figures of the
nearest catalogue motor, and a warning per joint over its maximum (rows in `sessions.runs.report`).
"""

from __future__ import annotations

import math

from catalogues.fits import fittable_motors
from codesign.selection.fitted_thermal import FittedTemperature, codesign_temperatures
from sessions.runs.pipeline import PipelineOutcome


def ambient_temperature(outcome: PipelineOutcome) -> float:
    """The session's ambient temperature of the thermal check, degC."""
    return outcome.inputs.spec.selection.ambient_temperature


def fitted_temperatures(outcome: PipelineOutcome) -> tuple[FittedTemperature, ...]:
    """Winding temperature per joint of the co-design's continuous motors (empty without one).

    Each joint borrows the thermal figures of the nearest-in-mass motor the model is fitted on
    (`codesign.selection.fitted_thermal`).
    """
    codesign = outcome.codesign
    if codesign is None or codesign.design is None or not codesign.status.usable:
        return ()
    spec = outcome.inputs.spec.catalogue
    motors = fittable_motors(
        outcome.inputs.catalogue, spec.motor_families or None, spec.voltages or None
    )
    return codesign_temperatures(codesign, motors, ambient_temperature(outcome))


def thermal_warnings(outcome: PipelineOutcome) -> list[str]:
    """A sentence per co-design joint whose predicted winding temperature is over the maximum."""
    names = outcome.inputs.robot.joint_names
    warnings = []
    for fitted in fitted_temperatures(outcome):
        t = fitted.temperature
        if t.exceeded:
            peak = "runs away thermally" if math.isinf(t.peak) else f"reaches {t.peak:.0f} °C"
            warnings.append(
                f"the co-design's {names[fitted.joint]} motor ({fitted.motor_mass:.3g} kg) {peak} "
                f"with the tasks repeated at {t.ambient:g} °C, over its {t.limit:g} °C maximum "
                f"(thermal figures of {fitted.reference.label}); the co-design does not constrain "
                "temperature, selection's thermal check judges the catalogue parts"
            )
    return warnings
