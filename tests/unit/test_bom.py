"""Bill of materials: golden CSV, spreadsheet-injection escaping, atomic writes."""

from __future__ import annotations

import csv
import dataclasses
import io
from pathlib import Path

import pytest
from syrupy.assertion import SnapshotAssertion
from syrupy.extensions.single_file import SingleFileSnapshotExtension, WriteMode
from syrupy.location import PyTestLocation

from catalogues.records import Catalogue
from codesign.errors import CodesignError
from codesign.model.actuation import discrete_actuator
from codesign.selection.bom import BOM_COLUMNS, bom_csv, spreadsheet_safe, write_bom
from codesign.selection.ranking import Candidate, JointParts

GOLDEN_DIR = Path(__file__).resolve().parent.parent / "golden"
JOINTS = ("base_yaw", "shoulder_pitch", "elbow_pitch")


class CsvSnapshotExtension(SingleFileSnapshotExtension):
    """One golden `.csv` file per test, kept in tests/golden/."""

    _write_mode = WriteMode.TEXT
    _file_extension = "csv"  # syrupy 4 reads this name
    file_extension = "csv"  # syrupy 5 reads this one

    @classmethod
    def dirname(cls, *, test_location: PyTestLocation) -> str:
        return str(GOLDEN_DIR)


@pytest.fixture
def csv_snapshot(snapshot: SnapshotAssertion) -> SnapshotAssertion:
    return snapshot.use_extension(CsvSnapshotExtension)


def _candidate(catalogue: Catalogue, rank: int | None, pairs: list[tuple[str, str]]) -> Candidate:
    parts = tuple(
        JointParts(j, catalogue.motor(m), catalogue.gearhead(g)) for j, (m, g) in enumerate(pairs)
    )
    actuators = tuple(discrete_actuator(p.motor, p.gearhead) for p in parts)
    return Candidate(rank=rank, parts=parts, actuators=actuators)


# The paper's Table III; its elbow motor 651616 is not in the catalogue, and maxon lists GP 32 C
# 166937 only with the EC 32 flat 267121 (bare) and 370418 (integrated electronics).
TABLE_III = [("500267", "223081"), ("500267", "223084"), ("267121", "166937")]
RUNNER_UP = [("500267", "223081"), ("500267", "223085"), ("267121", "166937")]


def test_bom_golden(catalogue: Catalogue, csv_snapshot: SnapshotAssertion) -> None:
    """Table III as rank 1 and a runner-up: one row per joint, then a totals row each."""
    candidates = [_candidate(catalogue, 1, TABLE_III), _candidate(catalogue, 2, RUNNER_UP)]
    text = bom_csv(candidates, joint_names=JOINTS)
    assert text == csv_snapshot


def test_bom_rows_and_totals(catalogue: Catalogue) -> None:
    candidate = _candidate(catalogue, 1, TABLE_III)
    rows = list(csv.DictReader(io.StringIO(bom_csv([candidate], joint_names=JOINTS))))
    assert tuple(rows[0]) == BOM_COLUMNS
    assert [r["joint"] for r in rows] == [*JOINTS, "total"]
    assert [r["motor_part_number"] for r in rows[:3]] == ["500267", "500267", "267121"]
    assert float(rows[1]["gear_ratio"]) == pytest.approx(91 / 6, rel=1e-6)
    total = rows[3]
    assert float(total["motor_mass_kg"]) + float(total["gearhead_mass_kg"]) == pytest.approx(
        candidate.total_mass, abs=1e-9
    )
    assert total["quantity"] == "3"


def test_bom_without_joint_names_or_rank(catalogue: Catalogue) -> None:
    candidate = _candidate(catalogue, None, TABLE_III)
    rows = list(csv.DictReader(io.StringIO(bom_csv([candidate]))))
    assert [r["joint"] for r in rows] == ["joint 1", "joint 2", "joint 3", "total"]
    assert {r["rank"] for r in rows} == {""}


@pytest.mark.parametrize(
    ("cell", "safe"),
    [
        ('=HYPERLINK("http://x")', '\'=HYPERLINK("http://x")'),
        ("+cmd", "'+cmd"),
        ("-cmd|' /C calc'!A0", "'-cmd|' /C calc'!A0"),
        ("@SUM(A1)", "'@SUM(A1)"),
        ("\t=1", "'\t=1"),
        ("\r=1", "'\r=1"),
        ("+1", "'+1"),
        ("-1.5", "-1.5"),
        ("-42", "-42"),
        ("-2e-3", "-2e-3"),
        ("-", "'-"),
        ("EC 90 flat", "EC 90 flat"),
        ("a=b", "a=b"),
        ("", ""),
    ],
)
def test_spreadsheet_safe(cell: str, safe: str) -> None:
    assert spreadsheet_safe(cell) == safe


def test_bom_escapes_text_cells(catalogue: Catalogue) -> None:
    candidate = _candidate(catalogue, 1, TABLE_III)
    motor = dataclasses.replace(candidate.parts[0].motor, name="=1+1", source="@evil")
    parts = (dataclasses.replace(candidate.parts[0], motor=motor), *candidate.parts[1:])
    hostile = dataclasses.replace(candidate, parts=parts)
    row = next(csv.DictReader(io.StringIO(bom_csv([hostile], joint_names=["-x", "b", "c"]))))
    assert (row["motor_name"], row["motor_source"], row["joint"]) == ("'=1+1", "'@evil", "'-x")


def test_write_bom_is_atomic(catalogue: Catalogue, tmp_path: Path) -> None:
    candidates = [_candidate(catalogue, 1, TABLE_III)]
    path = tmp_path / "bom.csv"
    path.write_text("old")
    assert write_bom(candidates, path, joint_names=JOINTS) == path
    assert path.read_text(encoding="utf-8") == bom_csv(candidates, joint_names=JOINTS)
    assert [p.name for p in tmp_path.iterdir()] == ["bom.csv"]


def test_write_bom_reports_the_path(catalogue: Catalogue, tmp_path: Path) -> None:
    path = tmp_path / "missing" / "bom.csv"
    with pytest.raises(CodesignError, match="missing"):
        write_bom([_candidate(catalogue, 1, TABLE_III)], path)


def test_bom_rows_carry_the_predicted_winding_temperature(catalogue: Catalogue) -> None:
    from codesign.selection.loads import JointLoads
    from codesign.selection.margins import pair_margins

    candidate = _candidate(catalogue, 1, TABLE_III)
    loads = JointLoads.from_arrays(0, "j", [[1.0, -1.0]], [[0.0, 0.0]], ["t"], [[1.0, 1.0]])
    margins = tuple(
        pair_margins(dataclasses.replace(loads, joint=p.joint), p.motor, p.gearhead)
        for p in candidate.parts
    )
    rows = list(
        csv.DictReader(io.StringIO(bom_csv([dataclasses.replace(candidate, margins=margins)])))
    )
    for row, joint_margins in zip(rows[:3], margins, strict=True):
        temperature = joint_margins.temperature
        assert temperature is not None
        assert float(row["max_winding_temperature_C"]) == 125.0
        assert float(row["peak_winding_temperature_C"]) == pytest.approx(temperature.peak)
        assert float(row["steady_winding_temperature_C"]) == pytest.approx(temperature.steady)
        assert float(row["thermal_margin_pct"]) == pytest.approx(100 * temperature.margin)
    assert rows[3]["peak_winding_temperature_C"] == ""  # the totals row
