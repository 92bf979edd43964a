"""Keep numba from importing :mod:`scipy.linalg` (0.2-0.5 s) at every start.

The first kernel a process loads makes numba set up its CPU target, which imports
``numba.np.arraymath``; that module asks once whether a BLAS is there for ``np.dot``
(``_HAVE_BLAS``) by importing ``scipy.linalg.cython_blas``, and so all of :mod:`scipy.linalg`,
whether or not any kernel uses linear algebra (none of fluidnav's does). :func:`install` puts a
finder before Python's own (:mod:`fluidnav._importhook`) that, when ``numba.np.arraymath`` is
imported, answers that question
by whether scipy is installed (which is what the import finds out, scipy being a dependency of
fluidnav) instead of importing it. Nothing else changes: a kernel that does use BLAS still goes
through numba's own check, which imports scipy then, when it is compiled.

Like :mod:`fluidnav._importhook`, this module imports nothing but :mod:`sys` and
:mod:`importlib`: ``import fluidnav`` runs it.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Callable
from types import ModuleType

from . import _importhook

__all__ = ["install"]

TARGET = "numba.np.arraymath"


def _scipy_installed() -> None:
    """What ``numba.np.linalg.ensure_blas`` tells ``numba.np.arraymath``, without the import."""
    if importlib.util.find_spec("scipy") is None:
        raise ImportError("scipy 0.16+ is required for linear algebra")


def _cheap_blas_check(run: Callable[[], None], module: ModuleType) -> None:
    """numba's ``numba.np.arraymath`` run with the cheap BLAS check in place."""
    from numba.np import linalg

    real = linalg.ensure_blas
    linalg.ensure_blas = _scipy_installed  # arraymath binds it for its _check_blas only
    try:
        run()
    finally:
        linalg.ensure_blas = real


def install() -> bool:
    """Put the finder in place unless numba has set up its target already; returns whether it
    did.

    Examples
    --------
    >>> install()  # ``import fluidnav`` has put it in place already
    False
    """
    return _importhook.install(TARGET, _cheap_blas_check)
