"""The full maxon motor range: loaded once, windings deduplicated, compatibility, family groups."""

from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path

import pytest

from catalogues import loading
from catalogues.families import LINES, expand_families, in_group, is_configurable, line_of
from catalogues.fits import fit_motors, fittable_motors
from catalogues.loading import load_catalogue
from catalogues.records import Catalogue
from codesign.errors import CatalogueError


def _range_rows() -> list[dict[str, str]]:
    with loading.BUNDLED_RANGE_MOTORS.open(encoding="utf-8", newline="") as handle:
        return list(csv.DictReader(handle))


def test_every_range_row_is_loaded_once(catalogue: Catalogue) -> None:
    rows = _range_rows()
    assert len(rows) == 640
    loaded = {m.part_number: m for m in catalogue.motors}
    assert {row["part_number"] for row in rows} <= loaded.keys()
    ec_flat = [row for row in rows if row["family"].endswith(" flat")]
    assert len(ec_flat) == 26
    assert all(not loaded[row["part_number"]].winding for row in ec_flat)  # the EC flat file's
    # every other range row is a new part carrying its winding key
    assert sum(1 for m in catalogue.motors if m.winding) == 640 - 26


def test_range_values_are_converted_from_the_file(catalogue: Catalogue) -> None:
    motor = catalogue.motor("606793")  # EC-i 52, row 3 of maxon_motors.csv
    assert motor.family == "EC-i 52"
    assert motor.mass == pytest.approx(1.100, rel=1e-12)
    assert motor.torque_constant == pytest.approx(0.068, rel=1e-12)
    assert motor.terminal_resistance == pytest.approx(0.119, rel=1e-12)
    assert motor.stall_torque == pytest.approx(13.8, rel=1e-12)
    assert motor.rotor_inertia == pytest.approx(264e-7, rel=1e-12)


def test_configurable_rows_carry_product_codes(catalogue: Catalogue) -> None:
    configurable = [m for m in catalogue.motors if is_configurable(m.family)]
    assert len(configurable) == 544
    assert not any(m.part_number.isdigit() for m in configurable)
    assert all(catalogue.gearheads_for(m.part_number) == () for m in configurable[:40])


def test_windings_are_counted_once_in_the_fits(catalogue: Catalogue) -> None:
    rows = _range_rows()
    keys = {
        (r["family"], r["nominal_voltage_V"], r["torque_constant_mNm_per_A"],
         r["terminal_resistance_ohm"])
        for r in rows
    }  # fmt: skip
    assert len(keys) == 350
    dcx_rows = [r for r in rows if r["family"].startswith("DCX")]
    dcx_keys = {k for k in keys if k[0].startswith("DCX")}
    fitted = fittable_motors(catalogue, ["DCX"])
    assert len(dcx_rows) == 250 and len(fitted) == len(dcx_keys) == 136
    fits = fit_motors(catalogue, ["DCX"])
    assert fits.motor_constant.count == 136


def test_a_repeated_ec_flat_row_must_agree(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    changed = tmp_path / "maxon_motors.csv"
    text = loading.BUNDLED_RANGE_MOTORS.read_text(encoding="utf-8")
    changed.write_text(text.replace("597974,", "597974,", 1).replace(",980,257,", ",981,257,", 1))
    monkeypatch.setattr(loading, "BUNDLED_RANGE_MOTORS", changed)
    with pytest.raises(CatalogueError, match=r"row 2, column 'mass_g': '981' differs from '980'"):
        load_catalogue()


def test_compatibility_file(catalogue: Catalogue) -> None:
    assert len(catalogue.compatible_pairs) == 6409
    with_gearheads = {
        m.part_number
        for m in catalogue.motors
        if m.part_number and catalogue.gearheads_for(m.part_number)
    }
    assert {m for m, _ in catalogue.compatible_pairs} <= with_gearheads
    assert len({m for m, _ in catalogue.compatible_pairs}) == 85
    # the file reproduces the gearhead file's EC flat column
    for motor in catalogue.filter_motors(["EC flat"], bare_only=False):
        if motor.part_number:
            column = {g.part_number for g in catalogue.gearheads if motor.part_number in
                      g.compatible_motors}  # fmt: skip
            pairs = {g for m, g in catalogue.compatible_pairs if m == motor.part_number}
            assert not pairs or pairs == column
    ec_i = catalogue.gearheads_for("606793")
    assert ec_i and {g.family for g in ec_i} == {"GP 52 C"}


def test_a_compatibility_row_naming_an_unknown_part_is_refused(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    broken = tmp_path / "pairs.csv"
    shutil.copy(loading.BUNDLED_COMPATIBILITY, broken)
    with broken.open("a", encoding="utf-8") as handle:
        handle.write("606793,999999,test\n")
    monkeypatch.setattr(loading, "BUNDLED_COMPATIBILITY", broken)
    with pytest.raises(CatalogueError, match=r"row 6411, column 'gearhead_part_number': no part"):
        load_catalogue()


def test_default_families_are_the_ec_flat_file(catalogue: Catalogue) -> None:
    assert catalogue.default_families is not None
    assert all(line_of(f) is LINES[0] for f in catalogue.default_families)
    assert len(catalogue.filter_motors(bare_only=False)) == 46


@pytest.mark.parametrize(
    ("group", "rows"),
    [
        ("EC flat", 46), ("EC", 5), ("EC-4pole", 9), ("EC-i", 16), ("EC-max", 14),
        ("ECX SPEED", 268), ("RE", 6), ("A-max", 20), ("DC-max", 26), ("DCX", 250),
        ("brushless", 46 + 5 + 9 + 16 + 14 + 268), ("brushed", 302), ("all", 660),
        ("brushless GP", 90), ("brushed GP", 26),
    ],
)  # fmt: skip
def test_groups_hold_the_rows_of_their_lines(catalogue: Catalogue, group: str, rows: int) -> None:
    assert len(catalogue.filter_motors([group], bare_only=False)) == rows


def test_group_names_and_family_names() -> None:
    families = ("EC 45 flat", "EC 40", "EC-i 40", "DCX 22 L", "RE 40", "Test flat")
    assert expand_families(["ec flat", "RE"], families) == ("EC 45 flat", "RE 40")
    assert expand_families(["brushless GP"], families) == ("EC 45 flat", "EC 40", "EC-i 40")
    assert expand_families(["all"], families) == families
    assert not in_group("Test flat", "EC flat") and line_of("Test flat") is None
    with pytest.raises(CatalogueError, match="unknown motor family 'EC-j'"):
        expand_families(["EC-j"], families)


def test_an_unknown_group_or_family_names_the_field(catalogue: Catalogue) -> None:
    with pytest.raises(CatalogueError, match=r"catalogue\.motor_families: unknown motor family"):
        catalogue.check_motor_choice(["EC-j"], None, families_field="catalogue.motor_families")
    catalogue.check_motor_choice(["EC-i", "EC 90 flat"], [24.0])


def test_friction_and_gearhead_mass_use_the_compatibility_file(catalogue: Catalogue) -> None:
    from catalogues.fits import nominal_gearhead_mass
    from catalogues.friction import fit_friction

    friction = fit_friction(catalogue, ["EC-i"], kind="conservative")
    assert friction.coulomb.count > 0 and math.isfinite(friction.coulomb.coefficient)
    efficiency = fit_friction(catalogue, ["EC-i"]).efficiency  # the default model
    assert efficiency is not None and efficiency.count > 0
    assert nominal_gearhead_mass(catalogue, ["EC-i"]) > 0.0
