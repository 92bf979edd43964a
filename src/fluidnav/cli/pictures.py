"""The commands that draw a finished run or a scenario: plot, animate, field, report."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Annotated, Any

import typer

from . import shell
from .shell import CliError, RunDirArg, ScenarioArg, _guard, app

__all__ = ["plot", "animate", "field", "report"]


def _load_run(directory: Path) -> Any:
    from ..runs import load_run

    return load_run(directory)


def _run_dir(directory: Path) -> Path:
    if not directory.is_dir():
        raise CliError(f"{directory}: no such directory")
    for name in ("trajectory.csv", "scenario.yaml"):
        if not (directory / name).is_file():
            raise CliError(f"{directory}: not a run directory (no {name}); write one with "
                           "`fluidnav run`")
    return directory


_PLANE = re.compile(r"^\s*([xyz])\s*=\s*([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)\s*$")


def _plane(text: str) -> str:
    m = _PLANE.match(text)
    if not m or not math.isfinite(float(m.group(2))):
        raise CliError(f"--plane: must look like z=10, x=5 or y=0, got {text!r}")
    return f"{m.group(1)}={m.group(2)}"


@app.command()
@_guard
def plot(directory: RunDirArg) -> None:
    """Redraw trajectory.png of a finished run from its files."""
    from ..runs import record_outputs

    d = _run_dir(directory)
    with shell.progress("drawing trajectory.png", total=0):
        result = _load_run(d)
        path = Path(shell._viz("plots").save_trajectory_png(result, d / "trajectory.png"))
    record_outputs(d, [path])
    typer.echo(f"wrote {path}")


@app.command()
@_guard
def animate(
    directory: RunDirArg,
    mp4: Annotated[
        bool | None,
        typer.Option("--mp4/--no-mp4", help="Also write animation.mp4 [default: when "
                     "imageio-ffmpeg is installed].", show_default=False),
    ] = None,
) -> None:
    """Write animation.gif (and animation.mp4) of a finished run."""
    from ..runs import record_outputs

    d = _run_dir(directory)
    with shell.progress("drawing the animation") as prog:
        result = _load_run(d)
        paths = [Path(p) for p in shell._viz("animate").animate_run(result, d, mp4=mp4,
                                                                   progress=prog)]
    record_outputs(d, paths)
    for p in paths:
        typer.echo(f"wrote {p}")


@app.command()
@_guard
def field(
    scenario: ScenarioArg,
    plane: Annotated[
        str, typer.Option(help="The slice: z=<depth>, x=<north> or y=<east>, m (2-D: ignored).")
    ] = "z=10",
    time_s: Annotated[float, typer.Option("--time-s", help="Time of the slice, s.")] = 0.0,
    out: Annotated[Path, typer.Option("--out", "-o", help="The PNG to write.")] = Path(
        "field.png"
    ),
) -> None:
    """Draw the flow field in a plane.

    Streamlines of the interfered flow in a plane through the scene, with the obstacle
    sections, start and goal (2-D scenes ignore --plane).
    """
    from ..scenarios.load import load_scenario

    plane_spec = _plane(plane)
    if not (math.isfinite(time_s) and time_s >= 0.0):
        raise CliError(f"--time-s: must be a finite number >= 0, got {time_s}")
    loaded = load_scenario(scenario)
    with shell.progress(f"drawing the flow of {loaded.name}", total=0):
        path = shell._viz("field").save_field_png(loaded.scenario, plane_spec, time_s=time_s,
                                                  path=out)
    typer.echo(f"wrote {path}")


@app.command()
@_guard
def report(directory: RunDirArg) -> None:
    """Write report.html of a finished run (opens with no network)."""
    from ..runs import record_outputs

    d = _run_dir(directory)
    with shell.progress("writing report.html", total=0):
        path = Path(shell._viz("report").write_report(d))
    record_outputs(d, [path])
    typer.echo(f"wrote {path}")


