"""Hostile text in exports and session names: every exported line stays one line, a data line
never reads as a comment, a Markdown table keeps its columns; a session name is one line."""

from __future__ import annotations

import csv
import io

import pytest

from sessions import session_from_text
from sessions.errors import SessionError
from sessions.runs.exports import Table, one_line, table_csv, tables_markdown
from sessions.toml_io import DEFAULTS_DIR

HOSTILE = "arm\nname,x\r\n# fake: line\u2028| col |\x1b[31m é"
METADATA = (("run", "1"), ("session", HOSTILE), ("session file", "C:\\tmp\\s.toml"))
TABLE = Table(
    "tasks", "Tasks of | the co-design", ("task", "energy_J"), ((HOSTILE, "1.5"), ("#2", "2"))
)


def test_one_line_escapes_only_control_characters_and_line_separators() -> None:
    assert one_line(HOSTILE) == "arm\\nname,x\\r\\n# fake: line\\u2028| col |\\x1b[31m é"
    assert one_line("C:\\tmp\\s.toml") == "C:\\tmp\\s.toml"


def test_a_csv_export_keeps_the_metadata_on_its_lines_and_every_row_readable() -> None:
    text = table_csv(TABLE, METADATA)
    lines = text.splitlines()
    assert [line.split(":")[0] for line in lines[:3]] == ["# run", "# session", "# session file"]
    assert lines[3] == "task,energy_J", "the header comes right after the metadata"
    assert all(not line.startswith("#") for line in lines[3:]), "no data line reads as comment"
    rows = list(csv.reader(io.StringIO("\n".join(lines[3:]))))
    assert rows == [["task", "energy_J"], [one_line(HOSTILE), "1.5"], ["#2", "2"]]


def test_a_markdown_export_keeps_its_table_columns() -> None:
    lines = tables_markdown([TABLE], METADATA).splitlines()
    assert sum(1 for line in lines if line.startswith("- ")) == len(METADATA)
    row = next(line for line in lines if line.startswith("| arm"))
    assert row.replace("\\|", "").count("|") == 3, row  # two cells: | a | b |


@pytest.mark.parametrize(
    ("name", "problem"),
    [
        ('""', "name: must not be empty"),
        ('"   "', "name: must not be empty"),
        ('"two\\nlines"', "name: must be one line of text, got 'two\\nlines'"),
        ('"tab\\there"', "name: must be one line of text"),
        ('"sep\\u2028arator"', "name: must be one line of text"),
    ],
)
def test_a_session_name_must_be_one_non_empty_line(name: str, problem: str) -> None:
    text = (DEFAULTS_DIR / "quick.toml").read_text(encoding="utf-8")
    text = text.replace('name = "arm3-quick"', f"name = {name}")
    with pytest.raises(SessionError) as refused:
        session_from_text(text, "s.toml", base_dir=DEFAULTS_DIR)
    assert refused.value.message.startswith(f"s.toml: {problem}")


def test_an_unknown_key_holding_a_newline_is_named_on_one_line() -> None:
    """Found by tests/unit/test_fuzz_inputs.py (`[tasks]` with the key "\\n"): the message
    printed the raw newline, so it ran over two lines."""
    text = (DEFAULTS_DIR / "quick.toml").read_text(encoding="utf-8")
    text = text.replace("[tasks]\n", '[tasks]\n"bad\\nkey" = false\n')
    with pytest.raises(SessionError) as refused:
        session_from_text(text, "s.toml", base_dir=DEFAULTS_DIR)
    assert refused.value.message == "s.toml: tasks.bad\\nkey: unknown key"
