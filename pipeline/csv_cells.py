"""CSV cells a spreadsheet will not run: the one rule every CSV the project writes applies.

A cell whose text starts with ``=``, ``+``, ``-``, ``@``, a tab or a carriage return is a formula
to Excel, LibreOffice and Google Sheets (``=cmd|' /C calc'!A0`` in an object's name, say). Such a
string gets a single quote in front (``'=cmd|...``), the OWASP recommendation for CSV injection,
which a spreadsheet shows as text and a reader takes off again (:func:`unescape_cell`); a string
that already starts with a quote gets one more, so reading back gives every string exactly. Only
strings are touched: numbers, booleans and None stay what they are, and a string that is a plain
decimal number (``-1.5``, ``+3e-4``) is left alone too, so pandas still reads a number.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from typing import Any

FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")
"""First characters that make a spreadsheet read a cell as a formula (OWASP, CSV injection)."""
ESCAPE = "'"
"""What goes in front of such a cell: a spreadsheet shows the rest as text."""
_PLAIN_NUMBER = re.compile(r"[+-]?(\d+(\.\d*)?|\.\d+)([eE][+-]?\d+)?")


def safe_cell(value: Any) -> Any:
    """``value`` as a CSV cell a spreadsheet shows and never runs: a string starting with one of
    :data:`FORMULA_STARTS` (and not a plain number), or with :data:`ESCAPE` itself, gets
    :data:`ESCAPE` in front; anything else is returned as it is."""
    if not isinstance(value, str):
        return value
    if value.startswith(ESCAPE) or (value.startswith(FORMULA_STARTS) and not _PLAIN_NUMBER.fullmatch(value)):
        return ESCAPE + value
    return value


def safe_row(row: Iterable[Any]) -> list[Any]:
    """A ``csv.writer`` row with every cell through :func:`safe_cell`."""
    return [safe_cell(v) for v in row]


def safe_dict_row(row: Mapping[str, Any]) -> dict[str, Any]:
    """A ``csv.DictWriter`` row with every cell through :func:`safe_cell`."""
    return {k: safe_cell(v) for k, v in row.items()}


def unescape_cell(text: str) -> str:
    """A text cell read back from a CSV this project wrote, as it was before :func:`safe_cell`."""
    return text.removeprefix(ESCAPE)


__all__ = ["ESCAPE", "FORMULA_STARTS", "safe_cell", "safe_dict_row", "safe_row", "unescape_cell"]
