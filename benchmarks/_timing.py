"""Small timing helpers shared by the benchmark scripts."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np


def per_call(fn: Callable[[], object], *, number: int, repeat: int = 7) -> np.ndarray:
    """Seconds per call, one value per repeat (each the mean of ``number`` calls)."""
    fn()
    out = np.empty(repeat)
    for i in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        out[i] = (time.perf_counter() - t0) / number
    return out


def each_call(fn: Callable[[], object], *, calls: int) -> np.ndarray:
    """Seconds of every single call (for medians and percentiles)."""
    fn()
    out = np.empty(calls)
    for i in range(calls):
        t0 = time.perf_counter()
        fn()
        out[i] = time.perf_counter() - t0
    return out
