"""Run-report rows of the selection's re-optimisation under ratings and its estimate-first
search (`codesign.selection.rated`, `codesign.selection.search`)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from codesign.selection.candidates import Candidate, SelectionResult
from sessions.engine_names import session_text


def rated_extras(candidate: Candidate) -> dict[str, Any]:
    """Whether a candidate's parts were re-optimised under their ratings and what it cost:
    `reoptimised_under_ratings` (each limit its parts exceed on the co-design's motion, empty
    when none), `ratings_energy_change_J` and `ratings_duration_change_s` (the re-optimised
    motion against the co-design's motion on the same parts, task means;
    `Candidate.cost_of_ratings`)."""
    energy, duration = candidate.cost_of_ratings
    return {
        "reoptimised_under_ratings": list(candidate.reoptimised_under_ratings),
        "ratings_energy_change_J": float(energy),
        "ratings_duration_change_s": float(duration),
    }


def search_row(selection: SelectionResult, joint_names: Sequence[str]) -> dict[str, Any]:
    """The pairs re-optimised under their ratings (with their joint) and the search's counts:
    designs estimated, designs solved, and why the search stopped."""
    return {
        "reoptimised_under_ratings": [
            f"{joint_names[pair.joint]}: {pair.describe()}"
            for pair in selection.reoptimised_under_ratings
        ],
        "estimated": selection.estimated,
        "solved": selection.solved,
        "search_stop": session_text(selection.search_stop),
    }
