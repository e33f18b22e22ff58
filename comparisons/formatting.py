"""Numbers and tables as text, the same in every report, check and matrix."""

from __future__ import annotations

import math
from typing import Any, Iterable, Sequence

import numpy as np


def fmt(x: Any, digits: int = 3) -> str:
    """A number for a report table: 3 significant digits, exponent outside [1e-3, 1e5).

    >>> fmt(0.000123), fmt(12.345), fmt(2.0), fmt(None)
    ('1.23e-04', '12.3', '2', 'n/a')
    """
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    x = float(x)
    if not math.isfinite(x):
        return str(x)
    if x == 0:
        return "0"
    if abs(x) >= 1e5 or abs(x) < 1e-3:
        return f"{x:.{digits - 1}e}"
    if float(x).is_integer() and abs(x) < 1e5:
        return str(int(x))
    return f"{x:.{digits}g}"


def num(x: Any, digits: int = 4) -> str:
    """A number in a drift table: `digits` significant digits in ``g`` format; text as it is.

    >>> num(0.000123456), num("1.2.3"), num(None)
    ('0.0001235', '1.2.3', 'n/a')
    """
    if x is None:
        return "n/a"
    if isinstance(x, str):
        return x
    x = float(x)
    if x == 0:
        return "0"
    return f"{x:.{digits}g}"


def md_table(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A Markdown table (``|`` in a cell escaped, a newline folded to a space).

    >>> print(md_table(["a", "b"], [[1, "x|y"]]))
    | a | b |
    |---|---|
    | 1 | x\\|y |
    """
    def cell(s: Any) -> str:
        return str(s).replace("|", "\\|").replace("\n", " ")

    lines = ["| " + " | ".join(cell(h) for h in header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(cell(c) for c in row) + " |" for row in rows]
    return "\n".join(lines)
