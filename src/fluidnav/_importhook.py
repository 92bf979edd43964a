"""Run a function around the import of one module of another package, once.

:mod:`fluidnav._blas` and :mod:`fluidnav._quickload` change how numba sets itself up at the
moment one of numba's modules is first imported, so that ``import fluidnav`` itself need not
import numba (0.25 s). :func:`install` puts a finder before Python's own that finds that
module with its own loader wrapped: the loader's ``exec_module`` runs inside ``around``, and
then the finder leaves ``sys.meta_path``.

This module imports nothing but :mod:`sys` and :mod:`importlib`.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import sys
from collections.abc import Callable
from types import ModuleType

__all__ = ["install", "Around"]

Around = Callable[[Callable[[], None], ModuleType], None]
"""``around(run, module)``: calls ``run()`` (which executes ``module``) and may do what it needs
before and after."""


class _Loader(importlib.abc.Loader):
    """The module's own loader, its ``exec_module`` run inside ``around``."""

    def __init__(self, loader: importlib.abc.Loader, around: Around) -> None:
        self.loader = loader
        self.around = around

    def __getattr__(self, name: str) -> object:  # get_source, is_package ...: the loader's own
        return getattr(self.loader, name)

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType | None:
        return self.loader.create_module(spec)

    def exec_module(self, module: ModuleType) -> None:
        self.around(lambda: self.loader.exec_module(module), module)


class _Finder(importlib.abc.MetaPathFinder):
    """Finds ``target`` with :class:`_Loader`, once, then leaves ``sys.meta_path``."""

    def __init__(self, target: str, around: Around) -> None:
        self.target = target
        self.around = around

    def find_spec(self, fullname: str, path: object = None,
                  target: object = None) -> importlib.machinery.ModuleSpec | None:
        if fullname != self.target:
            return None
        if self in sys.meta_path:
            sys.meta_path.remove(self)
        spec = importlib.util.find_spec(fullname)
        if spec is None or spec.loader is None:
            return spec
        spec.loader = _Loader(spec.loader, self.around)
        return spec


def install(target: str, around: Around) -> bool:
    """Put a finder for ``target`` in place unless ``target`` is imported already or a finder
    for it is in place; returns whether it did.

    Examples
    --------
    >>> install("sys", lambda run, module: run())  # imported long ago
    False
    """
    if target in sys.modules or any(
            isinstance(f, _Finder) and f.target == target for f in sys.meta_path):
        return False
    sys.meta_path.insert(0, _Finder(target, around))
    return True
