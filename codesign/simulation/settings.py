"""Settings of the closed-loop simulation check: integration rate, loop gains, trace sampling."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from codesign.errors import TaskError


@dataclass(frozen=True, slots=True)
class SimulationSettings:
    """Rate, controller gains and trace downsampling of the simulation check."""

    rate: float = 10000.0
    """Integration rate, Hz; each task's step is its duration over round(T * rate) steps."""
    position_gain: float = 40.0
    """Position loop gain K_p, 1/s."""
    velocity_gain: float = 400.0
    """Velocity loop gain K_v, 1/s (scaled by each joint's inertia)."""
    record_every: int = 10
    """Store every this many steps in the traces (the metrics use every step)."""

    def validate(self) -> None:
        """Raise TaskError for settings no simulation can use."""
        checks = {
            "rate must be > 0 Hz": self.rate > 0.0 and np.isfinite(self.rate),
            "position_gain must be >= 0 1/s": self.position_gain >= 0.0
            and np.isfinite(self.position_gain),
            "velocity_gain must be >= 0 1/s": self.velocity_gain >= 0.0
            and np.isfinite(self.velocity_gain),
            "record_every must be an integer >= 1": isinstance(self.record_every, int)
            and self.record_every >= 1,
        }
        for message, ok in checks.items():
            if not ok:
                raise TaskError(
                    f"SimulationSettings.{message}, got {self}", hint="fix the settings"
                )
