"""Results of a benchmark in SQLite: one row per episode, written as it finishes.

The key of a row is (suite version, episode id, planner, configuration hash, seed); a run that
is killed at any moment and started again asks the store which keys it holds and runs only
the others, so no episode is lost or run twice. The database is in WAL mode (readers do not
block the writer; a commit is atomic, so a kill leaves whole rows or none) and only the
runner's own process writes to it.

Examples
--------
>>> import tempfile, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "bench.sqlite"
>>> with Store(path) as store:
...     n = store.add([Row(key=Key("standard-1", "crossing-3d-0000", "hybrid", "abc", 0),
...                    category="crossing", dims=3, status="reached", metrics={"time_s": 70.0})])
...     sorted(store.keys("standard-1"))[0].planner, len(store.rows("standard-1"))
('hybrid', 1)
"""

from __future__ import annotations

import json
import sqlite3
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from types import TracebackType
from typing import Any, NamedTuple

from ..errors import FluidnavError

__all__ = ["Key", "Row", "Store"]

SCHEMA = """
CREATE TABLE IF NOT EXISTS episodes (
    suite TEXT NOT NULL,
    episode TEXT NOT NULL,
    planner TEXT NOT NULL,
    config TEXT NOT NULL,
    seed INTEGER NOT NULL,
    category TEXT NOT NULL,
    dims INTEGER NOT NULL,
    status TEXT NOT NULL,
    metrics TEXT NOT NULL,
    PRIMARY KEY (suite, episode, planner, config, seed)
);
CREATE TABLE IF NOT EXISTS configs (
    config TEXT PRIMARY KEY,
    planner TEXT NOT NULL,
    settings TEXT NOT NULL
);
"""


class Key(NamedTuple):
    """What identifies an episode's result."""

    suite: str
    episode: str
    planner: str
    config: str
    seed: int


@dataclass(frozen=True, slots=True, kw_only=True)
class Row:
    """One episode's result: its key, its category and dimension, its status and metrics."""

    key: Key
    category: str
    dims: int
    status: str
    metrics: dict[str, Any] = field(default_factory=dict)


class Store:
    """A results database (created if missing); use it as a context manager.

    Raises
    ------
    FluidnavError
        The file cannot be opened as a database.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._db = sqlite3.connect(self.path, timeout=60.0)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("PRAGMA synchronous=NORMAL")
            self._db.executescript(SCHEMA)
        except (sqlite3.Error, OSError) as exc:
            raise FluidnavError(f"{self.path}: cannot open the results database ({exc})") from None

    def __enter__(self) -> Store:
        return self

    def __exit__(self, kind: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def close(self) -> None:
        """Close the connection."""
        self._db.close()

    def add(self, rows: Iterable[Row]) -> int:
        """Write rows in one transaction (a row whose key is there already is kept as it
        was); returns how many were new."""
        data = [(*r.key, r.category, r.dims, r.status, json.dumps(r.metrics, sort_keys=True))
                for r in rows]
        with self._db:
            cur = self._db.executemany(
                "INSERT OR IGNORE INTO episodes VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)", data)
        return int(cur.rowcount)

    def add_config(self, config: str, planner: str, settings: dict[str, Any]) -> None:
        """Remember what a configuration hash stands for."""
        with self._db:
            self._db.execute("INSERT OR IGNORE INTO configs VALUES (?, ?, ?)",
                             (config, planner, json.dumps(settings, sort_keys=True)))

    def config(self, config: str) -> dict[str, Any] | None:
        """The settings of a configuration hash, or None."""
        got = self._db.execute("SELECT settings FROM configs WHERE config = ?",
                               (config,)).fetchone()
        return None if got is None else dict(json.loads(got[0]))

    def keys(self, suite: str) -> set[Key]:
        """The keys of every row of a suite version."""
        cur = self._db.execute(
            "SELECT suite, episode, planner, config, seed FROM episodes WHERE suite = ?",
            (suite,))
        return {Key(*r) for r in cur}

    def rows(self, suite: str, *, planners: Iterable[str] | None = None,
             configs: Iterable[str] | None = None) -> list[Row]:
        """The rows of a suite version (optionally of some planners or configurations),
        ordered by key."""
        cur = self._db.execute(
            "SELECT suite, episode, planner, config, seed, category, dims, status, metrics "
            "FROM episodes WHERE suite = ? ORDER BY episode, planner, config, seed", (suite,))
        want = None if planners is None else set(planners)
        conf = None if configs is None else set(configs)
        out = []
        for r in cur:
            if (want is not None and r[2] not in want) or (conf is not None and r[3] not in conf):
                continue
            out.append(Row(key=Key(*r[:5]), category=r[5], dims=int(r[6]), status=r[7],
                           metrics=json.loads(r[8])))
        return out
