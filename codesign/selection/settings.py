"""How component selection searches the catalogue and how it solves the designs it finds."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

from catalogues.friction import PAPER_PAIRINGS
from codesign.errors import SelectionError
from codesign.selection.margins import DEFAULT_AMBIENT_TEMPERATURE

REOPTIMISE_MARGIN = 0.3
"""A pair over a catalogue limit on the co-design's own motion by at most this share is still
re-optimised, its ratings held as constraints (the motion adapts); beyond it, it is rejected."""
ESTIMATE_ERROR = 0.02
"""The least share by which the search assumes re-optimising a design may lower its cost below
its estimate (the co-design's motion costed with its parts, `codesign.selection.estimate`);
the share it assumes grows with those measured (`codesign.selection.search`)."""
MAX_ESTIMATED = 65_536
"""Most catalogue designs selection estimates (4 options on each of 8 joints)."""


@dataclass(frozen=True, slots=True)
class SelectionSettings:
    """How many catalogue neighbours to try, from which families, and how to solve them."""

    neighbours: int = 1
    """k: motors just below and just above the optimal mass, and gearheads around the ratio."""
    motor_families: tuple[str, ...] | None = None
    """Motor families or family groups (`catalogues.families`) to choose from; ``None``: every
    bare, selectable motor of the catalogue's default families (the EC flat file)."""
    voltages: tuple[float, ...] | None = None
    """Nominal motor voltages in V to keep; ``None`` keeps all."""
    extra_pairings: Mapping[str, tuple[str, ...]] = field(
        default_factory=lambda: dict(PAPER_PAIRINGS)
    )
    """Motor family -> gearhead families paired beyond maxon's lists. Without an entry, a family
    maxon lists no gearhead for (EC 90 flat) has no candidates."""
    workers: int | None = None
    """Parallel solver processes; ``None``: one per core (`codesign.parallel.default_workers`);
    1 solves in this process. A pool passed to `select_components` wins."""
    max_designs: int = 256
    """Re-optimise at most this many designs, best estimate first (`codesign.selection.search`:
    the search usually stops long before, once no estimate left can beat the best cost)."""
    max_estimated: int = MAX_ESTIMATED
    """Refuse to estimate more designs than this (TooManyDesignsError)."""
    estimate_error: float = ESTIMATE_ERROR
    """Largest share by which a re-optimisation lowers a cost below its estimate: the stopping
    rule's bound (0 trusts the estimate fully, 1 re-optimises every design)."""
    limit_tolerance: float = REOPTIMISE_MARGIN
    """Relative allowance over each catalogue limit on the co-design's motion within which a pair
    is re-optimised under its ratings instead of rejected (0.3: 30 %); the static load
    (`codesign.selection.static_load`) has none."""
    ambient_temperature: float = DEFAULT_AMBIENT_TEMPERATURE
    """Ambient temperature of the thermal check, degC (maxon rates its motors at 25 degC)."""

    def validate(self) -> None:
        """Raise SelectionError for settings selection cannot use."""
        if self.neighbours < 1:
            raise SelectionError(
                f"SelectionSettings.neighbours must be >= 1, got {self.neighbours}",
                hint="use 1 or 2 (parts on each side of the optimum)",
            )
        if self.workers is not None and self.workers < 1:
            raise SelectionError(
                f"SelectionSettings.workers must be >= 1, got {self.workers}",
                hint="leave it unset to use every core",
            )
        if self.max_designs < 1:
            raise SelectionError(
                f"SelectionSettings.max_designs must be >= 1, got {self.max_designs}"
            )
        if self.max_estimated < 1:
            raise SelectionError(
                f"SelectionSettings.max_estimated must be >= 1, got {self.max_estimated}"
            )
        if not (math.isfinite(self.estimate_error) and 0.0 <= self.estimate_error <= 1.0):
            raise SelectionError(
                f"SelectionSettings.estimate_error must be in [0, 1], got {self.estimate_error}",
                hint="1 re-optimises every design",
            )
        if not (math.isfinite(self.limit_tolerance) and self.limit_tolerance >= 0.0):
            raise SelectionError(
                f"SelectionSettings.limit_tolerance must be >= 0, got {self.limit_tolerance}",
                hint="0 rejects a pair as soon as a load exceeds a catalogue limit",
            )
        if not (math.isfinite(self.ambient_temperature) and -50.0 <= self.ambient_temperature):
            raise SelectionError(
                "SelectionSettings.ambient_temperature must be a temperature in degC >= -50, "
                f"got {self.ambient_temperature}",
                hint="maxon rates its motors at 25 degC",
            )
