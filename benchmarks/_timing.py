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


def run_cpu(args: list[str]) -> tuple[float, float]:
    """(wall, CPU) seconds of one run of the command ``args`` (CPU: user + system time of the
    process and its children, from the operating system's accounting)."""
    import resource
    import subprocess

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def command_times(args: list[str], repeat: int = 5) -> tuple[float, float]:
    """(median wall, least CPU) seconds of ``repeat`` runs of ``args`` after one warm-up (which
    fills the disk cache and numba's cache): on a shared machine the least CPU time is the
    steadier figure, the wall clock what a user waits."""
    run_cpu(args)
    runs = [run_cpu(args) for _ in range(repeat)]
    return float(np.median([w for w, _ in runs])), min(c for _, c in runs)


def target(label: str, value: float, limit: float, unit: str = "s") -> str:
    """One target line: the figure, the target and their ratio (< 1: met)."""
    scale = 1e3 if unit == "ms" else 1.0
    return (f"  target {label}: {value * scale:.3f} {unit} against < {limit * scale:g} {unit}: "
            f"{value / limit:.2f}x the target ({'met' if value < limit else 'NOT met'})")
