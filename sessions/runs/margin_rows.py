"""Thermal figures and check margins of a run as plain rows, for summary.json, the CLI and the app.

Margins are percentages of the limit (`codesign.selection.margins`): 25.0 = a quarter of the limit
to spare, -10.0 = 10 % over; None where the catalogue gives no limit. Temperatures are degC.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence
from typing import Any

from catalogues.fits import fittable_motors
from codesign.model.thermal import WindingTemperature
from codesign.selection.candidates import Candidate, SelectionResult
from codesign.selection.fitted_thermal import FittedTemperature, codesign_temperatures
from codesign.selection.margins import PairMargins
from sessions.runs.pipeline import PipelineOutcome


def temperature_row(temperature: WindingTemperature | None) -> dict[str, Any] | None:
    """{peak_C, steady_C, max_C, ambient_C, margin_pct, runaway} (None without a prediction).

    A thermal runaway (no steady state) has `runaway` true and infinite peak, steady and margin,
    which summary.json writes as null.
    """
    if temperature is None:
        return None
    return {
        "peak_C": temperature.peak,
        "steady_C": temperature.steady,
        "max_C": temperature.limit,
        "ambient_C": temperature.ambient,
        "margin_pct": 100.0 * temperature.margin,
        "runaway": not math.isfinite(temperature.peak),
    }


def margin_percentages(margins: PairMargins) -> dict[str, float | None]:
    """{check name: margin in % of the limit} (None: no catalogue limit)."""
    return {m.check.value: (100.0 * m.margin if m.checked else None) for m in margins.margins}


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


def fitted_temperature_rows(outcome: PipelineOutcome) -> dict[int, dict[str, Any]]:
    """{joint index: temperature row plus the reference motor's part number and mass}."""
    rows = {}
    for fitted in fitted_temperatures(outcome):
        row = temperature_row(fitted.temperature) or {}
        row["reference_motor"] = fitted.reference.part_number
        row["reference_motor_mass_kg"] = fitted.reference.mass
        rows[fitted.joint] = row
    return rows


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


def candidate_part_extras(candidate: Candidate, joint: int) -> dict[str, Any]:
    """The winding temperature and margins of one joint of a ranked candidate."""
    if joint >= len(candidate.margins):
        return {}
    margins = candidate.margins[joint]
    return {
        "winding_temperature": temperature_row(margins.temperature),
        "margins_pct": margin_percentages(margins),
    }


def selection_checks(
    selection: SelectionResult, joint_names: Sequence[str], ambient: float
) -> dict[str, Any]:
    """Every screened pair's margins, how many pairs each check rejected, and what to relax."""
    passed = {(p.joint, p.motor.part_number, p.gearhead.part_number)
              for options in selection.options_per_joint for p in options}  # fmt: skip
    screened = []
    for margins in selection.screened:
        key = (margins.joint, margins.motor_part, margins.gearhead_part)
        screened.append(
            {
                "joint": joint_names[margins.joint],
                "motor": margins.motor_part,
                "gearhead": margins.gearhead_part,
                "passed": key in passed,
                "winding_temperature": temperature_row(margins.temperature),
                "margins_pct": margin_percentages(margins),
            }
        )
    return {
        "ambient_temperature_C": ambient,
        "screened": screened,
        "rejected_by": rejected_by(selection),
        "relax": [relaxation.describe() for relaxation in selection.relaxations],
    }


def rejected_by(selection: SelectionResult) -> dict[str, int]:
    """{check name: pairs it rejected}, most first (a pair failing two checks counts twice)."""
    counts: Counter[str] = Counter()
    seen = set()
    for rejection in selection.rejections:
        key = (rejection.joint, rejection.motor_part, rejection.gearhead_part)
        if rejection.margins is None or key in seen:
            continue
        seen.add(key)
        counts.update(m.check.value for m in rejection.margins.failing())
    return dict(counts.most_common())


def thermal_only_rejections(selection: SelectionResult) -> list[PairMargins]:
    """Screened pairs the winding temperature rejects and every other check accepts."""
    found = []
    for margins in selection.screened:
        failing = margins.failing()
        if failing and all(m.check.value == "winding temperature" for m in failing):
            found.append(margins)
    return found
