"""Read a finished run back from its directory, to redraw it (``fluidnav plot DIR``).

A run directory holds ``trajectory.csv``, ``guidance.csv``, ``metrics.json`` and
``scenario.yaml`` (see :meth:`fluidnav.sim.result.EpisodeResult.write`). :func:`load_run`
rebuilds the :class:`~fluidnav.sim.result.EpisodeResult` from them; a missing or malformed file
is a :class:`~fluidnav.errors.OutputError` with a one-line message that names the file, and the
line and column where it can.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ..errors import FluidnavError, OutputError, ScenarioError

if TYPE_CHECKING:  # pragma: no cover
    from ..sim.config import Scenario
    from ..sim.result import EpisodeResult

__all__ = ["load_run", "read_metrics"]

_STATUSES = ("reached", "collided", "timeout")


def _read_csv(path: Path, columns: tuple[str, ...]) -> list[list[str]]:
    """Rows of a CSV file whose header is exactly ``columns``."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise OutputError(f"{path}: not found (is this a run directory?)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise OutputError(f"{path}: cannot be read ({exc.__class__.__name__})") from None
    rows = list(csv.reader(text.splitlines()))
    if not any(rows):
        raise OutputError(f"{path}: empty file, expected a header {','.join(columns)}")
    if tuple(c.strip() for c in rows[0]) != columns:
        got = ",".join(rows[0])[:120]
        raise OutputError(f"{path}: line 1: expected the header {','.join(columns)}, got {got!r}")
    body = rows[1:]
    for i, row in enumerate(body, start=2):
        if len(row) != len(columns):
            raise OutputError(f"{path}: line {i}: expected {len(columns)} values, got {len(row)}")
    return body


def _floats(path: Path, rows: list[list[str]], columns: tuple[str, ...], names: tuple[str, ...],
            *, allow_inf: bool = False) -> dict[str, np.ndarray]:
    """The named columns as float arrays (finite unless ``allow_inf``)."""
    out = {}
    for name in names:
        j = columns.index(name)
        col = np.empty(len(rows))
        for i, row in enumerate(rows):
            try:
                x = float(row[j])
            except ValueError:
                raise OutputError(
                    f"{path}: line {i + 2}: column {name}: expected a number, got {row[j]!r}"
                ) from None
            if math.isnan(x) or (math.isinf(x) and not allow_inf):
                raise OutputError(
                    f"{path}: line {i + 2}: column {name}: expected a finite number, got {row[j]!r}"
                )
            col[i] = x
        out[name] = col
    return out


def read_metrics(run_dir: str | Path) -> dict[str, Any]:
    """``metrics.json`` of a run directory as a dict (an error if missing or not an object)."""
    path = Path(run_dir) / "metrics.json"
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise OutputError(f"{path}: not found (is this a run directory?)") from None
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else exc.__class__.__name__
        raise OutputError(f"{path}: not valid JSON ({msg})") from None
    if not isinstance(data, dict):
        raise OutputError(f"{path}: expected a JSON object, got {type(data).__name__}")
    return data


def _status(run_dir: Path, clearance: np.ndarray, last: np.ndarray, scenario: Scenario) -> str:
    """The run's status: from ``metrics.json`` when present, else from the trajectory."""
    if (run_dir / "metrics.json").exists():
        status = read_metrics(run_dir).get("status")
        if status not in _STATUSES:
            raise OutputError(f"{run_dir / 'metrics.json'}: status: expected one of "
                              f"{', '.join(_STATUSES)}, got {status!r}")
        return str(status)
    if clearance.size and float(clearance[-1]) < 0.0:
        return "collided"
    goal = np.asarray(scenario.goal, dtype=np.float64)
    if float(np.linalg.norm(last - goal)) < scenario.goal_tolerance_m:
        return "reached"
    return "timeout"


def load_run(run_dir: str | Path, *, scenario: Scenario | None = None) -> EpisodeResult:
    """Rebuild the result of a run from the files in its directory.

    Parameters
    ----------
    run_dir : str or Path
        A directory written by ``fluidnav run``.
    scenario : Scenario, optional
        Use this scenario instead of reading ``scenario.yaml``.

    Returns
    -------
    EpisodeResult
        Angles back in radians and rates in rad/s; ``target`` is NaN and ``threat`` -1 outside
        the ``guidance.csv`` rows (threat names become indices in ``scenario.obstacles``). Not
        in the files: ``nearest`` (-1) and ``planning_s`` (NaN). The status comes from
        ``metrics.json`` (or, without it, from the trajectory's end).

    Raises
    ------
    OutputError
        A file is missing or malformed (the message names it, and the line and column).
    ScenarioError
        ``scenario.yaml`` is not a valid scenario.
    """
    from ..sim.result import GUIDANCE_COLUMNS, MODES, TRAJECTORY_COLUMNS, EpisodeResult

    root = Path(run_dir)
    if not root.is_dir():
        raise OutputError(f"{root}: not a run directory (no such directory)")
    if scenario is None:
        scenario = _load_scenario(root / "scenario.yaml")
    tpath = root / "trajectory.csv"
    rows = _read_csv(tpath, TRAJECTORY_COLUMNS)
    if not rows:
        raise OutputError(f"{tpath}: no samples after the header")
    num = [c for c in TRAJECTORY_COLUMNS if c not in ("mode", "clearance_m")]
    cols = _floats(tpath, rows, TRAJECTORY_COLUMNS, tuple(num))
    cols.update(_floats(tpath, rows, TRAJECTORY_COLUMNS, ("clearance_m",), allow_inf=True))
    jm = TRAJECTORY_COLUMNS.index("mode")
    modes = [row[jm] for row in rows]
    for i, m in enumerate(modes):
        if m not in MODES:
            raise OutputError(f"{tpath}: line {i + 2}: column mode: expected one of "
                              f"{', '.join(MODES)}, got {m!r}")
    t = cols["t_s"]
    if np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 3
        raise OutputError(f"{tpath}: line {i}: column t_s: times must increase")
    d = scenario.dims
    names = ("x_m", "y_m", "z_m")[:d]
    position = np.stack([cols[c] for c in names], axis=-1)
    n = len(t)
    target = np.full((n, d), np.nan)
    threat = np.full(n, -1, dtype=np.int64)
    gpath = root / "guidance.csv"
    if gpath.exists():
        grows = _read_csv(gpath, GUIDANCE_COLUMNS)
        gnum = _floats(gpath, grows, GUIDANCE_COLUMNS,
                       ("t_s", "target_x_m", "target_y_m", "target_z_m"))
        ids = [o.id or f"obstacle{k}" for k, o in enumerate(scenario.obstacles)]
        index = {name: k for k, name in enumerate(ids)}
        jt = GUIDANCE_COLUMNS.index("threat")
        tg = gnum["t_s"]
        where = np.clip(np.searchsorted(t, tg), 0, n - 1)
        for i, row in enumerate(grows):
            j = int(where[i])
            if j > 0 and abs(t[j - 1] - tg[i]) < abs(t[j] - tg[i]):
                j -= 1
            if abs(t[j] - tg[i]) > 1e-9 * max(1.0, abs(tg[i])):
                raise OutputError(f"{gpath}: line {i + 2}: column t_s: {row[0]} is not a time "
                                  f"of {tpath.name}")
            name = row[jt]
            if name not in index:
                raise OutputError(f"{gpath}: line {i + 2}: column threat: no obstacle "
                                  f"{name!r} in the scenario")
            threat[j] = index[name]
            tx = (gnum["target_x_m"][i], gnum["target_y_m"][i], gnum["target_z_m"][i])
            target[j] = tx[:d]
    clearance = cols["clearance_m"]
    status = _status(root, clearance, position[-1], scenario)
    return EpisodeResult(
        scenario=scenario,
        status=status,  # type: ignore[arg-type]
        t=t,
        position=position,
        psi=np.radians(cols["psi_deg"]),
        theta=np.radians(cols["theta_deg"]),
        r=np.radians(cols["r_dps"]),
        q=np.radians(cols["q_dps"]),
        speed=cols["speed_mps"],
        mode=np.asarray(modes, dtype=str),
        clearance=clearance,
        nearest=np.full(n, -1, dtype=np.int64),
        target=target,
        threat=threat,
        planning_s=np.full(n, np.nan),
    )


def _load_scenario(path: Path) -> Scenario:
    """``scenario.yaml`` of a run, through the scenario loader."""
    if not path.exists():
        raise OutputError(f"{path}: not found (is this a run directory?)")
    try:
        from ..scenarios.load import load_scenario
    except ImportError as exc:  # pragma: no cover - the loader ships with the package
        raise FluidnavError(f"cannot read {path}: the scenario loader is missing ({exc})") from None
    try:
        return load_scenario(path).scenario
    except ScenarioError as exc:
        if str(path) in str(exc) or path.name in str(exc):
            raise
        raise ScenarioError(f"{path}: {exc}") from None
