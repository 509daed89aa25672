"""Property-based tests (hypothesis) of the three readers a user's files go through: the session
TOML parser, the catalogue CSV reader and the URDF checker. Whatever the input (random text,
random bytes, a valid file with one value, cell or attribute replaced by anything, a file cut
short), each gives a result or a one-line `CodesignError`: never another exception, a hang
(each example has a deadline) or unbounded memory (the readers refuse big files first).

Examples per test are bounded (`EXAMPLES`) so the suite stays fast; the numbers found and run
are in the helper's note of issue 26.
"""

from __future__ import annotations

import os
import tempfile
import tomllib
from collections.abc import Callable
from pathlib import Path
from typing import Any

import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from catalogues.errors import CodesignError
from catalogues.loading import (
    BUNDLED_GEARHEADS,
    BUNDLED_MOTORS,
    file_kind,
    load_gearheads,
    load_motors,
)
from codesign.model.bundled import resolve_robot_source
from codesign.model.urdf_check import check_urdf
from sessions import session_from_text
from sessions.toml_io import DEFAULTS_DIR

EXAMPLES = int(os.environ.get("CODESIGN_FUZZ_EXAMPLES", "150"))
"""Per test; `CODESIGN_FUZZ_EXAMPLES=5000` for a longer hunt by hand."""
BOUNDED = settings(
    max_examples=EXAMPLES,
    deadline=3000,  # ms per example: generous for a loaded machine, far below a hang
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large],
    database=None,  # nothing written beside the checkout
)
QUICK_TEXT = (DEFAULTS_DIR / "quick.toml").read_text(encoding="utf-8")
QUICK = tomllib.loads(QUICK_TEXT)
ARM3 = resolve_robot_source("arm3").read_text(encoding="utf-8")
MOTOR_LINES = BUNDLED_MOTORS.read_text(encoding="utf-8").splitlines()[:6]
GEARHEAD_LINES = BUNDLED_GEARHEADS.read_text(encoding="utf-8").splitlines()[:6]

# Scalars a hostile or careless user might write, TOML-representable.
SCALARS = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(min_value=-(2**63), max_value=2**63 - 1),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=40),
)
VALUES = st.recursive(
    SCALARS.filter(lambda value: value is not None),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=3)
    ),
    max_leaves=8,
)
CELLS = st.one_of(
    st.text(max_size=20),
    st.sampled_from(
        ["", "nan", "inf", "-inf", "-1", "0", "1e309", "1e9", " 3 ", "1,5", '"', "\x00"]
    ),
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
)


def _refused_or_read(read: Callable[[], Any]) -> None:
    """`read()` returns, or raises a CodesignError whose message is one line."""
    try:
        read()
    except CodesignError as error:
        assert error.message.strip(), "an empty message"
        assert "\n" not in error.message, error.message


def _in_file(name: str, data: bytes, read: Callable[[Path], Any]) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / name
        path.write_bytes(data)
        _refused_or_read(lambda: read(path))


def _paths(table: dict[str, Any], prefix: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """Every key path of a TOML document, tables included."""
    out = []
    for key, value in table.items():
        out.append((*prefix, key))
        if isinstance(value, dict):
            out += _paths(value, (*prefix, key))
    return out


QUICK_PATHS = _paths(QUICK)


# --- the session TOML parser ---------------------------------------------------------------


@BOUNDED
@given(st.text(max_size=400))
def test_any_text_is_a_session_or_one_line_error(text: str) -> None:
    _refused_or_read(lambda: session_from_text(text, "s.toml", base_dir=DEFAULTS_DIR))


@BOUNDED
@given(st.sampled_from(QUICK_PATHS), VALUES)
def test_a_valid_session_with_any_one_value_replaced(path: tuple[str, ...], value: Any) -> None:
    document = tomllib.loads(QUICK_TEXT)
    table = document
    for key in path[:-1]:
        table = table[key]
    table[path[-1]] = value
    text = tomli_w.dumps(document)
    _refused_or_read(lambda: session_from_text(text, "s.toml", base_dir=DEFAULTS_DIR))


@BOUNDED
@given(st.integers(min_value=0, max_value=len(QUICK_TEXT)), st.text(max_size=30))
def test_a_valid_session_cut_short_or_spliced(cut: int, insert: str) -> None:
    text = QUICK_TEXT[:cut] + insert + QUICK_TEXT[cut:] if insert else QUICK_TEXT[:cut]
    _refused_or_read(lambda: session_from_text(text, "s.toml", base_dir=DEFAULTS_DIR))


# --- the catalogue CSV reader -----------------------------------------------------------------


def _mutated_csv(lines: list[str], row: int, column: int, cell: str) -> str:
    cells = lines[row].split(",")
    cells[column % len(cells)] = cell
    return "\n".join([*lines[:row], ",".join(cells), *lines[row + 1 :]]) + "\n"


@BOUNDED
@given(st.integers(1, len(MOTOR_LINES) - 1), st.integers(0, 60), CELLS)
def test_a_motor_file_with_any_one_cell_replaced(row: int, column: int, cell: str) -> None:
    text = _mutated_csv(MOTOR_LINES, row, column, cell)
    _in_file("motors.csv", text.encode("utf-8", "surrogatepass"), load_motors)


@BOUNDED
@given(st.integers(1, len(GEARHEAD_LINES) - 1), st.integers(0, 60), CELLS)
def test_a_gearhead_file_with_any_one_cell_replaced(row: int, column: int, cell: str) -> None:
    text = _mutated_csv(GEARHEAD_LINES, row, column, cell)
    _in_file("gearheads.csv", text.encode("utf-8", "surrogatepass"), load_gearheads)


@BOUNDED
@given(st.binary(max_size=600), st.booleans())
def test_any_bytes_are_a_catalogue_or_one_line_error(data: bytes, with_header: bool) -> None:
    if with_header:
        data = (MOTOR_LINES[0] + "\n").encode() + data
    _in_file("extra.csv", data, load_motors)
    _in_file("extra.csv", data, file_kind)


# --- the URDF checker ------------------------------------------------------------------------


@BOUNDED
@given(st.integers(0, ARM3.count('="') - 1), st.text(max_size=20))
def test_a_urdf_with_any_one_attribute_replaced(which: int, value: str) -> None:
    parts = ARM3.split('="')
    _, _, tail = parts[which + 1].partition('"')
    escaped = value.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
    parts[which + 1] = f'{escaped}"{tail}'
    text = '="'.join(parts)
    _in_file("robot.urdf", text.encode("utf-8", "surrogatepass"), check_urdf)


@BOUNDED
@given(st.integers(0, len(ARM3)), st.text(max_size=30))
def test_a_urdf_cut_short_or_spliced(cut: int, insert: str) -> None:
    text = ARM3[:cut] + insert + ARM3[cut:] if insert else ARM3[:cut]
    _in_file("robot.urdf", text.encode("utf-8", "surrogatepass"), check_urdf)


@BOUNDED
@given(st.binary(max_size=600))
def test_any_bytes_are_a_urdf_or_one_line_error(data: bytes) -> None:
    _in_file("robot.urdf", data, check_urdf)
