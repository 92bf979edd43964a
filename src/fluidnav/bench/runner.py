"""Run a suite: every episode with every planner, in local processes or on a Dask cluster.

An episode's result is a pure function of (suite version and seed family, episode id,
planner configuration, seed): a job names them and nothing else, and the process that runs it
draws the scenario itself (:func:`fluidnav.bench.standard.episode`), so the same job gives the
same row on one process, on many, or on a cluster (only the wall-clock planning times
differ). A job is one episode with the planners that still lack a row for it; the runner asks
the :class:`~fluidnav.bench.store.Store` which rows exist, so a run that was killed and is
started again runs only what is missing.

The configuration hash of a planner covers everything that can change its rows: the planner's
whole section as resolved (its options with their defaults, the flow, rolling and cone
settings), the tracker, the suite's vehicle, current and rates, and a digest of fluidnav's
own source files below the command line, pictures and exports (a code change is a new
configuration; its rows do not mix with old ones).
"""

from __future__ import annotations

import copy
import dataclasses
import functools
import hashlib
import json
import math
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import ScenarioError
from ..metrics import episode_metrics
from .standard import MARGIN, SuiteSpec, episode, parse_id
from .store import Key, Row, Store

__all__ = ["PlannerSpec", "Job", "config_hash", "jobs_to_run", "run_job", "run_suite",
           "selected", "PLAN_BINS_MS", "DETERMINISTIC", "TIMING"]

PLAN_BINS_MS = np.logspace(-3.0, 3.0, 121)
"""Edges of the planning-time histogram every row keeps (ms, 20 bins a decade)."""

TIMING = ("planning_ms_mean", "planning_ms_p95", "planning_ms_max", "plan_hist")
"""Metrics that are wall-clock times: the only ones that differ between two runs."""

DETERMINISTIC = ("status", "time_s", "path_length_m", "path_length_ratio", "min_clearance_m",
                 "mean_clearance_m", "smoothness_deg_per_m", "evade_time_s",
                 "constraint_violations", "infeasible_cycles")
"""Metrics that are the same whenever and wherever the episode runs."""


@dataclass(frozen=True, slots=True)
class PlannerSpec:
    """A registered planner and the ``planner.options`` it runs with (file keys)."""

    name: str
    options: tuple[tuple[str, Any], ...] = ()

    def section(self) -> dict[str, Any]:
        """The scenario file's ``planner`` section."""
        out: dict[str, Any] = {"name": self.name, "safety_margin_m": MARGIN}
        if self.options:
            out["options"] = dict(self.options)
        return out


@dataclass(frozen=True, slots=True)
class Job:
    """One episode and the planners (with their configuration hashes) to run it with."""

    suite: SuiteSpec
    episode: str
    planners: tuple[tuple[PlannerSpec, str], ...]
    seed: int


NOT_IN_DIGEST = ("cli", "viz", "export")
"""The rooms above the runner: they draw, export and parse arguments, and cannot change a row."""


@functools.lru_cache(maxsize=1)
def _code_digest() -> str:
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        if path.relative_to(root).parts[0] in NOT_IN_DIGEST:
            continue
        h.update(path.relative_to(root).as_posix().encode())
        h.update(path.read_bytes())
    return h.hexdigest()[:16]


def _resolved(spec: SuiteSpec, planner: PlannerSpec) -> dict[str, Any]:
    """Everything a planner's rows depend on besides the episode and the seed."""
    from ..scenarios import scenario_from_data

    probe = episode(spec, "crossing", 3, 0).data
    data = copy.deepcopy(probe)
    data["planner"] = planner.section()
    sc = scenario_from_data(data).scenario
    return {
        "planner": _plain(sc.planner), "tracker": _plain(sc.tracker),
        "vehicle": _plain(sc.vehicle), "suite": spec.version, "seed_family": spec.seed,
        "currents": {c: [float(x) for x in v] for c, v in spec.currents},
        "dt_plan_s": spec.dt_plan_s, "dt_control_s": spec.dt_control_s,
        "code": _code_digest(), "options_file": dict(planner.options),
    }


def _plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: _plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if not f.name.startswith("_")}
    if isinstance(obj, tuple | list):
        return [_plain(x) for x in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return str(obj)
    return obj


def config_hash(spec: SuiteSpec, planner: PlannerSpec) -> tuple[str, dict[str, Any]]:
    """The configuration hash of a planner in a suite, and what it covers."""
    settings = _resolved(spec, planner)
    text = json.dumps(settings, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16], settings


def _hist(planning_s: np.ndarray) -> list[list[int]]:
    ms = planning_s[np.isfinite(planning_s)] * 1e3
    counts, _ = np.histogram(np.clip(ms, PLAN_BINS_MS[0], PLAN_BINS_MS[-1]), bins=PLAN_BINS_MS)
    return [[int(i), int(c)] for i, c in enumerate(counts) if c]


def run_job(job: Job) -> list[Row]:
    """Run one episode with each of the job's planners (a pure function of the job, timings
    aside)."""
    from ..scenarios import scenario_from_data
    from ..sim.episode import run_episode

    cat, dims, index = parse_id(job.episode)
    ep = episode(job.suite, cat, dims, index)
    rows = []
    for planner, config in job.planners:
        data = copy.deepcopy(ep.data)
        data["planner"] = planner.section()
        sc = scenario_from_data(data).scenario
        res = run_episode(sc, seed=job.seed)
        m = episode_metrics(res)
        m["plan_hist"] = _hist(res.planning_s)
        rows.append(Row(key=Key(job.suite.version, job.episode, planner.name, config, job.seed),
                        category=cat, dims=dims, status=str(m["status"]), metrics=m))
    return rows


def jobs_to_run(spec: SuiteSpec, ids: Sequence[str], planners: Sequence[PlannerSpec],
                store: Store) -> tuple[list[Job], dict[str, str]]:
    """The jobs whose rows the store lacks, and each planner's configuration hash."""
    configs: dict[str, str] = {}
    for p in planners:
        if p.name in configs:
            raise ScenarioError(f"planners: {p.name!r} is named twice")
        h, settings = config_hash(spec, p)
        store.add_config(h, p.name, settings)
        configs[p.name] = h
    have = store.keys(spec.version)
    jobs = []
    for eid in ids:
        _, _, index = parse_id(eid)
        seed = index
        todo = tuple((p, configs[p.name]) for p in planners
                     if Key(spec.version, eid, p.name, configs[p.name], seed) not in have)
        if todo:
            jobs.append(Job(spec, eid, todo, seed))
    return jobs, configs


Progress = Callable[[int, int], None]


def _local(jobs: list[Job], workers: int, done: Callable[[list[Row]], None]) -> None:
    if workers <= 1:
        for job in jobs:
            done(run_job(job))
        return
    with ProcessPoolExecutor(max_workers=workers) as pool:
        it = iter(jobs)
        running = {pool.submit(run_job, j) for j in _take(it, 4 * workers)}
        while running:
            finished, running = wait(running, return_when=FIRST_COMPLETED)
            for fut in finished:
                done(fut.result())
            running |= {pool.submit(run_job, j) for j in _take(it, len(finished))}


def _take(it: Any, n: int) -> list[Job]:
    out = []
    for _ in range(n):
        try:
            out.append(next(it))
        except StopIteration:
            break
    return out


def run_suite(spec: SuiteSpec, ids: Sequence[str], planners: Sequence[PlannerSpec],
              store: Store, *, workers: int = 1, scheduler: str | None = None,
              dask_local: int = 0, progress: Progress | None = None) -> dict[str, str]:
    """Run every missing (episode, planner) of a suite into ``store``.

    Parameters
    ----------
    spec : SuiteSpec
    ids : sequence of str
        Episode ids (:func:`~fluidnav.bench.standard.episode_ids`).
    planners : sequence of PlannerSpec
    store : Store
    workers : int
        Local processes (1: in this process).
    scheduler : str, optional
        The address of a Dask scheduler to run on instead.
    dask_local : int
        Start a local Dask cluster of this many worker processes instead.
    progress : callable, optional
        Called with (episodes done, episodes in all) as rows arrive (those found in the
        store count as done).

    Returns
    -------
    dict
        Planner name -> its configuration hash (to select the rows of this run).
    """
    jobs, configs = jobs_to_run(spec, ids, planners, store)
    total = len(ids) * len(planners)
    count = [total - sum(len(j.planners) for j in jobs)]
    if progress is not None:
        progress(count[0], total)

    def done(rows: list[Row]) -> None:
        store.add(rows)
        count[0] += len(rows)
        if progress is not None:
            progress(count[0], total)

    if scheduler is not None or dask_local > 0:
        from .dask import run_on_dask

        run_on_dask(jobs, done, address=scheduler, local_workers=dask_local)
    else:
        _local(jobs, workers, done)
    return configs


def selected(store: Store, spec: SuiteSpec, ids: Iterable[str],
             configs: dict[str, str]) -> list[Row]:
    """The rows of ``ids`` for the planners and configurations of ``configs``."""
    want = set(ids)
    rows = store.rows(spec.version, planners=configs, configs=configs.values())
    return [r for r in rows if r.key.episode in want and configs.get(r.key.planner)
            == r.key.config]
