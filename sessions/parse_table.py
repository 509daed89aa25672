"""Reading one TOML table of a session file: typed getters that name the key on every error.

`Table` records which keys were asked for, so `check_unknown` can refuse the rest with a
close-match hint; a getter returns `ABSENT` for a key the file leaves out, so that the caller's
dataclass defaults apply (`sessions.parse._given`).
"""

from __future__ import annotations

import difflib
import math
import unicodedata
from collections.abc import Mapping
from typing import Any

from sessions.errors import SessionError

REQUIRED: Any = object()
ABSENT: Any = object()
"""Returned by a getter for a key the file leaves out; `_given` drops it."""


def _describe(value: Any) -> str:
    """Name a TOML value's type for an error message."""
    kinds = {bool: "a boolean", int: "an integer", float: "a number", str: "a string"}
    for kind, label in kinds.items():
        if type(value) is kind:
            return f"{label} ({value!r})"
    if isinstance(value, list):
        return "a list"
    return "a table" if isinstance(value, Mapping) else type(value).__name__


def _one_line(text: str) -> str:
    r"""`text` with control characters and line separators escaped (`\n`, `\x1b`), so that a
    key or a path from the file cannot break the error's one line."""
    return "".join(
        repr(char)[1:-1] if unicodedata.category(char) in {"Cc", "Zl", "Zp"} else char
        for char in text
    )


class Table:
    """One TOML table being read: typed getters that record which keys are known."""

    def __init__(self, data: Mapping[str, Any], key: str, source: str) -> None:
        self.data, self.key, self.source = data, key, source
        self.known: list[str] = []

    def dotted(self, name: str) -> str:
        return f"{self.key}.{name}" if self.key else name

    def fail(self, name: str, message: str, hint: str = "") -> SessionError:
        where = _one_line(f"{self.source}: {self.dotted(name)}")  # a key may hold a newline
        return SessionError(f"{where}: {message}", hint=_one_line(hint))

    def expect(self, name: str, expected: str, value: Any) -> SessionError:
        return self.fail(name, f"expected {expected}, got {_describe(value)}")

    def raw(self, name: str, default: Any) -> Any:
        self.known.append(name)
        if name in self.data:
            return self.data[name]
        if default is REQUIRED:
            raise self.fail(name, "missing", hint=f"add '{name} = ...' to the session")
        return default

    def text(self, name: str, default: Any = ABSENT, *, choices: tuple[str, ...] = ()) -> Any:
        value = self.raw(name, default)
        if name not in self.data:
            return value
        if not isinstance(value, str):
            raise self.expect(name, "a string", value)
        if choices and value not in choices:
            raise self.fail(name, f"expected one of {', '.join(choices)}, got {value!r}")
        return value

    def integer(
        self, name: str, default: Any = ABSENT, *, low: int = 0, high: int | None = None
    ) -> Any:
        value = self.raw(name, default)
        if name not in self.data:
            return value
        if type(value) is not int or value < low or (high is not None and value > high):
            span = f">= {low}" if high is None else f"from {low} to {high}"
            raise self.expect(name, f"an integer {span}", value)
        return value

    def _float(self, name: str, value: Any, positive: bool, label: str = "") -> float:
        ok = type(value) in (int, float) and math.isfinite(value)
        if not ok or (positive and value <= 0) or (not positive and value < 0):
            sign = "> 0" if positive else ">= 0"
            raise self.expect(name, f"{label or 'a finite number'} {sign}", value)
        return float(value)

    def flag(self, name: str, default: Any = ABSENT) -> Any:
        value = self.raw(name, default)
        if name in self.data and type(value) is not bool:
            raise self.expect(name, "true or false", value)
        return value

    def number(self, name: str, default: Any = ABSENT, *, positive: bool = True) -> Any:
        value = self.raw(name, default)
        return self._float(name, value, positive) if name in self.data else value

    def numbers(
        self, name: str, default: Any, *, positive: bool, length: int = 0, empty: bool = False
    ) -> Any:
        value = self.raw(name, default)
        if name not in self.data:
            return value
        listed = isinstance(value, list)
        if not listed or (length and len(value) != length) or (not value and not empty):
            size = f"a list of {length} numbers" if length else "a list of numbers"
            raise self.expect(name, size if empty or length else f"a non-empty {size}", value)
        return tuple(
            self._float(name, v, positive, "a list of finite numbers, each") for v in value
        )

    def signed_numbers(self, name: str, default: Any, *, length: int = 0) -> Any:
        value = self.raw(name, default)
        if name not in self.data:
            return value
        good = isinstance(value, list) and bool(value) and (not length or len(value) == length)
        if not good or not all(type(v) in (int, float) and math.isfinite(v) for v in value):
            size = f"a list of {length} finite numbers" if length else "a list of finite numbers"
            raise self.expect(name, size, value)
        return tuple(float(v) for v in value)

    def texts(self, name: str, default: Any = ABSENT) -> Any:
        value = self.raw(name, default)
        if name not in self.data:
            return value
        if not isinstance(value, list) or not all(isinstance(v, str) for v in value):
            raise self.expect(name, "a list of strings", value)
        return tuple(value)

    def bounds(self, name: str, default: Any = ABSENT) -> Any:
        value = self.raw(name, default)
        if name not in self.data:
            return value
        low, high = self.numbers(name, REQUIRED, positive=True, length=2)
        if low >= high:
            raise self.fail(name, f"expected [min, max] with min < max, got {value!r}")
        return low, high

    def per_joint(self, name: str, default: Any = ABSENT) -> Any:
        value = self.raw(name, default)
        if isinstance(value, list):
            return self.numbers(name, REQUIRED, positive=True)  # type: ignore[no-any-return]
        return self.number(name, default)  # type: ignore[no-any-return]

    def table(self, name: str) -> Table | None:
        value = self.raw(name, None)
        if value is None:
            return None
        if not isinstance(value, Mapping):
            raise self.expect(name, "a table", value)
        return Table(value, self.dotted(name), self.source)

    def tables(self, name: str) -> list[Table]:
        value = self.raw(name, [])
        if not isinstance(value, list) or not all(isinstance(v, Mapping) for v in value):
            raise self.expect(name, f"an array of tables ([[{self.dotted(name)}]])", value)
        return [Table(v, f"{self.dotted(name)}[{i}]", self.source) for i, v in enumerate(value)]

    def close(self) -> None:
        """Raise on the first key no getter asked for."""
        for name in self.data:
            if name not in self.known:
                close = difflib.get_close_matches(name, self.known, n=1)
                hint = f"did you mean '{close[0]}'?" if close else ""
                where = f"[{self.key}]" if self.key else "the top level"
                hint = hint or f"keys allowed in {where}: {', '.join(dict.fromkeys(self.known))}"
                raise self.fail(name, "unknown key", hint=hint)
