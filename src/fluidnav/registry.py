"""Registries of named implementations: planners, vehicle models, sensors.

A :class:`Registry` maps a name to a class. A class registers itself with the
:meth:`Registry.register` decorator in its own module; the registry finds the modules of its
package on first use (so a new planner is one file in ``fluidnav/planners/`` and nothing else
changes), and third-party packages add theirs through an entry-point group (for planners,
``fluidnav.planners``: ``name = "package.module:Class"``).

Examples
--------
>>> reg = Registry("widget")
>>> @reg.register("plain")
... class Plain:
...     pass
>>> reg.get("plain").__name__, reg.names()
('Plain', ['plain'])
>>> reg.get("fancy")
Traceback (most recent call last):
    ...
fluidnav.errors.ScenarioError: widget: unknown name 'fancy' (registered: plain)
"""

from __future__ import annotations

import functools
import importlib
import pkgutil
from collections.abc import Callable, Iterator
from typing import Any, TypeVar

from .errors import ScenarioError

__all__ = ["Registry"]

T = TypeVar("T")


@functools.cache
def _installed() -> Any:
    """Every entry point installed, read once a process for all the registries (a scan reads
    every installed package's metadata: 6 to 9 ms, in a virtual environment of 90 packages);
    :meth:`Registry.refresh` reads them again."""
    from importlib.metadata import entry_points

    return entry_points()


class Registry:
    """Names to classes, filled by decorators, package modules and entry points.

    Parameters
    ----------
    kind : str
        What is registered, for messages (``"planner.name"``).
    package : str, optional
        A package whose modules are imported on first lookup (their decorators register).
    group : str, optional
        An entry-point group whose entries (``name = "module:Class"``) are loaded on first
        lookup; a broken entry point is reported when its name is asked for.
    skip : tuple of str
        Module names of ``package`` that hold no implementation (``base``).
    """

    def __init__(
        self, kind: str, package: str | None = None, group: str | None = None,
        skip: tuple[str, ...] = (),
    ) -> None:
        self.kind = kind
        self.package = package
        self.group = group
        self.skip = skip
        self._items: dict[str, Any] = {}
        self._origin: dict[str, str] = {}
        self._broken: dict[str, str] = {}
        self._found = package is None and group is None

    def register(self, name: str) -> Callable[[T], T]:
        """Class decorator: register the class under ``name``."""

        def deco(cls: T) -> T:
            self._items[name] = cls
            self._origin.setdefault(name, "built-in")
            return cls

        return deco

    def _discover(self) -> None:
        if self._found:
            return
        self._found = True
        if self.package is not None:
            pkg = importlib.import_module(self.package)
            for info in pkgutil.iter_modules(pkg.__path__):
                if not info.name.startswith("_") and info.name not in self.skip:
                    importlib.import_module(f"{self.package}.{info.name}")
        if self.group is not None:
            for ep in _installed().select(group=self.group):
                if ep.name in self._items:
                    continue  # a built-in keeps its name
                try:
                    self._items[ep.name] = ep.load()
                    self._origin[ep.name] = ep.value
                except Exception as exc:  # a broken plugin must not break the built-ins
                    self._broken[ep.name] = f"{ep.value}: {type(exc).__name__}: {exc}"

    def refresh(self) -> None:
        """Forget the entry points found so far and look again on the next lookup (after a
        package was installed in this process)."""
        _installed.cache_clear()
        for name in [n for n, o in self._origin.items() if o != "built-in"]:
            self._items.pop(name, None)
            self._origin.pop(name, None)
        self._broken.clear()
        self._found = self.package is None and self.group is None

    def get(self, name: str) -> Any:
        """The class registered as ``name``.

        Raises
        ------
        ScenarioError
            No such name (the message lists the registered ones), or its entry point fails.
        """
        self._discover()
        if name in self._items:
            return self._items[name]
        if name in self._broken:
            raise ScenarioError(f"{self.kind}: {name!r} could not be loaded "
                                f"({self._broken[name]})")
        raise ScenarioError(f"{self.kind}: unknown name {name!r} (registered: "
                            f"{', '.join(self.names())})")

    def names(self) -> list[str]:
        """Every registered name, sorted."""
        self._discover()
        return sorted(self._items)

    def origin(self, name: str) -> str:
        """``built-in`` or the entry point ``module:Class`` that provides ``name``."""
        self._discover()
        return self._origin.get(name, "built-in")

    def __iter__(self) -> Iterator[str]:
        return iter(self.names())

    def __len__(self) -> int:
        return len(self.names())

    def __contains__(self, name: object) -> bool:
        self._discover()
        return name in self._items
