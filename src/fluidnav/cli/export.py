"""The commands that write a finished run in other tools' formats: ``fluidnav export ros2``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from .shell import CliError, RunDirArg, _guard, app

__all__ = ["export_app", "ros2"]

export_app = typer.Typer(
    help="Write a finished run in another tool's format (ros2: a ROS 2 bag for RViz and "
    "Foxglove).", no_args_is_help=True,
)
app.add_typer(export_app, name="export")


@export_app.command()
@_guard
def ros2(
    directory: RunDirArg,
    out: Annotated[
        Path | None,
        typer.Option("--out", "-o", help="The bag directory [default: DIRECTORY/rosbag].",
                     show_default=False),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing bag.")] = False,
) -> None:
    """Write the run as a ROS 2 bag (MCAP): pose, path, odometry, TF, obstacles, mode.

    Frames follow REP 103/105 (map in ENU, base_link in FLU); stamps are the simulation's time
    from 0. Needs pip install 'fluidnav[ros2]' (rosbags; no ROS installation). Open the .mcap
    in Foxglove, or play it with `ros2 bag play FILE.mcap --clock`.
    """
    if not directory.is_dir():
        raise CliError(f"{directory}: no such directory")
    try:
        from ..export.ros2 import export_run
    except ModuleNotFoundError as exc:  # pragma: no cover - ships with the package
        raise CliError(f"export ros2 is not available ({exc.name} is missing)") from None
    mcap = export_run(directory, out, force=force)
    size = mcap.stat().st_size
    typer.echo(f"wrote {mcap} ({size / 1e6:.2f} MB)")
