"""Loading and validating catalogue CSV files: the bundled maxon data and user files."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from catalogues import loading
from catalogues.loading import load_catalogue, load_gearheads, load_motors
from catalogues.records import Catalogue
from codesign.errors import CatalogueError

DATA = Path(__file__).resolve().parents[1] / "data" / "catalogues"
RPM = 2.0 * math.pi / 60.0


def test_bundled_files_load_every_row(catalogue: Catalogue) -> None:
    # 46 EC flat rows, and the full range's 640 less the 26 EC flat rows it repeats
    assert len(catalogue.motors) == 46 + 640 - 26
    default = catalogue.filter_motors(bare_only=False)
    assert len(default) == 46 and all(not motor.winding for motor in default)
    assert len(catalogue.gearheads) == 887
    assert sum(1 for motor in default if motor.part_number) == 38


def test_motor_500267_is_converted_to_si(catalogue: Catalogue) -> None:
    motor = catalogue.motor("500267")
    assert motor.family == "EC 90 flat"
    assert motor.voltage == 48.0
    assert motor.mass == pytest.approx(0.980, rel=1e-12)
    assert motor.rotor_inertia == pytest.approx(5060e-7, rel=1e-12)  # 5060 g cm^2
    assert motor.torque_constant == pytest.approx(0.231, rel=1e-12)
    assert motor.terminal_resistance == pytest.approx(0.844, rel=1e-12)
    assert motor.motor_constant == pytest.approx(0.231 / math.sqrt(0.844), rel=1e-12)
    assert motor.nominal_torque == pytest.approx(0.964, rel=1e-12)
    assert motor.stall_torque == pytest.approx(13.1, rel=1e-12)
    assert motor.nominal_power == 260.0
    assert motor.no_load_current == pytest.approx(0.278, rel=1e-12)
    assert motor.no_load_speed == pytest.approx(1960 * RPM, rel=1e-12)
    assert motor.max_speed == pytest.approx(5000 * RPM, rel=1e-12)
    assert not motor.integrated_electronics
    assert motor.selectable
    assert "motor_0095.html" in motor.source


def test_gearhead_223084_uses_the_exact_ratio(catalogue: Catalogue) -> None:
    gearhead = catalogue.gearhead("223084")
    assert gearhead.family == "GP 52 C"
    assert gearhead.ratio == 91 / 6  # from the fraction, not the rounded 15.1667
    assert gearhead.ratio_nominal == 15.0
    assert gearhead.stages == 2
    assert gearhead.mass == pytest.approx(0.620, rel=1e-12)
    assert gearhead.inertia == pytest.approx(16.8e-7, rel=1e-12)
    assert gearhead.continuous_torque == 15.0
    assert gearhead.intermittent_torque == 22.5
    assert gearhead.max_efficiency == pytest.approx(0.83, rel=1e-12)
    assert gearhead.max_input_speed_continuous == pytest.approx(6000 * RPM, rel=1e-12)
    assert gearhead.compatible_motors == ("614949", "625855", "625858", "642221")


def test_rows_without_part_number_are_kept_but_not_selectable(catalogue: Catalogue) -> None:
    unnumbered = [motor for motor in catalogue.motors if not motor.part_number]
    assert len(unnumbered) == 8
    assert not any(motor.selectable for motor in unnumbered)
    assert all(math.isnan(motor.mass) for motor in unnumbered)
    with pytest.raises(CatalogueError):
        catalogue.motor("")


def test_missing_values_are_nan_and_block_selection(catalogue: Catalogue) -> None:
    motor = catalogue.motor("323772")  # mass not in its source
    assert math.isnan(motor.mass)
    assert motor.missing_fields == ("mass",)
    assert not motor.selectable
    assert catalogue.gearhead("438992").stages is None  # GP 22 AR page omits the stage count


def test_withheld_motor_constant_is_nan(catalogue: Catalogue) -> None:
    motor = catalogue.motor("339276")  # K_t inconsistent with K_n; the data withholds K_m
    assert math.isfinite(motor.torque_constant)
    assert math.isnan(motor.motor_constant)


def test_filters(catalogue: Catalogue) -> None:
    ec90 = catalogue.filter_motors(families=["ec 90 flat"])
    assert ec90 and {motor.family for motor in ec90} == {"EC 90 flat"}
    assert {m.part_number for m in catalogue.filter_motors(voltages=[48])} >= {"500267", "402687"}
    with_electronics = catalogue.filter_motors(bare_only=False)
    integrated = {m.part_number for m in with_electronics if m.integrated_electronics}
    assert integrated == {"350909", "370416", "370418", "370427"}
    assert not integrated & {m.part_number for m in catalogue.filter_motors()}
    selectable = catalogue.filter_motors(selectable_only=True)
    assert len(selectable) == 24 and all(motor.selectable for motor in selectable)


def test_compatibility(catalogue: Catalogue) -> None:
    gp52 = catalogue.gearheads_for("614949")
    assert len(gp52) == 30 and {g.family for g in gp52} == {"GP 52 C"}
    assert catalogue.gearheads_for("500267") == ()  # maxon lists no gearhead for EC 90 flat
    paired = catalogue.gearheads_in_families(["GP 52 C"])
    assert {"223081", "223084"} <= {g.part_number for g in paired}
    with pytest.raises(CatalogueError, match="no motor with part number 'nope'"):
        catalogue.gearheads_for("nope")
    with pytest.raises(CatalogueError, match="no gearhead"):
        catalogue.gearhead("nope")


def test_tiny_file_loads() -> None:
    motors = load_motors(DATA / "motors_tiny.csv")
    assert [m.part_number for m in motors] == ["500267", "614949"]
    assert motors[0].motor_constant == pytest.approx(0.231 / math.sqrt(0.844), rel=1e-12)
    assert math.isnan(motors[0].max_speed)  # optional column absent
    assert load_gearheads() == load_catalogue().gearheads


@pytest.mark.parametrize(
    ("filename", "expected"),
    [
        ("motors_wrong_field_count.csv", ["row 3", "14 fields where the header has 15"]),
        ("motors_missing_column.csv", ["row 1", "mass_g"]),
        ("motors_non_numeric.csv", ["row 3", "'torque_constant_mNm_per_A'", "not a number"]),
        ("motors_negative_mass.csv", ["row 2", "'mass_g'", "negative"]),
    ],
)
def test_broken_motor_files_name_file_row_and_column(filename: str, expected: list[str]) -> None:
    with pytest.raises(CatalogueError) as caught:
        load_motors(DATA / filename)
    assert filename in caught.value.message
    for text in expected:
        assert text in caught.value.message
    assert caught.value.hint


def test_ratio_below_one_is_rejected() -> None:
    with pytest.raises(CatalogueError) as caught:
        load_gearheads(DATA / "gearheads_ratio_below_one.csv")
    message = caught.value.message
    assert "gearheads_ratio_below_one.csv" in message and "row 2" in message
    assert "'ratio_absolute'" in message and "< 1" in message


def test_missing_file() -> None:
    with pytest.raises(CatalogueError, match="not found"):
        load_motors(DATA / "no_such_file.csv")


def test_binary_and_non_csv_files(tmp_path: Path) -> None:
    binary = tmp_path / "motors.csv"
    binary.write_bytes(b"\xff\xfe\x00\x81\x9f binary")
    with pytest.raises(CatalogueError, match="not a UTF-8 text CSV"):
        load_motors(binary)
    urdf = tmp_path / "robot.urdf"
    urdf.write_text('<?xml version="1.0"?>\n<robot name="arm">\n</robot>\n', encoding="utf-8")
    with pytest.raises(CatalogueError, match="lacks required column"):
        load_motors(urdf)
    empty = tmp_path / "empty.csv"
    empty.write_text("", encoding="utf-8")
    with pytest.raises(CatalogueError, match="empty file"):
        load_gearheads(empty)


def test_inconsistent_fraction_is_rejected(tmp_path: Path) -> None:
    text = (DATA / "user_gearheads.csv").read_text(encoding="utf-8").replace(",10/1,", ",91/6,")
    path = tmp_path / "gearheads.csv"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(CatalogueError, match=r"row 2, column 'ratio_absolute': 10 disagrees"):
        load_gearheads(path)


def test_user_files_merge_with_bundled() -> None:
    catalogue = load_catalogue(
        motor_files=[DATA / "user_motors.csv"], gearhead_files=[DATA / "user_gearheads.csv"]
    )
    assert len(catalogue.motors) == 661 and len(catalogue.gearheads) == 888
    assert "Test flat" in (catalogue.default_families or ())
    motor = catalogue.motor("TEST-M1")
    assert motor.source == "user_motors.csv, row 2"  # default when the file has no source
    assert [g.part_number for g in catalogue.gearheads_for("TEST-M1")] == ["TEST-G1"]
    gearhead = catalogue.gearhead("TEST-G1")
    assert gearhead.ratio == 10.0 and math.isnan(gearhead.max_input_speed_intermittent)


def test_duplicate_part_number_names_both_files() -> None:
    with pytest.raises(CatalogueError) as caught:
        load_catalogue(motor_files=[DATA / "user_motors_duplicate.csv"])
    message = caught.value.message
    assert "500267" in message
    assert str(loading.BUNDLED_MOTORS) in message and "user_motors_duplicate.csv row 3" in message


def test_user_catalogue_alone() -> None:
    catalogue = load_catalogue(
        motor_files=[DATA / "user_motors.csv"],
        gearhead_files=[DATA / "user_gearheads.csv"],
        include_bundled=False,
    )
    assert [m.part_number for m in catalogue.motors] == ["TEST-M1"]
    assert catalogue.motor_families == ("Test flat",)
    assert catalogue.gearhead_families == ("Test GP",)
