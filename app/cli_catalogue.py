"""`codesign-tui catalogue ...`: inspect the component catalogue and the regressions on it."""

from __future__ import annotations

import dataclasses
from enum import StrEnum
from typing import Annotated, Any

import typer

from app.cli_render import (
    OutputFormat,
    csv_text,
    json_text,
    print_records,
    print_table,
    stdout_console,
)
from app.exit_codes import handled_errors
from catalogues.fits import FIT_TABLE_HEADER, fit_motors, fit_table_rows
from catalogues.friction import PAPER_PAIRINGS
from catalogues.friction_table import FRICTION_TABLE_HEADER, friction_table_rows
from catalogues.gearhead_mass import fit_gearhead_mass
from catalogues.loading import load_catalogue
from catalogues.records import Catalogue

catalogue_app = typer.Typer(name="catalogue", add_completion=False, rich_markup_mode=None)


@catalogue_app.callback(invoke_without_command=True)
def catalogue(context: typer.Context) -> None:
    """Inspect the motor and gearhead catalogue and the actuation-model fits on it."""
    if context.invoked_subcommand is None:
        stdout_console().out(context.get_help())


class PartKind(StrEnum):
    """Which catalogue table to list."""

    MOTORS = "motors"
    GEARHEADS = "gearheads"


FamilyOption = Annotated[
    list[str] | None,
    typer.Option(
        "--family",
        metavar="FAMILY",
        help="Keep only this family (repeatable), e.g. 'EC 45 flat'.",
        show_default=False,
    ),
]
FormatOption = Annotated[
    OutputFormat, typer.Option("--format", help="Output format on stdout.", case_sensitive=False)
]

MOTOR_COLUMNS = (
    ("part_number", "part"),
    ("family", "family"),
    ("variant", "variant"),
    ("voltage", "voltage [V]"),
    ("mass", "mass [kg]"),
    ("nominal_torque", "nominal torque [N m]"),
    ("stall_torque", "stall torque [N m]"),
    ("nominal_power", "power [W]"),
    ("motor_constant", "K_m [N m/sqrt(W)]"),
    ("rotor_inertia", "inertia [kg m^2]"),
    ("integrated_electronics", "electronics"),
)
GEARHEAD_COLUMNS = (
    ("part_number", "part"),
    ("family", "family"),
    ("ratio", "ratio"),
    ("stages", "stages"),
    ("mass", "mass [kg]"),
    ("continuous_torque", "continuous [N m]"),
    ("intermittent_torque", "intermittent [N m]"),
    ("max_efficiency", "efficiency"),
    ("max_input_speed_continuous", "max input speed [rad/s]"),
    ("compatible_motors", "compatible motors"),
)


@catalogue_app.command("fit")
def fit(
    *,
    family: FamilyOption = None,
    voltage: Annotated[
        list[float] | None,
        typer.Option(
            "--voltage", metavar="VOLTS", help="Keep only this nominal voltage in V (repeatable)."
        ),
    ] = None,
    output: FormatOption = OutputFormat.TABLE,
) -> None:
    """Print the five linear fits of motor parameters on motor mass (coefficients, R^2, range),
    then the friction regressions of each friction model (catalogue.friction_model)."""
    with handled_errors():
        catalogue = load_catalogue()
        catalogue.check_motor_choice(
            family or None, voltage or None, families_field="--family", voltages_field="--voltage"
        )
        fits = fit_motors(catalogue, family or None, voltage or None)
        friction_rows = friction_table_rows(catalogue, family or None, voltage or None)
        gearhead = fit_gearhead_mass(
            catalogue, family or None, voltage or None, extra_pairings=PAPER_PAIRINGS
        )
    console = stdout_console()
    if output is OutputFormat.TABLE:
        title = f"Motor parameter fits on mass (bare motors, mass range {_range(fits.mass_range)})"
        print_table(console, FIT_TABLE_HEADER, fit_table_rows(fits), title=title)
        title = "Friction fits per friction model (m: motor mass kg, n: ratio; R^2 in log space)"
        print_table(console, FRICTION_TABLE_HEADER, friction_rows, title=title)
        law = (
            f"{gearhead.coefficient:.4g} m^{gearhead.mass_exponent:.3g} "
            f"n^{gearhead.ratio_exponent:.3g}"
        )
        row = ("gearhead_mass", law, f"{gearhead.r_squared:.3f}", str(gearhead.count), "kg")
        title = "Gearhead mass fit (catalogue.gearhead_mass_model = 'fitted'; R^2 in log space)"
        print_table(console, ("quantity", "law", "R^2", "count", "unit"), (row,), title=title)
        return
    records = [dataclasses.asdict(item) for item in fits.fits]
    if output is OutputFormat.JSON:
        console.out(json_text(records), end="")
    else:
        keys = list(records[0])
        console.out(csv_text(keys, ([r[k] for k in keys] for r in records)), end="")


@catalogue_app.command("list")
def list_parts(
    kind: Annotated[
        PartKind, typer.Argument(help="Which parts to list.", metavar="KIND", case_sensitive=False)
    ],
    *,
    family: FamilyOption = None,
    output: FormatOption = OutputFormat.TABLE,
) -> None:
    """List the catalogue's motors or gearheads (SI units)."""
    with handled_errors():
        catalogue = load_catalogue()
    records = _part_records(catalogue, kind, family or None)
    columns = MOTOR_COLUMNS if kind is PartKind.MOTORS else GEARHEAD_COLUMNS
    if output is not OutputFormat.TABLE:
        columns = tuple((key, key) for key in records[0]) if records else columns
    title = f"{len(records)} {kind.value}"
    print_records(stdout_console(), records, columns, output, title=title)


def _part_records(
    catalogue: Catalogue, kind: PartKind, families: list[str] | None
) -> list[dict[str, Any]]:
    """Every field of the listed records, as dicts."""
    if kind is PartKind.MOTORS:
        parts: tuple[Any, ...] = catalogue.filter_motors(families, bare_only=False)
    elif families:
        parts = catalogue.gearheads_in_families(families)
    else:
        parts = catalogue.gearheads
    return [dataclasses.asdict(part) for part in parts]


def _range(masses: tuple[float, float]) -> str:
    return f"{masses[0]:.3g}-{masses[1]:.3g} kg"
