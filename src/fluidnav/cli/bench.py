"""The ``fluidnav bench`` commands: run a suite, export its scenarios, write out failures.

``bench run`` runs every episode of the suite with every planner into a results database
(SQLite) and writes the summary (``summary.csv``, ``summary.md``) and its pictures into
``--out``; killed and started again with the same arguments, it runs only what is missing.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer

from ..errors import ScenarioError
from .commands import JsonOption, _echo_json
from .shell import _guard, app

__all__ = ["bench_app", "counting_progress"]

bench_app = typer.Typer(
    name="bench", help="The standard benchmark suite: run it, export it, reproduce failures.",
    no_args_is_help=True, add_completion=False, rich_markup_mode=None,
)
app.add_typer(bench_app, name="bench")


def _fmt_time(seconds: float) -> str:
    s = int(round(seconds))
    return f"{s // 60} min {s % 60:02d} s" if s >= 60 else f"{s} s"


@contextmanager
def counting_progress(label: str, unit: str = "episodes") -> Iterator[Callable[[int, int],
                                                                               None]]:
    """A progress callback ``(done, total)``: a bar with the rate and the time left on a
    terminal, else a line on stderr every 10 % (and at the end)."""
    isatty = getattr(sys.stderr, "isatty", None)
    t0 = time.perf_counter()
    if callable(isatty) and isatty():
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        with Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                      TextColumn("{task.fields[rate]}"), TimeElapsedColumn(),
                      TextColumn("left"), TimeRemainingColumn(),
                      console=Console(stderr=True), transient=True) as bar:
            task = bar.add_task(label, total=None, rate="")
            first: list[int] = []

            def update(done: int, total: int) -> None:
                if not first:
                    first.append(done)
                dt = time.perf_counter() - t0
                rate = (done - first[0]) / dt if dt > 0 else 0.0
                bar.update(task, completed=done, total=total, rate=f"{rate:.2f} {unit}/s")

            yield update
        return
    shown = [-1]

    def line(done: int, total: int) -> None:
        step = max(1, total // 10)
        if done // step == shown[0] // step and done != total:
            return
        if shown[0] < 0:
            shown.append(done)  # what was done before this run
        shown[0] = done
        dt = time.perf_counter() - t0
        rate = (done - shown[1]) / dt if dt > 0 else 0.0
        left = (total - done) / rate if rate > 0 else float("nan")
        tail = f", {_fmt_time(left)} left" if rate > 0 and done < total else ""
        sys.stderr.write(f"{label}: {done}/{total} {unit}, {rate:.2f}/s{tail}\n")
        sys.stderr.flush()

    yield line


def _csv_list(text: str, what: str) -> list[str]:
    items = [x.strip() for x in text.split(",") if x.strip()]
    if not items:
        raise ScenarioError(f"{what}: give at least one, got {text!r}")
    return items


def _spec(suite: str, seed: int, vehicle: str, current: list[str] | None) -> Any:
    from ..bench.standard import SuiteSpec
    from ..vehicles import VEHICLES

    if vehicle not in VEHICLES:
        raise ScenarioError(f"vehicle: unknown model {vehicle!r} (registered: "
                            f"{', '.join(VEHICLES.names())})")
    currents = []
    for item in current or []:
        cat, _, vec = item.partition("=")
        try:
            values = tuple(float(x) for x in vec.split(","))
        except ValueError:
            raise ScenarioError(f"current: must be CATEGORY=vx,vy[,vz], got {item!r}") from None
        currents.append((cat.strip(), values))
    return SuiteSpec(name=suite, seed=seed, vehicle=vehicle, currents=tuple(currents))


def _ids(episodes: int, categories: str | None, dims: str) -> list[str]:
    from ..bench.standard import CATEGORIES, episode_ids

    cats = tuple(_csv_list(categories, "categories")) if categories else CATEGORIES
    bad = [c for c in cats if c not in CATEGORIES]
    if bad:
        raise ScenarioError(f"categories: unknown category {bad[0]!r} (one of "
                            f"{', '.join(CATEGORIES)})")
    try:
        ds = tuple(int(d) for d in _csv_list(dims, "dims"))
    except ValueError:
        raise ScenarioError(f"dims: must be 3, 2 or 3,2, got {dims!r}") from None
    if any(d not in (2, 3) for d in ds):
        raise ScenarioError(f"dims: must be 3, 2 or 3,2, got {dims!r}")
    return episode_ids(episodes, categories=cats, dims=ds)


Suite = Annotated[str, typer.Option(help="The suite (standard).")]
Episodes = Annotated[int, typer.Option(help="Episodes per category and dimension.", min=1,
                                       max=100_000)]
Categories = Annotated[str | None, typer.Option(
    help="Comma-separated categories [default: all twelve].", show_default=False)]
Dims = Annotated[str, typer.Option(help="3, 2 or 3,2.")]
Seed = Annotated[int, typer.Option(help="The family of draws (0: the evaluation family; the "
                                   "baselines were tuned on others).", min=0)]
Vehicle = Annotated[str, typer.Option(help="A registered vehicle model.")]
Current = Annotated[list[str] | None, typer.Option(
    help="CATEGORY=vx,vy[,vz]: a water current (m/s, NED) in a category; repeatable.",
    show_default=False)]


@bench_app.command("run")
@_guard
def run(
    db: Annotated[Path, typer.Option(help="The results database (SQLite; created if missing, "
                                     "resumed if not).")],
    out: Annotated[Path, typer.Option(help="Where summary.csv, summary.md and the pictures "
                                      "go.")],
    planners: Annotated[str, typer.Option(help="Comma-separated registered planners.")] = (
        "hybrid,orca,dwa,vo"),
    suite: Suite = "standard",
    episodes: Episodes = 10,
    categories: Categories = None,
    dims: Dims = "3,2",
    seed: Seed = 0,
    vehicle: Vehicle = "kinematic",
    current: Current = None,
    workers: Annotated[int, typer.Option(help="Local processes.", min=1, max=256)] = 2,
    scheduler: Annotated[str | None, typer.Option(help="Run on the Dask scheduler at this "
                                                  "address instead.", show_default=False)] = None,
    dask_local: Annotated[int, typer.Option("--dask-local", help="Run on a local Dask cluster "
                                            "of this many workers instead.", min=0)] = 0,
    no_plots: Annotated[bool, typer.Option("--no-plots", help="Do not draw the pictures.")] = (
        False),
    as_json: JsonOption = False,
) -> None:
    """Run the suite with each planner, then write its summary table and pictures.

    One row per episode goes to --db as it finishes; started again, the run resumes. With
    --json, print the summary as a JSON array of one object per planner, category and
    dimension (the lines of summary.csv; category "all" and dims 0 pool them).
    """
    from ..bench.runner import PlannerSpec, run_suite, selected
    from ..bench.store import Store
    from ..bench.summary import summarize, summary_csv, summary_markdown
    from ..planners.base import PLANNERS

    spec = _spec(suite, seed, vehicle, current)
    ids = _ids(episodes, categories, dims)
    names = _csv_list(planners, "planners")
    for n in names:
        PLANNERS.get(n)
    specs = [PlannerSpec(n) for n in names]
    if scheduler is not None and dask_local:
        raise ScenarioError("scheduler: give --scheduler or --dask-local, not both")
    t0 = time.perf_counter()
    with Store(db) as store:
        with counting_progress(f"bench {spec.version}") as progress:
            configs = run_suite(spec, ids, specs, store, workers=workers, scheduler=scheduler,
                                dask_local=dask_local, progress=progress)
        rows = selected(store, spec, ids, configs)
    cells = summarize(rows)
    cells = {k: cells[k] for k in sorted(cells, key=lambda k: names.index(k[0]))}  # as named
    out.mkdir(parents=True, exist_ok=True)
    (out / "summary.csv").write_text(summary_csv(cells))
    title = (f"{spec.version}, seed family {spec.seed}, {episodes} episodes per category and "
             f"dimension, vehicle {spec.vehicle}")
    (out / "summary.md").write_text(summary_markdown(cells, title=title))
    written = ["summary.csv", "summary.md"]
    if not no_plots:
        from . import shell

        pics = shell._picture("the pictures", lambda: shell._viz("bench").save_bench_plots(
            cells, rows, out))
        written += [p.name for p in pics]
    if as_json:
        _echo_json(cells_json(cells))
        return
    typer.echo(f"{len(rows)} episodes ({len(ids)} x {len(names)} planners) in "
               f"{_fmt_time(time.perf_counter() - t0)} -> {out}/: {', '.join(written)}")


def cells_json(cells: dict[Any, Any]) -> list[dict[str, Any]]:
    """The summary's cells as plain dicts, in the order of summary.csv."""
    import csv
    import dataclasses
    import io

    from ..bench.summary import summary_csv

    order = [(r["planner"], r["category"], int(r["dims"]))
             for r in csv.DictReader(io.StringIO(summary_csv(cells)))]
    return [dataclasses.asdict(cells[k]) for k in order]


@bench_app.command("export")
@_guard
def export(
    out: Annotated[Path, typer.Option(help="Directory for the scenario files.")],
    suite: Suite = "standard",
    episodes: Episodes = 10,
    categories: Categories = None,
    dims: Dims = "3,2",
    seed: Seed = 0,
    vehicle: Vehicle = "kinematic",
    current: Current = None,
    planner: Annotated[str, typer.Option(help="The planner the files name.")] = "hybrid",
    as_json: JsonOption = False,
) -> None:
    """Write the suite's episodes as scenario files (<episode id>.yaml), runnable with
    `fluidnav run`. With --json, print a JSON array of {episode, category, dims, file,
    witness} instead of the summary line."""
    from ..bench.standard import episodes as gen

    spec = _spec(suite, seed, vehicle, current)
    ids = _ids(episodes, categories, dims)
    out.mkdir(parents=True, exist_ok=True)
    listed = []
    for ep in gen(spec, ids):
        _write(out / f"{ep.id}.yaml", ep.data, {"name": planner}, ep.data["seed"])
        listed.append({"episode": ep.id, "category": ep.category, "dims": ep.dims,
                       "file": str(out / f"{ep.id}.yaml"), "witness": ep.witness.label,
                       "witness_clearance_m": ep.witness.clearance_m})
    if as_json:
        _echo_json(listed)
        return
    typer.echo(f"wrote {len(ids)} scenario files of {spec.version} (seed family {spec.seed}) "
               f"to {out}/")


def _write(path: Path, data: dict[str, Any], planner: dict[str, Any], seed: int) -> None:
    import copy

    from ..scenarios import as_run_dict, dump_yaml, scenario_from_data

    d = copy.deepcopy(data)
    d["planner"] = {**d.get("planner", {}), **planner}
    loaded = scenario_from_data(d)
    path.write_text(dump_yaml(as_run_dict(loaded.model, seed=seed)))


@bench_app.command("failures")
@_guard
def failures(
    db: Annotated[Path, typer.Option(help="A results database written by `bench run`.")],
    out: Annotated[Path, typer.Option(help="Directory for the reproducing scenario files.")],
    suite: Suite = "standard",
    seed: Seed = 0,
    vehicle: Vehicle = "kinematic",
    current: Current = None,
    planners: Annotated[str | None, typer.Option(help="Comma-separated planners [default: "
                                                 "all].", show_default=False)] = None,
    as_json: JsonOption = False,
) -> None:
    """Write every episode that did not reach its goal as one scenario file
    (<planner>-<episode id>.yaml) that `fluidnav run` reproduces: the scene, the planner with
    its options, the seed. With --json, print a JSON array of {planner, episode, status,
    file} instead of the summary line."""
    from ..bench.standard import episode, parse_id
    from ..bench.store import Store

    if not db.exists():
        raise ScenarioError(f"{db}: no such results database")
    spec = _spec(suite, seed, vehicle, current)
    want = set(_csv_list(planners, "planners")) if planners else None
    out.mkdir(parents=True, exist_ok=True)
    listed: list[dict[str, Any]] = []
    with Store(db) as store:
        for row in store.rows(spec.version, planners=want):
            if row.status == "reached":
                continue
            settings = store.config(row.key.config) or {}
            if settings.get("seed_family", spec.seed) != spec.seed:
                continue
            cat, d, index = parse_id(row.key.episode)
            ep = episode(spec, cat, d, index)
            options = _options(settings)
            section: dict[str, Any] = {"name": row.key.planner}
            if options:
                section["options"] = options
            path = out / f"{row.key.planner}-{row.key.episode}.yaml"
            _write(path, ep.data, section, row.key.seed)
            listed.append({"planner": row.key.planner, "episode": row.key.episode,
                           "status": row.status, "file": str(path)})
    n = len(listed)
    if as_json:
        _echo_json(listed)
        return
    typer.echo(f"wrote {n} failed episode{'' if n == 1 else 's'} to {out}/")


def _options(settings: dict[str, Any]) -> dict[str, Any]:
    """The planner options a configuration ran with, as file keys (none when defaults)."""
    return dict(settings.get("options_file", {}))
