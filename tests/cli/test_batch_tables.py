"""Batch tables on stdout: one precision per column, and the selection ranking within the
terminal width (stacked at 80 columns; one wide table where it fits)."""

from __future__ import annotations

import io
import re

import pytest
from rich.console import Console

from app.cli_render import OutputFormat, print_summary, stdout_console
from app.column_format import column_spec, format_columns

JOINTS = ("base_yaw", "shoulder_pitch", "elbow_pitch")


def _summary(joints: tuple[str, ...]) -> dict:
    """A batch summary shaped like `build_summary`'s, with the awkward values of a real run
    (a duration of exactly 0.5, a motor mass at its bound 1.0, residuals near 1e-16)."""
    selection = [
        {
            "rank": rank,
            "cost": 44.38 + 0.3 * rank,
            "energy_J": 8.785 - 0.1 * rank,
            "duration_s": 0.6009 + 0.01 * rank,
            "actuator_mass_kg": 2.5 + 0.035 * rank,
            "parts": [
                {"joint": joint, "motor": f"33928{k}", "gearhead": f"2031{rank:02d}"}
                for k, joint in enumerate(joints)
            ],
        }
        for rank in range(1, 13)
    ]
    return {
        "tasks": 3,
        "points": 12,
        "cases": {
            "baseline": {"energy_J": 17.954613826, "duration_s": 0.5, "cost": 22.9546138},
            "baseline_to": {"energy_J": 12.0645716, "duration_s": 0.67241818, "cost": 18.78893},
        },
        "design": [
            {"joint": joint, "motor_mass_kg": mass, "gear_ratio": ratio}
            for joint, mass, ratio in zip(
                joints, (0.1, 1.0, 0.1) * 2, (15.6, 9.84, 39.8) * 2, strict=False
            )
        ],
        "checks": {"max_dynamics_residual_Nm": 8.88e-16, "max_constraint_violation": 1.6e-12},
        "simulation": {"energy_rel_error_median": 0.06363, "energy_rel_error_max": 0.392},
        "selection": selection,
    }


def _printed(summary: dict, width: int) -> str:
    buffer = io.StringIO()
    console = Console(file=buffer, width=width, highlight=False, soft_wrap=True)
    print_summary(console, summary, OutputFormat.TABLE)
    return buffer.getvalue()


def _column(text: str, title: str, index: int) -> list[str]:
    """Cells of column `index` in the table under `title` (rows after the ━ rule)."""
    block = text.split(title, 1)[1].split("\n\n", 1)[0].splitlines()
    start = next(k for k, line in enumerate(block) if line.startswith("━")) + 1
    return [line.split("│")[index].strip() for line in block[start:] if "│" in line]


def test_a_column_of_numbers_has_one_precision() -> None:
    text = _printed(_summary(JOINTS), 200)
    durations = _column(text, "Table I", 2)
    assert durations == ["0.5000", "0.6724"]
    masses = _column(text, "Table II", 1)
    assert masses == ["0.100", "1.000", "0.100"]
    checks = _column(text, "Checks", 1)
    assert all(re.fullmatch(r"\d\.\d{3}e[-+]\d\d", cell) for cell in checks), checks


@pytest.mark.parametrize("joints", [JOINTS, JOINTS + tuple(f"wrist_{k}" for k in range(3))])
def test_selection_fits_80_columns_and_keeps_every_part(joints: tuple[str, ...]) -> None:
    text = _printed(_summary(joints), 80)
    too_wide = [line for line in text.splitlines() if len(line) > 80]
    assert not too_wide, too_wide[:2]
    assert "…" not in text, "nothing abbreviated away"
    for rank in range(1, 11):
        assert f"2031{rank:02d}" in text, f"rank {rank}'s gearhead is shown"
    assert "203111" not in text and "... and 2 more combinations" in text


def test_selection_is_one_table_where_it_fits() -> None:
    text = _printed(_summary(JOINTS), 200)
    assert "base_yaw motor/gearhead" in text and "Parts per joint" not in text


def test_piped_stdout_takes_the_width_from_columns(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("COLUMNS", "80")
    assert stdout_console().width == 80


def test_column_spec_rules() -> None:
    assert column_spec([1, 2, 3]) is None, "integers stay integers"
    assert column_spec([0.5, 0.6724]) == ".4f"
    assert column_spec([17.95, 6.948]) == ".2f"
    assert column_spec([8.9e-16, 0.39]) == ".3e"
    assert format_columns([[None, float("nan")], [1.5, 2.0]]) == [["-", "-"], ["1.500", "2.000"]]


def _with_margins(summary: dict) -> dict:
    """The winner's parts with the thermal figures and margins of a real run (19.17 next to
    54.54 % made the old 13-column table mix 1.917e+01 with 54.54)."""
    winner = summary["selection"][0]
    for k, part in enumerate(winner["parts"]):
        part["winding_temperature"] = {"peak_C": 61.2, "steady_C": 48.5, "max_C": 125.0}
        part["margins_pct"] = {
            "gearhead peak torque": 19.17 + k,
            "motor speed": 54.54,
            "motor voltage": 0.0004,
            "winding temperature": 63.0,
        }
    summary["selection_checks"] = {"ambient_temperature_C": 25.0, "relax": []}
    return summary


def test_ranking_has_the_difference_to_rank_1() -> None:
    text = _printed(_summary(JOINTS), 200)
    assert _column(text, "Selection: ranked", 2)[:2] == ["0.000", "0.300"]


def test_winner_margins_fit_80_columns_in_fixed_notation() -> None:
    text = _printed(_with_margins(_summary(JOINTS)), 80)
    block = text.split("Winner: winding temperature at 25 °C ambient and margins", 1)[1]
    block = block.split("\n\n", 1)[0]
    assert max(len(line) for line in block.splitlines()) <= 80
    assert "e+" not in block and "e-" not in block, "no scientific notation"
    assert "48.5 / 61.2 / 125 °C" in block
    assert "│ 0 %  <- tightest" in block, "the voltage margin 0.0004 %: tightest, not -0.0 %"
    assert "+19.2 %" in block and "+54.5 %" in block
    assert "-0" not in block


def _with_ratings(summary: dict) -> dict:
    """Rank 2 re-optimised its shoulder pair and rank 3 its shoulder and elbow pairs under their
    ratings (the fields `sessions.runs.rated_rows.rated_extras` writes)."""
    for entry in summary["selection"]:
        rank = entry["rank"]
        reasons = {
            2: ["shoulder_pitch: peak gearhead torque 23.1 N·m exceeds GP 52 C 223085's 22.5 N·m"],
            3: ["shoulder_pitch: peak gearhead torque 23.4 N·m", "elbow_pitch: motor speed"],
        }.get(rank, [])
        entry["reoptimised_under_ratings"] = reasons
        entry["ratings_energy_change_J"] = {2: 0.31042, 3: -0.0000213}.get(rank, -0.27)
        entry["ratings_duration_change_s"] = {2: 0.0401, 3: 0.000049}.get(rank, 0.0216)
    return summary


@pytest.mark.parametrize("width", [80, 200])
def test_ranking_says_which_pairs_were_reoptimised_under_their_ratings(width: int) -> None:
    text = _printed(_with_ratings(_summary(JOINTS)), width)
    assert max(len(line) for line in text.splitlines()) <= width
    ranking = text.split("Selection: ranked", 1)[1].split("\n\n", 1)[0]
    if width == 200:  # one table: a column of the ranking
        header = [cell.strip() for cell in ranking.splitlines()[1].split("┃")]
        column = _column(text, "Selection: ranked", header.index("re-optimised"))
        assert column[:3] == ["-", "shoulder_pitch", "shoulder_pitch, elbow_pitch"]
    else:  # stacked: the parts table marks the re-optimised pairs
        parts = text.split("Parts per joint", 1)[1].split("\n\n", 1)[0]
        assert "* re-optimised under its ratings" in parts.splitlines()[0]
        assert _column(text, "Parts per joint", 2)[:3] == [
            "339281/203101", "339281/203102*", "339281/203103*",
        ]  # fmt: skip
        assert _column(text, "Parts per joint", 3)[2] == "339282/203103*"
    rated = text.split("Re-optimised under their ratings", 1)[1].split("\n\n", 1)[0]
    rows = [
        [cell.strip() for cell in line.split("│")] for line in rated.splitlines() if "│" in line
    ]
    assert rows == [
        ["2", "shoulder_pitch", "+0.310", "+0.040"],
        ["3", "shoulder_pitch, elbow_pitch", "0.000", "0.000"],
    ], "only the re-optimised ranks, fixed notation, never -0.000"
    assert "energy change [J]" in rated and "duration change [s]" in rated


def test_csv_keeps_the_reoptimisation_in_full_precision() -> None:
    buffer = io.StringIO()
    console = Console(file=buffer, width=80)
    print_summary(console, _with_ratings(_summary(JOINTS)), OutputFormat.CSV)
    assert "2,shoulder_pitch,0.31042,0.0401" in buffer.getvalue()
