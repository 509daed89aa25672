"""How the CLI prints the batch's ranked catalogue combinations: the ranking in the widest
layout that fits the console, and the winner's winding temperature and margins per joint.
Beside `app.cli_rated` (the ranking's re-optimised designs); read from the summary's
`selection` rows (`sessions.runs.batch_outputs`)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from rich.console import Console
from rich.table import Table

from app.cli_rated import RATED_MARK, REOPTIMISED_HEADER, marker, recorded, reoptimised_joints
from app.cli_tables import Block, fits, text_table
from app.column_format import format_columns
from codesign.numbers import fixed, signed_percent

SELECTION_ROWS_SHOWN = 10
"""Ranked combinations shown in the terminal table (all of them go to ranking.csv)."""


SELECTION_TITLE = "Selection: ranked catalogue combinations"


def print_selection(console: Console, selection: Sequence[Mapping[str, Any]]) -> None:
    """The ranked combinations, in the widest layout that fits the console: one row per rank
    with every joint's parts; else the metrics, then the parts per rank with a column per
    joint; else the parts one row per rank and joint (ranking.csv always has everything)."""
    shown = selection[:SELECTION_ROWS_SHOWN]
    _, header, rows = selection_block(selection)
    wide = text_table(header, format_columns(rows), title=SELECTION_TITLE)
    if fits(console, wide):
        console.print(wide)
        return
    metrics = _metrics_table(console, header, rows)
    console.print(metrics)
    joints = [part["joint"] for part in shown[0]["parts"]] if shown else []
    marked = any(entry.get("reoptimised_under_ratings") for entry in shown)
    note = f"; {RATED_MARK} re-optimised under its ratings" if marked else ""
    by_joint = text_table(
        ["rank", *joints],
        [
            [str(entry["rank"]), *(_parts(part) + marker(entry, part) for part in entry["parts"])]
            for entry in shown
        ],
        title=f"Parts per joint (motor/gearhead part numbers{note})",
    )
    console.print()
    if fits(console, by_joint):
        console.print(by_joint)
        return
    long_rows = [  # the rank on its first joint's row only, so the ranks stand out
        [
            str(entry["rank"]) if index == 0 else "",
            part["joint"],
            part["motor"],
            part["gearhead"] + marker(entry, part),
        ]
        for entry in shown
        for index, part in enumerate(entry["parts"])
    ]
    console.print(
        text_table(
            ["rank", "joint", "motor", "gearhead"], long_rows, title=f"Parts (part numbers{note})"
        )
    )


def _metrics_table(console: Console, header: list[str], rows: list[list[Any]]) -> Table:
    """The ranking without the parts: with the re-optimised joints when they fit (else the
    table of re-optimised designs below names them)."""
    count = 7 if REOPTIMISED_HEADER in header else 6
    table = text_table(
        header[:count], format_columns([r[:count] for r in rows]), title=SELECTION_TITLE
    )
    if count == 6 or fits(console, table):
        return table
    return text_table(header[:6], format_columns([r[:6] for r in rows]), title=SELECTION_TITLE)


def _parts(part: Mapping[str, Any]) -> str:
    return f"{part['motor']}/{part['gearhead']}"


def _margin_rows(winner: Mapping[str, Any]) -> list[list[Any]]:
    """One row per joint and check (a long table that fits 80 columns): the winding
    temperature, then each margin as text in fixed notation, the tightest marked."""
    rows: list[list[Any]] = []
    for part in winner["parts"]:
        joint, motor = part["joint"], part["motor"]
        heat = part.get("winding_temperature") or {}
        if heat:
            figures = [heat.get("steady_C"), heat.get("peak_C"), heat.get("max_C")]
            text = " / ".join("-" if v is None else fixed(float(v)) for v in figures)
            rows.append([joint, motor, "winding steady / peak / max", f"{text} °C"])
            joint = motor = ""
        margins = {k: v for k, v in part.get("margins_pct", {}).items() if v is not None}
        tightest = min(margins, key=lambda k: margins[k]) if margins else None
        for name, pct in margins.items():
            mark = "  <- tightest" if name == tightest else ""
            rows.append([joint, motor, name, signed_percent(float(pct) / 100.0, 1) + mark])
            joint = motor = ""
    return rows


def winner_margin_blocks(summary: Mapping[str, Any]) -> list[Block]:
    """The winner's thermal figures and margins per joint, and what to relax without one."""
    blocks: list[Block] = []
    checks = summary.get("selection_checks", {})
    ambient = checks.get("ambient_temperature_C")
    selection = summary["selection"]
    if selection:
        at = f" at {ambient:g} °C ambient" if ambient is not None else ""
        header = ["joint", "motor", "check", "margin"]
        blocks.append(
            (f"Winner: winding temperature{at} and margins", header, _margin_rows(selection[0]))
        )
    relax = checks.get("relax", [])
    if relax:
        blocks.append(("Selection: what to relax", ["joint with no catalogue pair left"], [
            [line] for line in relax
        ]))  # fmt: skip
    return blocks


def selection_block(selection: Sequence[Mapping[str, Any]]) -> Block:
    """The ranked catalogue combinations (the first `SELECTION_ROWS_SHOWN`)."""
    joints = [part["joint"] for part in selection[0]["parts"]] if selection else []
    header = ["rank", "total cost", "Δ rank 1", "energy [J]", "duration [s]", "mass [kg]"]
    rated = recorded(selection)
    header += [REOPTIMISED_HEADER] if rated else []
    header += [f"{joint} motor/gearhead" for joint in joints]
    best = selection[0]["cost"] if selection else math.nan
    rows = [
        [
            entry["rank"],
            entry["cost"],
            entry["cost"] - best,
            entry["energy_J"],
            entry["duration_s"],
            entry["actuator_mass_kg"],
            *([reoptimised_joints(entry)] if rated else []),
            *(_parts(part) for part in entry["parts"]),
        ]
        for entry in selection[:SELECTION_ROWS_SHOWN]
    ]
    return (SELECTION_TITLE, header, rows)
