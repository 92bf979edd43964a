"""Numbers as fluidnav writes them: 12 significant digits, no floating-point noise.

Every number in a file or a machine-readable output (``trajectory.csv``, ``obstacles.csv``,
``metrics.json``, ``--json``) goes through :func:`clean_float`, so the files hold ``1.5``
where arithmetic left ``1.5000000000000002``, and ``0.3`` for ``0.1 + 0.2``. Rounding to 12
significant digits moves no value by more than half a unit in its 12th digit (5e-12 of
itself); a number read back and written again is written the same.

Examples
--------
>>> clean_float(0.1 + 0.2), clean_float(-0.0), number_text(1.5000000000000002)
(0.3, 0.0, '1.5')
>>> number_texts([14.999999999999998, 1e-05, float("inf")])
['15.0', '1e-05', 'inf']
>>> number_rows([[0.5, 2.0], ["a", "b"], [0.1 + 0.2, -0.0]])
['0.5,a,0.3', '2.0,b,0.0']
"""

from __future__ import annotations

import typing
from collections.abc import Iterable, Sequence

import numpy as np

__all__ = ["SIGNIFICANT_DIGITS", "clean_float", "number_rows", "number_text", "number_texts"]

SIGNIFICANT_DIGITS = 12
"""Significant digits of every number fluidnav writes: few enough that the noise of
floating-point arithmetic goes, enough that no value moves by more than 5e-12 of itself."""


def clean_float(x: float) -> float:
    """``x`` rounded to :data:`SIGNIFICANT_DIGITS` significant digits.

    The float nearest to the 12-digit decimal, so that its ``repr`` is that decimal's shortest
    form; ``-0.0`` becomes ``0.0``; infinities and NaN stay as they are.
    """
    return float(f"{x:.12g}") + 0.0


def number_text(x: float) -> str:
    """``x`` as fluidnav writes it in a file: ``repr`` of :func:`clean_float` (``1.5``,
    ``100.0``, ``1e-05``, ``inf``)."""
    return repr(clean_float(x))


def number_texts(values: Iterable[float] | np.ndarray) -> list[str]:
    """:func:`number_text` of every value of a column (faster than it, value by value).

    Examples
    --------
    >>> number_texts([0.1 + 0.2, -0.0, 100.0, 1e-05, 1.5e13, float("nan"), -2.50000000000001])
    ['0.3', '0.0', '100.0', '1e-05', '15000000000000.0', 'nan', '-2.5']
    """
    # A positional ``f"{v:.12g}"`` with a point is already number_text's: the shortest decimal
    # that reads back as the float nearest to a decimal of at most 12 significant digits is
    # that decimal (two such decimals lie at least 1e-12 of themselves apart, two neighbouring
    # floats 2.2e-16), and repr writes positionally every exponent .12g does. The rest (whole
    # numbers, exponents, -0, inf, NaN) take number_text's round trip.
    texts = [f"{v:.12g}" for v in np.asarray(values, np.float64).tolist()]
    return [t if "." in t and "e" not in t else repr(float(t) + 0.0) for t in texts]


def _plain(a: np.ndarray) -> np.ndarray:
    """Where ``f"{v:.12g}"`` surely has a point and no exponent, so that it is
    :func:`number_text`'s already (the rest may not: whole numbers once rounded, exponents,
    -0, inf and NaN).

    The rest is a superset: the text has an exponent only below 1e-4 or from 1e12 - 0.5 up,
    and no point only where ``v`` lies within half a unit of its 12th digit (at most 5e-12
    of ``|v|``) of a whole number; ``v - rint(v)`` is exact.
    """
    with np.errstate(invalid="ignore"):
        m = np.abs(a)
        return (np.isfinite(a) & (m >= 1e-4) & (m < 1e11)
                & (np.abs(a - np.rint(a)) > 1e-10 * np.maximum(m, 1.0)))


def number_rows(columns: Sequence[Sequence[float] | np.ndarray | list[str]]) -> list[str]:
    """The rows of a table as fluidnav writes them: cells joined by commas, each number as
    :func:`number_text` writes it and each string as it is.

    ``columns`` are columns of equal length, of numbers or of strings (a list whose first
    item is a ``str``). The same text as joining :func:`number_texts` of each column row by
    row, in about half the time: each row is formatted in one operation, and only the few
    cells whose ``.12g`` text is not already their number text (whole numbers, exponents,
    non-finite) are rewritten, row by row.
    """
    if not columns:
        return []
    n = len(columns[0])
    formats: list[str] = []
    args: list[list[str] | list[float]] = []
    bad_rows: list[np.ndarray] = []  # the cells the format does not write right: rows,
    bad_cols: list[np.ndarray] = []  # and columns
    for col in columns:
        if isinstance(col, list) and col and isinstance(col[0], str):
            formats.append("%s")
            args.append(col)
            continue
        a = np.asarray(col, dtype=np.float64).reshape(-1)
        if a.shape[0] != n:
            raise ValueError(f"number_rows: columns of {n} and {a.shape[0]} rows")
        if n and a[0] == a.min() == a.max():  # one value (-0.0 and 0.0 are both "0.0")
            formats.append("%s")
            args.append([number_text(float(a[0]))] * n)
            continue
        bad = np.flatnonzero(~_plain(a))
        if bad.size > n // 20:  # a column of whole numbers: cell by cell
            formats.append("%s")
            args.append(number_texts(a))
            continue
        bad_rows.append(bad)
        bad_cols.append(np.full(bad.size, len(formats)))
        formats.append("%.12g")
        args.append(a.tolist())
    fmt = ",".join(formats)
    rows = [fmt % cells for cells in zip(*args, strict=True)]
    if bad_rows:  # those rows again, with those cells as number_text writes them
        where, which = np.concatenate(bad_rows), np.concatenate(bad_cols)
        order = np.argsort(where, kind="stable")
        where, which = where[order].tolist(), which[order].tolist()
        k = 0
        while k < len(where):
            j, row_formats = where[k], list(formats)
            cells = [c[j] for c in args]
            while k < len(where) and where[k] == j:
                row_formats[which[k]] = "%s"
                cells[which[k]] = number_text(typing.cast(float, cells[which[k]]))
                k += 1
            rows[j] = ",".join(row_formats) % tuple(cells)
    return rows
