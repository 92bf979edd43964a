"""The ``fluidnav`` command line: a thin shell that parses, calls the library and maps errors.

:mod:`.shell` holds the typer app, the error mapping and the entry point; each other module
adds its commands to the app when imported.
"""

from __future__ import annotations

from . import bench, commands, export, pictures  # noqa: F401  (they register their commands)
from .shell import CliError, app, console, main

__all__ = ["app", "main", "console", "CliError"]
