"""Load cached kernels without setting up numba's compiler (0.3-0.5 s at every start).

Before it loads a kernel from its cache, numba refreshes its CPU target: it imports some forty
modules of lowering and typing rules (``numba.np.arraymath``, ``numba.typed`` ...) and installs
their registries, which only compiling needs. A kernel read from the cache is machine code
already; what running it needs is numba's runtime (``NRT_*``, which that refresh starts first)
and the C helpers the target registers when it is created. :func:`install` puts a finder
before Python's own that, when ``numba.core.caching`` is imported, makes its cache start the
runtime and load, and leaves the refresh to the compiler: numba's compiler refreshes the target
itself before it compiles anything (``CompilerBase.__init__``), so a kernel missing from the
cache, or a new signature, compiles as before. The finder is :mod:`fluidnav._importhook`'s.

The change applies only where numba's loader is the one this was written against (it refreshes
the target, then loads under its I/O guard); any other numba is left as it is. Like
:mod:`fluidnav._importhook`, this module imports nothing but :mod:`sys` and :mod:`importlib`.
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from types import ModuleType
from typing import Any

from . import _importhook

__all__ = ["install", "patch"]

TARGET = "numba.core.caching"
EXPECTED_NAMES = {"refresh", "_guard_against_spurious_io_errors", "_load_overload"}
"""What numba's ``Cache.load_overload`` calls, and all it calls, where this applies."""


def _load_overload(self: Any, sig: Any, target_context: Any) -> Any:
    """``Cache.load_overload`` with the runtime started instead of the whole target."""
    from numba.core.runtime import rtsys

    rtsys.initialize(target_context)  # the first thing numba's refresh does
    with self._guard_against_spurious_io_errors():
        return self._load_overload(sig, target_context)


def patch(caching: ModuleType) -> bool:
    """Make ``caching.Cache`` load without the refresh, if its loader is the expected one;
    returns whether it did."""
    cache = getattr(caching, "Cache", None)
    code = getattr(getattr(cache, "load_overload", None), "__code__", None)
    if code is None or set(code.co_names) != EXPECTED_NAMES:
        return False
    cache.load_overload = _load_overload  # type: ignore[union-attr]
    return True


def _patched_once_run(run: Callable[[], None], module: ModuleType) -> None:
    """numba's cache module run, then patched."""
    run()
    patch(module)


def install() -> bool:
    """Put the finder in place; returns whether it did (numba's cache already imported: it
    is patched at once, and False).

    Examples
    --------
    >>> install()  # ``import fluidnav`` has put it in place already
    False
    """
    if TARGET in sys.modules:
        patch(sys.modules[TARGET])
        return False
    return _importhook.install(TARGET, _patched_once_run)
