"""``python -m fluidnav``: the command line (see :mod:`fluidnav.cli`)."""

from __future__ import annotations

from .cli import console

if __name__ == "__main__":  # pragma: no cover - run as a program
    console()
