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


class KernelClock:
    """The thread's CPU time spent inside fluidnav's compiled kernels, dispatch included.

    While entered, every numba dispatcher that a loaded ``fluidnav`` module holds as a global
    is replaced by a wrapper that adds the thread's CPU time of each call to :attr:`total`;
    on exit the dispatchers are put back. What a planning cycle spends outside them is Python
    round the kernels: their sum is the least a cycle could cost with no Python at all. The
    wrapper's own cost within each call (two reads of the clock, about a microsecond, measured
    on entry as :attr:`overhead`) is taken off: :meth:`read`.
    """

    def __init__(self) -> None:
        self.total = 0.0
        self.calls = 0
        self.overhead = 0.0
        self._saved: list[tuple[object, str, object]] = []

    def read(self) -> float:
        """The kernels' time so far, the wrapper's own taken off (a stand-in for
        ``time.perf_counter``)."""
        return self.total - self.calls * self.overhead

    def _calibrate(self, wrap: Callable[[Callable[..., object]], Callable[..., object]]
                   ) -> float:
        """What one wrapped call adds to :attr:`total` beyond the call itself (s)."""
        from numba import njit

        probe = njit(lambda a: a[0])
        arg = np.zeros(1)
        timed = wrap(probe)
        clock = time.thread_time
        probe(arg)  # compiled here, not in the loops
        bare = counted = float("inf")
        for _ in range(5):
            t0 = clock()
            for _ in range(2000):
                probe(arg)
            bare = min(bare, (clock() - t0) / 2000)
            before = self.total
            for _ in range(2000):
                timed(arg)
            counted = min(counted, (self.total - before) / 2000)
        self.total, self.calls = 0.0, 0
        return max(counted - bare, 0.0)

    def __enter__(self) -> KernelClock:
        import sys

        from numba.core.registry import CPUDispatcher

        clock = time.thread_time
        wrappers: dict[int, Callable[..., object]] = {}

        def wrap(kernel: Callable[..., object]) -> Callable[..., object]:
            def timed(*args: object, **kwargs: object) -> object:
                t0 = clock()
                try:
                    return kernel(*args, **kwargs)
                finally:
                    self.total += clock() - t0
                    self.calls += 1
            return timed

        self.overhead = self._calibrate(wrap)

        for name, mod in list(sys.modules.items()):
            if mod is None or not (name == "fluidnav" or name.startswith("fluidnav.")):
                continue
            for attr, value in list(vars(mod).items()):
                if isinstance(value, CPUDispatcher):
                    if id(value) not in wrappers:
                        wrappers[id(value)] = wrap(value)
                    self._saved.append((mod, attr, value))
                    setattr(mod, attr, wrappers[id(value)])
        return self

    def __exit__(self, *exc: object) -> None:
        for mod, attr, value in self._saved:
            setattr(mod, attr, value)
        self._saved.clear()
