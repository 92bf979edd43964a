"""The runner: killed at any moment and restarted it loses and repeats nothing; local
processes and a Dask cluster give the same table as one process."""

from __future__ import annotations

import os
import signal
import sqlite3
import subprocess
import sys
import time
from pathlib import Path

import pytest

from fluidnav.bench.runner import DETERMINISTIC, PlannerSpec, run_suite, selected
from fluidnav.bench.standard import SuiteSpec, episode_ids
from fluidnav.bench.store import Store

SPEC = SuiteSpec()
IDS = episode_ids(2, categories=("crossing", "sudden", "static-sparse", "traffic"), dims=(3, 2))
PLANNERS = [PlannerSpec("straight"), PlannerSpec("vo")]
ARGS = ["--planners", "straight,vo", "--episodes", "2", "--categories",
        "crossing,sudden,static-sparse,traffic", "--no-plots"]


def _table(db: Path) -> list[tuple]:
    """The rows without their wall-clock timings, in key order."""
    with Store(db) as store:
        rows = store.rows(SPEC.version)
    return [(*r.key, r.category, r.dims, r.status,
             tuple(r.metrics.get(k) for k in DETERMINISTIC)) for r in rows]


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> list[tuple]:
    db = tmp_path_factory.mktemp("ref") / "bench.sqlite"
    with Store(db) as store:
        configs = run_suite(SPEC, IDS, PLANNERS, store, workers=1)
        assert len(selected(store, SPEC, IDS, configs)) == len(IDS) * len(PLANNERS)
    table = _table(db)
    assert len(table) == 32 and len({r[:5] for r in table}) == 32
    return table


def _cli(args: list[str], cwd: Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen([sys.executable, "-m", "fluidnav", "bench", "run", *args],
                            cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            start_new_session=True)


def _count(db: Path) -> int:
    if not db.exists():
        return 0
    try:
        with sqlite3.connect(db, timeout=5.0) as con:
            return int(con.execute("SELECT count(*) FROM episodes").fetchone()[0])
    except sqlite3.OperationalError:
        return 0


def test_killed_and_restarted_it_finishes_with_the_same_table(tmp_path: Path,
                                                               reference: list[tuple]) -> None:
    db = tmp_path / "bench.sqlite"
    args = ["--db", str(db), "--out", str(tmp_path / "out"), "--workers", "2", *ARGS]
    proc = _cli(args, tmp_path)
    deadline = time.monotonic() + 240.0
    while _count(db) < 6 and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the run ended before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)  # the runner and its worker processes
    proc.wait()
    assert proc.stderr is not None
    proc.stderr.close()
    killed_at = _count(db)
    assert 6 <= killed_at < 32
    again = _cli(args, tmp_path)
    _, err = again.communicate(timeout=600)
    assert again.returncode == 0, err.decode()
    assert _table(db) == reference  # nothing lost, nothing repeated, the same results
    assert (tmp_path / "out" / "summary.md").exists()


def test_two_local_workers_give_the_same_table(tmp_path: Path, reference: list[tuple]) -> None:
    db = tmp_path / "bench.sqlite"
    with Store(db) as store:
        run_suite(SPEC, IDS, PLANNERS, store, workers=2)
    assert _table(db) == reference


def test_a_local_dask_cluster_gives_the_same_table(tmp_path: Path,
                                                   reference: list[tuple]) -> None:
    pytest.importorskip("distributed", reason="needs the [dist] extra (dask.distributed)")
    db = tmp_path / "bench.sqlite"
    with Store(db) as store:
        run_suite(SPEC, IDS, PLANNERS, store, dask_local=2)
    assert _table(db) == reference
