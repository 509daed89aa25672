"""Motor family groups: maxon's product lines, brushless and brushed, and the names a user types.

A *family* is the ``family`` cell of a motor row ("EC 45 flat", "EC-i 40", "DCX 22 L"). A *group*
is a named set of families, told by the family's name:

| group | families | technology |
|---|---|---|
| ``EC flat`` | ``EC 9.2 flat`` ... ``EC 90 flat`` | brushless, fixed part numbers |
| ``EC`` | cylindrical ``EC 10``, ``EC 32``, ``EC 40`` | brushless, fixed part numbers |
| ``EC-4pole`` | ``EC-4pole 22``, ``EC-4pole 30`` | brushless, fixed part numbers |
| ``EC-i`` | ``EC-i 30``, ``EC-i 40``, ``EC-i 52`` | brushless, fixed part numbers |
| ``EC-max`` | ``EC-max 16`` ... ``EC-max 40`` | brushless, fixed part numbers |
| ``ECX SPEED`` | ``ECX SPEED 6 M`` ... ``ECX SPEED 22 L`` | brushless, configurable |
| ``RE`` | ``RE 40``, ``RE 50``, ``RE 65`` | brushed, fixed part numbers |
| ``A-max`` | ``A-max 12`` ... ``A-max 32`` | brushed, fixed part numbers |
| ``DC-max`` | ``DC-max 16 S`` ... ``DC-max 26 S`` | brushed, configurable |
| ``DCX`` | ``DCX 6 M`` ... ``DCX 35 L`` | brushed, configurable |

and the wider groups ``brushless`` and ``brushed`` (every line of that technology),
``brushless GP`` and ``brushed GP`` (only the fixed-part-number lines, the ones maxon pairs with
the GP gearheads of the bundled file), and ``all``.

Configurable lines (``ECX SPEED``, ``DC-max``, ``DCX``) are sold as product codes that maxon
combines only with its configurable GPX gearheads, which the bundled GP file does not hold: their
motors can be fitted on but not selected (`CONFIGURABLE_LINES`).

A family whose name matches no line (a user's own file) is its own line, of unknown technology;
it belongs to ``all`` only.
"""

from __future__ import annotations

import functools
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from catalogues.errors import CatalogueError


@dataclass(frozen=True, slots=True)
class ProductLine:
    """One maxon motor line, recognised by the start of the family name."""

    name: str
    pattern: str
    """Regular expression matched at the start of the family name (case-insensitive)."""
    brushless: bool
    configurable: bool
    """Sold as configurable product codes, paired only with GPX gearheads."""
    description: str

    def matches(self, family: str) -> bool:
        return re.match(self.pattern, family.strip(), flags=re.IGNORECASE) is not None


LINES: tuple[ProductLine, ...] = (
    ProductLine("EC flat", r"EC [\d.]+ flat\b", True, False, "brushless flat (pancake) motors"),
    ProductLine("EC", r"EC \d+$", True, False, "brushless cylindrical EC motors"),
    ProductLine("EC-4pole", r"EC-4pole\b", True, False, "brushless 4-pole cylindrical motors"),
    ProductLine("EC-i", r"EC-i\b", True, False, "brushless internal-rotor high-torque motors"),
    ProductLine("EC-max", r"EC-max\b", True, False, "brushless economy cylindrical motors"),
    ProductLine("ECX SPEED", r"ECX SPEED\b", True, True, "brushless configurable high speed"),
    ProductLine("RE", r"RE \d", False, False, "brushed graphite-brush motors"),
    ProductLine("A-max", r"A-max\b", False, False, "brushed economy motors"),
    ProductLine("DC-max", r"DC-max\b", False, True, "brushed configurable motors"),
    ProductLine("DCX", r"DCX\b", False, True, "brushed configurable motors"),
)
"""The lines of the bundled catalogue, in the order listings show them."""

CONFIGURABLE_LINES = tuple(line.name for line in LINES if line.configurable)

WIDE_GROUPS: dict[str, str] = {
    "brushless": "every brushless line",
    "brushless GP": "brushless lines with fixed part numbers (maxon pairs them with GP gearheads)",
    "brushed": "every brushed line",
    "brushed GP": "brushed lines with fixed part numbers (maxon pairs them with GP gearheads)",
    "all": "every family in the catalogue",
}
"""Groups wider than one line, with what they hold."""

STUDY_GROUPS: tuple[str, ...] = ("EC flat", "EC", "EC-4pole", "EC-i", "EC-max", "RE", "A-max")
"""The groups `--study families` co-designs: the lines whose motors can be selected."""


@functools.cache
def line_of(family: str) -> ProductLine | None:
    """The product line a family belongs to; ``None`` for a family of no known line.

    Cached: a catalogue holds a few dozen family names but filters ask about every motor row.
    """
    return next((line for line in LINES if line.matches(family)), None)


def is_configurable(family: str) -> bool:
    """Whether the family is a configurable line (paired only with GPX gearheads)."""
    line = line_of(family)
    return line is not None and line.configurable


def group_names() -> tuple[str, ...]:
    """Every group name a user may give, lines first."""
    return (*(line.name for line in LINES), *WIDE_GROUPS)


def in_group(family: str, group: str) -> bool:
    """Whether `family` belongs to the group named `group` (a line or a wide group)."""
    key = group.casefold()
    line = line_of(family)
    if key == "all":
        return True
    if line is None:
        return False
    if key == line.name.casefold():
        return True
    wide = {"brushless": (True, None), "brushless gp": (True, False)}
    wide |= {"brushed": (False, None), "brushed gp": (False, False)}
    if key not in wide:
        return False
    brushless, configurable = wide[key]
    return line.brushless == brushless and configurable in (None, line.configurable)


def is_group(name: str) -> bool:
    return name.casefold() in _GROUP_KEYS


_GROUP_KEYS = frozenset(group.casefold() for group in group_names())


def expand_families(names: Iterable[str], families: Sequence[str]) -> tuple[str, ...]:
    """The family names meant by `names`, each a family or a group, among `families`.

    A name that is a family of the catalogue is that family (an exact family name wins over a
    group of the same spelling); a group name is every family of the catalogue in that group.
    Order follows `families`; a family named twice appears once.

    Args:
        names: What the user gave (case-insensitive).
        families: The catalogue's family names.

    Raises:
        CatalogueError: A name is neither a family nor a group (field names it at the caller),
            or a group has no family in this catalogue.
    """
    chosen: set[str] = set()
    known = {family.casefold(): family for family in families}
    for name in names:
        if name.casefold() in known:
            chosen.add(known[name.casefold()])
        elif is_group(name):
            members = [family for family in families if in_group(family, name)]
            if not members:
                raise CatalogueError(
                    f"motor family group {name!r} has no family in this catalogue",
                    hint="list the families with `codesign-tui catalogue families`",
                )
            chosen.update(members)
        else:
            raise CatalogueError(
                f"unknown motor family {name!r}",
                hint=f"give a family or a group ({', '.join(group_names())}); "
                "`codesign-tui catalogue families` lists them",
            )
    return tuple(family for family in families if family in chosen)
