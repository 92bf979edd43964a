"""Keep numba from importing :mod:`scipy.linalg` (0.2-0.5 s) at every start.

The first kernel a process loads makes numba set up its CPU target, which imports
``numba.np.arraymath``; that module asks once whether a BLAS is there for ``np.dot``
(``_HAVE_BLAS``) by importing ``scipy.linalg.cython_blas``, and so all of :mod:`scipy.linalg`,
whether or not any kernel uses linear algebra (none of fluidnav's does). :func:`install` puts a
finder before Python's own that, when ``numba.np.arraymath`` is imported, answers that question
by whether scipy is installed (which is what the import finds out, scipy being a dependency of
fluidnav) instead of importing it. Nothing else changes: a kernel that does use BLAS still goes
through numba's own check, which imports scipy then, when it is compiled.

This module imports nothing but :mod:`sys` and :mod:`importlib`: ``import fluidnav`` runs it.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import sys
from types import ModuleType

__all__ = ["install"]

TARGET = "numba.np.arraymath"


def _scipy_installed() -> None:
    """What ``numba.np.linalg.ensure_blas`` tells ``numba.np.arraymath``, without the import."""
    if importlib.util.find_spec("scipy") is None:
        raise ImportError("scipy 0.16+ is required for linear algebra")


class _Loader(importlib.abc.Loader):
    """numba's own loader of :data:`TARGET`, run with the cheap BLAS check in place."""

    def __init__(self, loader: importlib.abc.Loader) -> None:
        self.loader = loader

    def __getattr__(self, name: str) -> object:  # get_source, is_package ...: numba's loader's
        return getattr(self.loader, name)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return self.loader.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        from numba.np import linalg

        real = linalg.ensure_blas
        linalg.ensure_blas = _scipy_installed  # arraymath binds it for its _check_blas only
        try:
            self.loader.exec_module(module)
        finally:
            linalg.ensure_blas = real


class _Finder(importlib.abc.MetaPathFinder):
    """Finds :data:`TARGET` with :class:`_Loader`, once, then leaves ``sys.meta_path``."""

    def find_spec(self, fullname: str, path: object = None,
                  target: object = None) -> importlib.machinery.ModuleSpec | None:
        if fullname != TARGET:
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None:
            return spec
        spec.loader = _Loader(spec.loader)
        return spec


def install() -> bool:
    """Put the finder in place unless numba has set up its target already; returns whether it
    did.

    Examples
    --------
    >>> install()  # ``import fluidnav`` has put it in place already
    False
    """
    if TARGET in sys.modules or any(isinstance(f, _Finder) for f in sys.meta_path):
        return False
    sys.meta_path.insert(0, _Finder())
    return True
