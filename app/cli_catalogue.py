"""`codesign-tui catalogue ...`: inspect the component catalogue and the regressions on it."""

from __future__ import annotations

import dataclasses
import math
from enum import StrEnum
from typing import Annotated, Any

import typer

from app.cli_render import OutputFormat, csv_text, json_text, print_records, stdout_console
from app.cli_tables import print_table
from app.exit_codes import handled_errors
from catalogues.errors import CatalogueError
from catalogues.families import group_names
from catalogues.family_summary import FamilySummary, family_summaries, group_summaries
from catalogues.fits import FIT_TABLE_HEADER, MotorFits, fit_motors, fit_table_rows, fittable_motors
from catalogues.friction import PAPER_PAIRINGS
from catalogues.friction_table import FRICTION_TABLE_HEADER, friction_table_rows
from catalogues.gearhead_mass import fit_gearhead_mass
from catalogues.gearhead_torque import fit_gearhead_torque
from catalogues.loading import load_catalogue
from catalogues.power_law import PowerLaw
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
        help="Keep only this family or family group (repeatable), e.g. 'EC 45 flat', 'EC-i', "
        "'brushless GP'; `catalogue families` lists them.",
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
    each: Annotated[
        bool,
        typer.Option(
            "--each",
            help="One fit per --family given (without --family: per line and group) instead "
            "of one fit on all of them.",
        ),
    ] = False,
    output: FormatOption = OutputFormat.TABLE,
) -> None:
    """Print the five linear fits of motor parameters on motor mass (coefficients, R^2, range),
    then the friction regressions of each friction model and the gearhead mass fit.

    Rows that repeat one winding count once; the title gives rows and windings fitted.
    """
    names: list[list[str] | None] = [family or None]
    if each:
        names = [[name] for name in (family or group_names())]
    with handled_errors():
        catalogue = load_catalogue()
        catalogue.check_motor_choice(
            family or None, voltage or None, families_field="--family", voltages_field="--voltage"
        )
        results = [_family_fit(catalogue, chosen, voltage or None) for chosen in names]
    console = stdout_console()
    if output is OutputFormat.TABLE:
        for label, rows, windings, fits in results:
            title = (
                f"Motor parameter fits on mass: {label} ({windings} windings of {rows} bare "
                f"motors with a mass; fitted mass range {_range(fits.mass_range)})"
            )
            print_table(console, FIT_TABLE_HEADER, fit_table_rows(fits), title=title)
        if not each:
            _print_drivetrain_fits(console, catalogue, family or None, voltage or None)
        return
    records = [
        {"family": label, **dataclasses.asdict(item)} if each else dataclasses.asdict(item)
        for label, _, _, fits in results
        for item in fits.fits
    ]
    if output is OutputFormat.JSON:
        console.out(json_text(records), end="")
    else:
        keys = list(records[0])
        console.out(csv_text(keys, ([r[k] for k in keys] for r in records)), end="")


def _print_drivetrain_fits(
    console: Any, catalogue: Catalogue, families: list[str] | None, voltages: list[float] | None
) -> None:
    """The friction fits of every friction model and the gearhead mass and strength fits."""
    try:
        friction_rows = friction_table_rows(catalogue, families, voltages)
        gearhead = fit_gearhead_mass(catalogue, families, voltages, extra_pairings=PAPER_PAIRINGS)
        strength = fit_gearhead_torque(catalogue, families, voltages, extra_pairings=PAPER_PAIRINGS)
    except CatalogueError as error:
        console.print(f"friction and gearhead fits: {error.message}")
        return
    title = "Friction fits per friction model (m: motor mass kg, n: ratio; R^2 in log space)"
    print_table(console, FRICTION_TABLE_HEADER, friction_rows, title=title)
    title = (
        "Gearhead fits (catalogue.gearhead_mass_model = 'fitted', "
        "catalogue.gearhead_torque_model = 'fitted'; R^2 in log space)"
    )
    rows = [_law_row(law) for law in (gearhead, strength)]
    print_table(console, ("quantity", "law", "R^2", "count", "unit"), rows, title=title)


def _law_row(law: PowerLaw) -> tuple[str, str, str, str, str]:
    """One power law as a row of the gearhead fit table."""
    text = f"{law.coefficient:.4g} m^{law.mass_exponent:.3g} n^{law.ratio_exponent:.3g}"
    return (law.name, text, f"{law.r_squared:.3f}", str(law.count), law.unit)


def _family_fit(
    catalogue: Catalogue, families: list[str] | None, voltages: list[float] | None
) -> tuple[str, int, int, MotorFits]:
    """(label, bare rows with a mass, distinct windings among them, fits) of a family choice."""
    label = ", ".join(families) if families else "default families (the EC flat file)"
    rows = sum(1 for m in catalogue.filter_motors(families, voltages) if math.isfinite(m.mass))
    windings = len(fittable_motors(catalogue, families, voltages))
    return label, rows, windings, fit_motors(catalogue, families, voltages)


@catalogue_app.command("families")
def families(*, output: FormatOption = OutputFormat.TABLE) -> None:
    """List the motor families and family groups with rows, windings and GP-compatible motors."""
    with handled_errors():
        catalogue = load_catalogue()
    console = stdout_console()
    family_rows, group_rows = family_summaries(catalogue), group_summaries(catalogue)
    if output is OutputFormat.JSON:
        records = {
            "families": [dataclasses.asdict(item) for item in family_rows],
            "groups": [dataclasses.asdict(item) for item in group_rows],
        }
        console.out(json_text(records), end="")
        return
    if output is OutputFormat.CSV:
        keys = ["table", *(f.name for f in dataclasses.fields(FamilySummary))]
        rows = [
            [table, *dataclasses.astuple(item)]
            for table, items in (("family", family_rows), ("group", group_rows))
            for item in items
        ]
        console.out(csv_text(keys, rows), end="")
        return
    header = ("name", "line", "kind", "families", "rows", "windings", "with GP", "mass [kg]")
    for title, items in (
        (f"{len(family_rows)} motor families (rows repeating one winding count once)", family_rows),
        ("Family groups (give one wherever a family is asked for)", group_rows),
    ):
        print_table(console, (*header, "default"), [_summary_cells(i) for i in items], title=title)
    console.out(
        "default: used when a session names no family. 'with GP': motors with a compatible GP "
        "gearhead;\nDCX, DC-max and ECX SPEED pair only with maxon's GPX gearheads, which the "
        "catalogue lacks,\nso they can be fitted on but not selected."
    )


def _summary_cells(item: FamilySummary) -> tuple[str, ...]:
    masses = f"{item.mass_min:.3g}-{item.mass_max:.3g}" if math.isfinite(item.mass_min) else ""
    return (
        item.name,
        item.line,
        item.kind,
        str(item.families),
        str(item.rows),
        str(item.windings),
        str(item.with_gearhead),
        masses,
        "yes" if item.default else "",
    )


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
