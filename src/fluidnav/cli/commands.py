"""The commands that run scenarios and list what there is: run, demo, validate, schema,
scenarios, planners, compare."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Annotated, Any

import typer

from ..errors import FluidnavError, OutputError, ScenarioError
from . import shell
from .shell import EXIT_BAD_INPUT, ScenarioArg, _err, _guard, app

__all__ = ["run", "demo", "validate", "schema", "scenarios", "planners", "compare",
           "compile_kernels"]


def _fmt(value: Any, spec: str, unit: str) -> str:
    if isinstance(value, int | float) and math.isfinite(value):
        return f"{value:{spec}} {unit}"
    return "n/a"


def _summary(name: str, metrics: dict[str, Any], out_dir: Path) -> str:
    return (
        f"{name}: {metrics.get('status')} at t = {_fmt(metrics.get('time_s'), '.1f', 's')}, "
        f"path {_fmt(metrics.get('path_length_m'), '.1f', 'm')}, "
        f"min clearance {_fmt(metrics.get('min_clearance_m'), '.2f', 'm')} -> {out_dir}"
    )


def _run(
    source: str,
    out: Path | None,
    seed: int | None,
    *,
    force: bool,
    replace_own: bool,
    plot: bool,
    animate: bool,
) -> tuple[Any, Path, list[Path]]:
    """Load, check the output directory, simulate, write; returns (loaded, dir, files)."""
    from ..runs import check_out_dir, record_outputs, write_run
    from ..scenarios import as_run_dict, load_scenario

    loaded = load_scenario(source)
    out_dir = out if out is not None else Path("out") / loaded.name
    check_out_dir(out_dir, force=force, replace_own=replace_own)
    used_seed = loaded.scenario.seed if seed is None else seed
    scenario = dataclasses.replace(loaded.scenario, seed=used_seed)
    run_episode = shell._runner()
    with shell.progress(f"simulating {loaded.name}", total=scenario.t_max_s,
                        unit="s") as prog:
        result = run_episode(scenario, seed=used_seed, progress=prog)
        from ..metrics import episode_metrics

        prog.phase("writing the run directory")
        metrics = episode_metrics(result)
        files = write_run(
            result, as_run_dict(loaded.model, seed=used_seed), out_dir, force=force,
            replace_own=replace_own, metrics=metrics,
        )
        pictures: list[Path] = []
        if plot:
            prog.phase("drawing trajectory.png")
            pictures += shell._picture("trajectory.png", lambda: shell._viz(
                "plots").save_trajectory_png(result, out_dir / "trajectory.png"))
        if animate:
            prog.phase("drawing the animation", total=1.0)
            pictures += shell._picture("the animation", lambda: shell._viz(
                "animate").animate_run(result, out_dir, progress=prog))
    record_outputs(out_dir, pictures)
    typer.echo(_summary(loaded.name, metrics, out_dir))
    return loaded, out_dir, files + pictures


@app.command()
@_guard
def run(
    scenario: ScenarioArg,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="Output directory [default: out/<name>].",
                     show_default=False),
    ] = None,
    seed: Annotated[
        int | None,
        typer.Option(help="Seed of the run (overrides the scenario's).", min=0, max=2**63 - 1,
                     show_default=False),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Write into a non-empty directory.")] = (
        False
    ),
    animate: Annotated[
        bool, typer.Option("--animate", help="Also write animation.gif (and .mp4 with [viz]).")
    ] = False,
    no_plot: Annotated[bool, typer.Option("--no-plot", help="Do not draw trajectory.png.")] = (
        False
    ),
) -> None:
    """Run a scenario and write its results.

    Writes trajectory.csv, guidance.csv, obstacles.csv, metrics.json, scenario.yaml (as run,
    every default filled in) and trajectory.png into the output directory, and prints a summary
    line. Exit 0 when the episode ran, whatever its status; 2 on bad input.
    """
    _run(scenario, out, seed, force=force, replace_own=False, plot=not no_plot, animate=animate)


@app.command()
@_guard
def validate(
    files: Annotated[
        list[str],
        typer.Argument(help="Scenario files (YAML or JSON) or built-in names.",
                       show_default=False),
    ],
) -> None:
    """Check scenario files.

    Prints 'ok: <name> (<n> obstacles)' for each good file, followed by a 'note:' line for each
    gap between two obstacles that the vehicle cannot pass or the planner will not, and one
    'error:' line for each bad one (exit 2): a goal or waypoint inside a planning envelope is
    an error.
    """
    from ..scenarios.checks import gap_notes
    from ..scenarios.load import load_scenario

    failed = False
    for source in files:
        try:
            loaded = load_scenario(source)
        except FluidnavError as exc:
            _err(str(exc))
            failed = True
            continue
        n = len(loaded.scenario.obstacles)
        typer.echo(f"ok: {loaded.name} ({n} obstacle{'' if n == 1 else 's'})")
        for note in gap_notes(loaded.scenario):
            typer.echo(f"note: {note}")
    if failed:
        raise typer.Exit(EXIT_BAD_INPUT)


@app.command()
@_guard
def schema() -> None:
    """Print the JSON Schema of scenario files."""
    import json

    from ..scenarios.schema import json_schema

    typer.echo(json.dumps(json_schema(), indent=2))


JsonOption = Annotated[
    bool, typer.Option("--json", help="Print JSON instead (for programs: jq, pandas).")
]


def _echo_json(value: Any) -> None:
    """``value`` as indented JSON on stdout: numbers at 12 significant digits, non-finite ones
    as null (:func:`fluidnav.runs.jsonable`)."""
    import json

    from ..runs import jsonable

    typer.echo(json.dumps(jsonable(value), indent=2, allow_nan=False))


@app.command()
@_guard
def scenarios(as_json: JsonOption = False) -> None:
    """List the built-in scenarios, one line each.

    With --json, a JSON array of {name, description, dims, obstacles, moving_obstacles}.
    """
    from ..scenarios.load import builtin_descriptions

    rows = builtin_descriptions()
    if as_json:
        from ..scenarios.load import load_builtin

        out = []
        for name, description in rows:
            sc = load_builtin(name).scenario
            out.append({"name": name, "description": description, "dims": sc.dims,
                        "obstacles": len(sc.obstacles),
                        "moving_obstacles": sum(o.is_moving for o in sc.obstacles)})
        _echo_json(out)
        return
    width = max((len(n) for n, _ in rows), default=0)
    for name, description in rows:
        typer.echo(f"{name:<{width}}  {description}")


@app.command()
@_guard
def planners() -> None:
    """List every registered planner, one line each (built-in or the plugin providing it)."""
    from ..planners.base import PLANNERS

    names = PLANNERS.names()
    width = max((len(n) for n in names), default=0)
    for name in names:
        cls = PLANNERS.get(name)
        doc = (cls.__doc__ or "").strip().splitlines()
        origin = PLANNERS.origin(name)
        where = "" if origin == "built-in" else f" [{origin}]"
        typer.echo(f"{name:<{width}}  {doc[0] if doc else ''}{where}")


def _compare_rows(scenes: list[tuple[str, Any]], methods: list[str],
                  workers: int) -> list[dict[str, Any]]:
    """:func:`fluidnav.bench.suite.compare`, one episode at a time, with a progress bar."""
    from ..bench.suite import compare as run_compare
    from ..bench.suite import run_one

    run_compare([], methods)  # checks the method names
    jobs = [(name, sc, m) for name, sc in scenes for m in methods]
    rows: list[dict[str, Any]] = []
    with shell.progress("running the episodes", total=len(jobs), unit="episodes") as prog:
        if workers <= 1 or len(jobs) <= 1:
            for job in jobs:
                rows.append(run_one(job))
                prog.advance()
            return rows
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(max_workers=workers) as pool:
            for row in pool.map(run_one, jobs):
                rows.append(row)
                prog.advance()
    return rows


@app.command()
@_guard
def compare(
    names: Annotated[
        list[str] | None,
        typer.Argument(help="Scenario files or built-in names [default: every built-in].",
                       show_default=False),
    ] = None,
    methods: Annotated[
        str, typer.Option(help="Comma-separated methods: ifds (fixed coefficients), ifds+rolling, "
                     "hybrid, or any registered planner (`fluidnav planners`).")
    ] = "ifds,ifds+rolling,hybrid",
    workers: Annotated[int, typer.Option(help="Local processes.", min=1, max=64)] = 2,
    markdown: Annotated[
        Path | None,
        typer.Option("--markdown", help="Also write the table to this file (refuses to "
                     "overwrite one unless --force).", show_default=False),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite the --markdown file.")] = (
        False
    ),
    encounters: Annotated[
        int, typer.Option("--encounters", help="Instead of named scenarios, this many random "
                          "encounters with 1 to 5 moving obstacles (each slower than the "
                          "vehicle, seen >= 40 m away); prints one summary row per method.",
                          min=0, max=1_000_000)
    ] = 0,
    seed: Annotated[int, typer.Option(help="Seed of the random encounters.")] = 7,
    dims: Annotated[int, typer.Option(help="2 or 3: the random encounters in the plane or "
                                      "in 3-D.", min=2, max=3)] = 3,
    rocks: Annotated[int, typer.Option(help="Static obstacles (rocks and pillars) along the "
                                       "track of each random encounter.", min=0, max=100)] = 0,
    as_json: Annotated[bool, typer.Option("--json", help="Print every run as JSON instead of "
                                          "the table: one object per scenario and method, with "
                                          "every metric of metrics.json.")] = False,
) -> None:
    """Run scenarios with several methods and print a Markdown table of the results.

    ifds: the flow with fixed coefficients; ifds+rolling: with the rolling optimiser;
    hybrid: with the collision-cone layer too (the default method). With --json, a JSON array
    of one object per scenario (an encounter is named seed/index) and method: scenario,
    method, every metric of metrics.json, yaw_rate_limit_dps and pitch_rate_limit_dps (null in
    2-D).
    """
    from ..bench.suite import markdown_table, summary_table
    from ..scenarios.generate import moving_encounters
    from ..scenarios.load import builtin_names, load_scenario

    wanted = [m.strip() for m in methods.split(",") if m.strip()]
    if markdown is not None and markdown.exists() and not force:
        raise OutputError(f"{markdown}: exists; use --force to overwrite it")
    if encounters and names:
        raise ScenarioError(f"names: give scenario names or --encounters, not both (got "
                            f"{len(names)} names and --encounters {encounters})")
    if encounters:
        scenes = [(f"{seed}/{i}", sc) for i, sc in
                  enumerate(moving_encounters(seed, encounters, dims=dims, rocks=rocks))]
        rows = _compare_rows(scenes, wanted, workers)
        table = summary_table(rows)
    else:
        loaded = [load_scenario(n) for n in (names or builtin_names())]
        rows = _compare_rows([(ld.name, ld.scenario) for ld in loaded], wanted, workers)
        table = markdown_table(rows)
    if as_json:
        _echo_json(rows)
    else:
        typer.echo(table, nl=False)
    if markdown is not None:
        markdown.write_text(table)


@app.command()
@_guard
def demo(
    out: Annotated[Path, typer.Option("--out", "-o", help="Output directory.")] = Path("out/demo"),
    animate: Annotated[bool, typer.Option("--animate", help="Also write the animation.")] = False,
) -> None:
    """Run the demo scenario with every picture.

    Runs the default built-in into out/demo (replacing an earlier demo there, never a directory
    fluidnav did not write) and draws trajectory.png and a flow-field slice field.png.
    """
    from ..runs import record_outputs
    from ..scenarios.load import DEFAULT_SCENARIO

    loaded, out_dir, files = _run(
        DEFAULT_SCENARIO, out, None, force=False, replace_own=True, plot=True, animate=animate
    )
    sc = loaded.scenario
    plane = f"z={sc.start[2]:g}" if sc.dims == 3 else "z=0"
    with shell.progress("drawing field.png", total=0):
        field = shell._picture("field.png", lambda: shell._viz("field").save_field_png(
            sc, plane, time_s=0.0, path=out_dir / "field.png"))
    record_outputs(out_dir, field)
    names = ", ".join(p.name for p in files + field)
    typer.echo(f"wrote {out_dir}/: {names}")




@app.command(name="compile")
@_guard
def compile_kernels() -> None:
    """Compile the numba kernels now, as the first run would, so that later runs start at once.

    They are cached beside the package (or in numba's user cache folder, or NUMBA_CACHE_DIR).
    `make` runs this after installing.
    """
    import os
    import time

    from .. import warmup

    t0 = time.perf_counter()
    with shell.progress("compiling the kernels", total=len(warmup.WORKLOADS),
                        unit="workloads", notice=False) as prog:
        warmup.compile_kernels(progress=prog)
    n = prog.compiled.count if prog.compiled is not None else 0
    where = os.environ.get("NUMBA_CACHE_DIR") or "beside the package (or numba's user cache)"
    typer.echo(f"compiled {n} kernel{'' if n == 1 else 's'} in {time.perf_counter() - t0:.0f} s"
               f" ({'all were cached already; ' if n == 0 else ''}cache: {where})")
