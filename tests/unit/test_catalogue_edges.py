"""Catalogue edge cases: a user file's kind read from its header, unknown families and voltages."""

from __future__ import annotations

import dataclasses
import shutil
import time
from pathlib import Path

import pytest

from catalogues.file_kind import FileKind
from catalogues.loading import file_kind, load_catalogue
from catalogues.records import Catalogue
from codesign.errors import CatalogueError
from sessions import default_session, load_session
from sessions.runs.session_catalogue import session_catalogue
from sessions.toml_io import DEFAULTS_DIR

DATA = Path(__file__).resolve().parents[1] / "data" / "catalogues"
NO_RATIO = DATA / "user_gearheads_no_ratio.csv"
QUICK = DEFAULTS_DIR / "quick.toml"


def test_a_gearhead_file_without_the_optional_ratio_column_is_a_gearhead_file() -> None:
    decision = file_kind(NO_RATIO)
    assert decision.kind is FileKind.GEARHEAD
    assert "stages" in decision.reason
    catalogue = load_catalogue(extra_files=[NO_RATIO])
    assert catalogue.gearhead("TEST-G1").ratio == 10.0
    assert "TEST-G1" not in {motor.part_number for motor in catalogue.motors}


def test_the_bundled_and_user_motor_files_are_motor_files() -> None:
    for path in (DATA / "user_motors.csv", DATA / "motors_tiny.csv"):
        assert file_kind(path).kind is FileKind.MOTOR
    assert file_kind(DATA / "user_gearheads.csv").kind is FileKind.GEARHEAD


def test_a_session_extra_file_without_ratio_loads_as_gearheads(tmp_path: Path) -> None:
    shutil.copy(NO_RATIO, tmp_path / "my_gearheads.csv")
    session = tmp_path / "session.toml"
    text = QUICK.read_text(encoding="utf-8")
    session.write_text(text.replace("extra_files = []", 'extra_files = ["my_gearheads.csv"]'))
    catalogue, _ = session_catalogue(load_session(session))
    assert catalogue.gearhead("TEST-G1").family == "Test GP"


def test_a_broken_header_error_says_which_kind_the_file_was_taken_for(tmp_path: Path) -> None:
    broken = tmp_path / "my_gearheads.csv"
    broken.write_text(NO_RATIO.read_text(encoding="utf-8").replace("stages,", "stage_count,"))
    with pytest.raises(CatalogueError) as caught:
        load_catalogue(extra_files=[broken])
    message = caught.value.message
    assert message.startswith(f"{broken}: taken as a gearhead file (it has gearhead column(s) ")
    assert message.endswith("lacks required column(s) stages")


def test_a_file_listed_as_motors_says_so_when_its_header_is_wrong() -> None:
    with pytest.raises(CatalogueError) as caught:
        load_catalogue(motor_files=[NO_RATIO])
    assert "taken as a motor file (listed as one); row 1 (header) lacks" in caught.value.message


@pytest.mark.parametrize(
    ("header", "expected"),
    [
        ("part_number,family,mass_g,colour", "neither a motor nor a gearhead file"),
        ("part_number,family,stages,rotor_inertia_gcm2", "cannot tell whether it is a motor"),
    ],
)
def test_a_header_that_fits_neither_or_both_kinds_is_refused(
    tmp_path: Path, header: str, expected: str
) -> None:
    path = tmp_path / "parts.csv"
    path.write_text(header + "\nX1,Some family,100,1\n", encoding="utf-8")
    with pytest.raises(CatalogueError, match=expected) as caught:
        load_catalogue(extra_files=[path])
    assert str(path) in caught.value.message and "row 1 (header)" in caught.value.message


def test_an_unknown_family_names_the_field_and_the_families_there_are(
    catalogue: Catalogue,
) -> None:
    with pytest.raises(CatalogueError) as caught:
        catalogue.check_motor_choice(["EC 90 flat", "EC 99 flat"], None, families_field="F")
    assert caught.value.message == "F: unknown motor family 'EC 99 flat'"
    assert caught.value.hint.startswith("the catalogue has EC 90 flat, EC 60 flat, ")
    catalogue.check_motor_choice(["ec 90 FLAT"], [48], families_field="F")  # case-insensitive


def test_an_unknown_voltage_names_the_field_and_the_voltages_there_are(
    catalogue: Catalogue,
) -> None:
    with pytest.raises(CatalogueError) as caught:
        catalogue.check_motor_choice(["EC 45 flat"], [24, 99], voltages_field="V")
    assert (
        caught.value.message == "V: no motor of the chosen families has a nominal voltage of 99 V"
    )
    assert caught.value.hint == "the chosen families offer 12, 18, 24, 36, 48, 60 V"


def test_a_session_with_an_unknown_family_names_its_key_not_the_fit() -> None:
    spec = default_session("quick")
    bad = dataclasses.replace(spec.catalogue, motor_families=("EC 99 flat",))
    with pytest.raises(CatalogueError) as caught:
        session_catalogue(dataclasses.replace(spec, catalogue=bad))
    assert caught.value.message.endswith(
        "catalogue.motor_families: unknown motor family 'EC 99 flat'"
    )
    assert "EC 90 flat" in caught.value.hint
    assert "cannot fit" not in caught.value.message


def test_a_voltage_whose_motors_take_no_gearhead_names_the_session_keys() -> None:
    """30 V motors exist, but none lists a gearhead with a mass: the advice names the keys the
    session has (catalogue.voltages, catalogue.motor_families), not the fit's own options."""
    spec = load_session(QUICK)
    narrowed = dataclasses.replace(spec.catalogue, voltages=(30.0,))
    with pytest.raises(CatalogueError) as caught:
        session_catalogue(dataclasses.replace(spec, catalogue=narrowed))
    assert caught.value.message.startswith(f"{QUICK}: catalogue.voltages = [30.0]: ")
    assert "catalogue.voltages" in caught.value.hint
    assert "catalogue.motor_families" in caught.value.hint
    assert "stage filter" not in caught.value.hint and "gearhead families" not in caught.value.hint


@pytest.mark.parametrize("fraction", ["1e309", "1e999999999", "10/0", "2**64", "1" * 16])
def test_a_ratio_fraction_too_big_or_not_a_fraction_is_refused_at_once(
    tmp_path: Path, fraction: str
) -> None:
    """Found by tests/unit/test_fuzz_inputs.py: '1e309' raised OverflowError (a traceback);
    '1e999999999' would have built a billion-digit integer before failing."""
    source = (DATA / "user_gearheads.csv").read_text()
    path = tmp_path / "gearheads.csv"
    path.write_text(source.replace(",10/1,", f",{fraction},"), encoding="utf-8")
    started = time.perf_counter()
    with pytest.raises(CatalogueError) as refused:
        load_catalogue(extra_files=[path])
    assert time.perf_counter() - started < 2.0
    assert refused.value.message.startswith(f"{path}: row 2, column 'ratio_absolute_fraction': ")
