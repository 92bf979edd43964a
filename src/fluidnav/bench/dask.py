"""The suite on a Dask cluster (``pip install 'fluidnav[dist]'``): the same jobs, the same rows.

Each job (:class:`~fluidnav.bench.runner.Job`) is sent to a worker, which draws its episode
and runs it (:func:`~fluidnav.bench.runner.run_job`); the rows come back to the runner's
process, the only writer of the results database. A job is pure, so a cluster gives the rows
that local processes give.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

from ..errors import FluidnavError
from .runner import Job, run_job
from .store import Row

__all__ = ["run_on_dask", "EXTRA"]

EXTRA = "dist"


def _distributed() -> Any:
    try:
        import dask.distributed as distributed  # the [dist] extra: dask[distributed]
    except ImportError:
        raise FluidnavError(f"running on Dask needs dask.distributed: pip install "
                            f"'fluidnav[{EXTRA}]'") from None
    return distributed


def run_on_dask(jobs: Sequence[Job], done: Callable[[list[Row]], None], *,
                address: str | None = None, local_workers: int = 0) -> None:
    """Run ``jobs`` on the scheduler at ``address``, or on a local cluster of
    ``local_workers`` single-threaded worker processes; ``done`` gets each job's rows as they
    arrive (in the order they finish)."""
    dd = _distributed()
    cluster = None
    try:
        if address is None:
            if local_workers < 1:
                raise FluidnavError(f"dask_local: must be >= 1, got {local_workers}")
            cluster = dd.LocalCluster(n_workers=local_workers, threads_per_worker=1,
                                      processes=True, dashboard_address=None,
                                      host="127.0.0.1")
            client = dd.Client(cluster)
        else:
            try:
                client = dd.Client(address, timeout="30s")
            except (OSError, TimeoutError) as exc:
                raise FluidnavError(f"scheduler: cannot reach {address!r} ({exc})") from None
        with client:
            if not jobs:
                return
            futures = client.map(run_job, list(jobs), pure=False)
            for fut in dd.as_completed(futures):
                done(fut.result())
                fut.release()
    finally:
        if cluster is not None:
            cluster.close()
