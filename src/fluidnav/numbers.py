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
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

__all__ = ["SIGNIFICANT_DIGITS", "clean_float", "number_text", "number_texts"]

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
