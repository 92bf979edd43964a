"""The output directory: whether fluidnav may write into it, and the marker of what it wrote.

Nothing the user had is replaced without being asked: a run refuses a non-empty directory
unless told (``--force``), and ``fluidnav demo`` replaces only a directory whose every file is
listed in its marker :data:`MARKER`, the list of the files fluidnav wrote there (the run's
files, then each picture added by :func:`record_outputs`). :mod:`fluidnav.runs` writes the
run itself.

Examples
--------
>>> import tempfile, pathlib
>>> d = pathlib.Path(tempfile.mkdtemp())
>>> _ = (d / "notes.txt").write_text("mine")
>>> try:
...     check_out_dir(d, force=False, replace_own=True)
... except OutputError as exc:
...     print(str(exc).split(": ", 1)[1][:40])
directory is not empty and holds files f
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable
from pathlib import Path

from .errors import OutputError

__all__ = ["MARKER", "check_out_dir", "is_bag", "record_outputs", "written_by_fluidnav"]

MARKER = ".fluidnav-run.json"
"""Name of the marker file in a run directory."""


def _read_marker(directory: Path) -> list[str] | None:
    """The files listed in the marker, or None when there is no valid marker."""
    try:
        data = json.loads((directory / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    files = data.get("files") if isinstance(data, dict) else None
    if data.get("writer") != "fluidnav" or not isinstance(files, list):
        return None
    if not all(isinstance(f, str) and f and "/" not in f and "\\" not in f and f not in (
            ".", "..") for f in files):
        return None
    return files


def written_by_fluidnav(directory: str | Path) -> bool:
    """Whether ``directory`` holds only files that fluidnav's marker lists."""
    d = Path(directory)
    files = _read_marker(d)
    if files is None:
        return False
    present = {e.name for e in d.iterdir()}
    return present <= set(files) | {MARKER}


def is_bag(path: Path) -> bool:
    """A directory holding nothing but a rosbag2's metadata and MCAP files (what
    ``fluidnav export ros2`` adds to a run directory)."""
    return path.is_dir() and all(
        p.is_file() and (p.name == "metadata.yaml" or p.suffix == ".mcap") for p in path.iterdir())


def _write_marker(directory: Path, files: Iterable[str]) -> None:
    from ._version import __version__

    body = {"writer": "fluidnav", "version": __version__, "files": sorted(set(files))}
    _atomic_write(directory / MARKER, json.dumps(body, indent=2) + "\n")


def _atomic_write(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(text, encoding="utf-8", newline="\n")
    os.replace(tmp, path)


def check_out_dir(out_dir: str | Path, *, force: bool, replace_own: bool = False) -> Path:
    """Check that a run may be written into ``out_dir``; change nothing.

    Parameters
    ----------
    out_dir : str or Path
    force : bool
        Write into a non-empty directory (files of the same names are replaced).
    replace_own : bool
        Write into a non-empty directory when everything in it was written by fluidnav (see
        :data:`MARKER`); used by ``fluidnav demo``.

    Returns
    -------
    Path

    Raises
    ------
    OutputError
        ``out_dir`` is a file, or is non-empty and neither flag allows writing into it.
    """
    d = Path(out_dir)
    if d.exists() and not d.is_dir():
        raise OutputError(f"{d}: exists and is not a directory")
    if not d.exists():
        parent = d.absolute().parent
        while not parent.exists() and parent != parent.parent:
            parent = parent.parent
        if not parent.is_dir():
            raise OutputError(f"{d}: cannot be created ({parent} is not a directory)")
        if not os.access(parent, os.W_OK | os.X_OK):
            raise OutputError(f"{d}: cannot be created (no permission to write in {parent})")
        return d
    try:
        empty = not any(d.iterdir())
    except OSError as exc:
        raise OutputError(f"{d}: cannot read the directory: {exc.strerror or exc}") from None
    if empty or force:
        return d
    if replace_own:
        if written_by_fluidnav(d):
            return d
        raise OutputError(
            f"{d}: directory is not empty and holds files fluidnav did not write; refusing to "
            "replace it (move them away, or choose another output directory)"
        )
    raise OutputError(
        f"{d}: directory is not empty; use --force to write into it, or choose another --out"
    )


def record_outputs(out_dir: str | Path, paths: Iterable[str | Path]) -> None:
    """Add files written into a run directory (pictures) to its marker.

    Only names directly inside ``out_dir`` are recorded; nothing happens without a marker
    (a directory fluidnav did not create as a run).
    """
    d = Path(out_dir)
    files = _read_marker(d)
    if files is None:
        return
    new = [Path(p).name for p in paths if Path(p).parent.resolve() == d.resolve()]
    try:
        _write_marker(d, [*files, *new])
    except OSError as exc:
        raise OutputError(f"{d}: cannot update {MARKER}: {exc.strerror or exc}") from None
