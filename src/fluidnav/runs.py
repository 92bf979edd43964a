"""The run directory, in one place: what ``fluidnav run`` writes and what it reads back.

A run directory holds ``trajectory.csv`` (one row per step, :data:`TRAJECTORY_COLUMNS` then the
vehicle model's own columns), ``guidance.csv`` (the guidance point while evading),
``obstacles.csv`` (the moving obstacles' centres at every step, the static ones' once),
``metrics.json``, ``scenario.yaml`` (the scenario as run), with the sonar ``tracks.csv`` and
``returns.csv`` (:data:`TRACK_COLUMNS`, :data:`RETURN_COLUMNS`), and the pictures, plus
the marker :data:`MARKER`, which lists the files fluidnav wrote there. The marker is what lets
``fluidnav demo`` re-run into its own directory: a directory is replaced only when everything in
it is listed in its marker, and never when it holds anything fluidnav did not write.

:func:`write_run` writes one; :func:`load_run` rebuilds the
:class:`~fluidnav.sim.result.EpisodeResult` from it (a missing or malformed file is an
:class:`~fluidnav.errors.OutputError` whose one-line message names the file, and the line and
column where it can).

Examples
--------
>>> import tempfile, pathlib
>>> from fluidnav.scenarios import as_run_dict, load_scenario
>>> from fluidnav.sim.episode import run_episode
>>> loaded = load_scenario("sphere")
>>> result = run_episode(loaded.scenario)
>>> d = pathlib.Path(tempfile.mkdtemp()) / "run"
>>> [p.name for p in write_run(result, as_run_dict(loaded.model), d)]
['trajectory.csv', 'guidance.csv', 'obstacles.csv', 'metrics.json', 'scenario.yaml']
>>> back = load_run(d)
>>> back.status, bool(np.allclose(back.position, result.position, rtol=1e-11, atol=0))
('reached', True)

Every number is written at 12 significant digits (:mod:`fluidnav.numbers`), so the files hold
``1.5``, not ``1.5000000000000002``.
"""

from __future__ import annotations

import csv
import io
import json
import math
import shutil
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .errors import FluidnavError, OutputError, ScenarioError
from .numbers import clean_float, number_rows, number_text, number_texts
from .outdir import (  # noqa: F401  (re-exported: the run directory in one place)
    MARKER,
    _atomic_write,
    _read_marker,
    _write_marker,
    check_out_dir,
    is_bag,
    record_outputs,
    written_by_fluidnav,
)
from .scenarios.dump import dump_yaml
from .sensing.record import RETURN_COLUMNS, SENSING_FILES, TRACK_COLUMNS, load_record, sensing_texts
from .sim.result import MODES, EpisodeResult
from .sim.world import obstacle_tracks

if TYPE_CHECKING:  # pragma: no cover
    from .sim.config import Scenario

__all__ = [
    "MARKER",
    "RUN_FILES",
    "TRAJECTORY_COLUMNS",
    "GUIDANCE_COLUMNS",
    "SENSING_FILES",
    "TRACK_COLUMNS",
    "RETURN_COLUMNS",
    "OBSTACLE_COLUMNS",
    "trajectory_csv",
    "guidance_csv",
    "obstacles_csv",
    "write_trajectory",
    "check_out_dir",
    "write_run",
    "record_outputs",
    "metrics_json",
    "jsonable",
    "written_by_fluidnav",
    "is_bag",
    "load_run",
    "read_metrics",
]

TRAJECTORY_COLUMNS = (
    "t_s", "x_m", "y_m", "z_m", "psi_deg", "theta_deg", "r_dps", "q_dps", "speed_mps", "mode",
    "clearance_m", "envelope_clearance_m",
)
"""The columns every ``trajectory.csv`` starts with; a vehicle model adds its own after them."""

GUIDANCE_COLUMNS = ("t_s", "target_x_m", "target_y_m", "target_z_m", "threat")

OBSTACLE_COLUMNS = ("t_s", "obstacle", "x_m", "y_m", "z_m")
"""The columns of ``obstacles.csv``: an obstacle's centre (NED) at a time."""


# -- writing the trajectory ---------------------------------------------------------------------


def _csv_text(header: Iterable[str], columns: list[list[str]]) -> str:
    """CSV text of a header and columns of cells (each column a list of strings)."""
    return _csv_rows(header, list(map(",".join, zip(*columns, strict=True))), columns)


def _csv_rows(header: Iterable[str], rows: list[str],
              columns: Sequence[Sequence[Any]]) -> str:
    """CSV text of a header and ``rows``, the cells of ``columns`` joined by commas (what
    :func:`~fluidnav.numbers.number_rows` gives)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(tuple(header))
    body = "\n".join(rows) + "\n" if rows else ""
    # the csv module quotes only a cell holding a comma, a quote or a line break (or the lone
    # cell of a row): where the counts show none, the plain join is its text, much faster
    if (len(columns) > 1 and body.count(",") == len(rows) * (len(columns) - 1)
            and body.count("\n") == len(rows) and '"' not in body and "\r" not in body):
        return buf.getvalue() + body
    w.writerows(zip(*(number_texts(c) if not isinstance(c, list) else c for c in columns),
                    strict=True))
    return buf.getvalue()


def trajectory_csv(result: EpisodeResult) -> str:
    """The trajectory as CSV text (``TRAJECTORY_COLUMNS``), deterministic to the bit; every
    number at :data:`~fluidnav.numbers.SIGNIFICANT_DIGITS` significant digits."""
    extra = list(result.extra)
    z = result.position[:, 2] if result.dims == 3 else np.zeros(len(result))
    deg = np.degrees
    cols: list[Any] = [
        result.t, result.position[:, 0], result.position[:, 1], z, deg(result.psi),
        deg(result.theta), deg(result.r), deg(result.q), result.speed,
        [str(m) for m in result.mode], result.clearance,
        result.envelope_clearance if result.envelope_clearance is not None
        else np.full(len(result), np.nan),
    ]
    cols.extend(result.extra[c] for c in extra)
    return _csv_rows(TRAJECTORY_COLUMNS + tuple(extra), number_rows(cols), cols)


def guidance_csv(result: EpisodeResult) -> str:
    """Guidance targets while evading (``GUIDANCE_COLUMNS``), one row per evading sample."""
    ids = [o.id or f"obstacle{k}" for k, o in enumerate(result.scenario.obstacles)]
    rows = np.flatnonzero(result.threat >= 0)
    target = result.target[rows]
    cols = [number_texts(result.t[rows])]
    cols += [number_texts(target[:, i]) for i in range(result.dims)]
    if result.dims == 2:
        cols.append(number_texts(np.zeros(len(rows))))
    cols.append([ids[int(k)] for k in result.threat[rows]])
    return _csv_text(GUIDANCE_COLUMNS, cols)


def _cell(text: str) -> str:
    """One CSV cell, quoted as the csv module would when it needs to be."""
    if any(c in text for c in ',"\r\n'):
        return '"' + text.replace('"', '""') + '"'
    return text


def obstacles_csv(result: EpisodeResult) -> str:
    """Where the obstacles are (``OBSTACLE_COLUMNS``): a moving obstacle at every sample while
    it exists, a static one once, at the first sample it exists (it stays there).

    Rows in time order, and at one time in the scenario's order; ``obstacle`` is the id
    (``obstacle<k>`` for one without); ``z_m`` is 0 in 2-D. (A static obstacle at every
    sample would make the file of a 300 s run among 20 obstacles 2.5 MB, mostly repeats.)
    """
    sc = result.scenario
    centers, exists = obstacle_tracks(sc.obstacles, sc.dims, result.t)
    times = number_texts(result.t)
    pad = ["0.0"] if sc.dims == 2 else []
    samples: list[np.ndarray] = []  # each row's sample, obstacle and text after the time
    which: list[np.ndarray] = []
    texts: list[str] = []
    for k, o in enumerate(sc.obstacles):
        when = np.flatnonzero(exists[k])
        if not when.size:
            continue
        name = _cell(o.id or f"obstacle{k}")
        if o.is_moving:
            texts += number_rows([[name] * when.size,
                                  *(centers[k, when, i] for i in range(sc.dims)),
                                  *([c] * when.size for c in pad)])
        else:
            cells = [number_text(float(x)) for x in centers[k, 0]]
            texts.append(",".join((name, *cells, *pad)))
            when = when[:1]
        samples.append(when)
        which.append(np.full(when.size, k))
    if not texts:
        return ",".join(OBSTACLE_COLUMNS) + "\n"
    sample = np.concatenate(samples)
    order = np.lexsort((np.concatenate(which), sample))  # by sample, then obstacle: no ties
    body = "".join([f"{times[j]},{texts[i]}\n"
                    for i, j in zip(order.tolist(), sample[order].tolist(), strict=True)])
    return ",".join(OBSTACLE_COLUMNS) + "\n" + body


def _obstacle_ids(scenario: Scenario) -> list[str]:
    return [o.id or f"obstacle{k}" for k, o in enumerate(scenario.obstacles)]


def write_trajectory(result: EpisodeResult, directory: str | Path) -> None:
    """Write ``trajectory.csv`` and ``guidance.csv`` into ``directory``."""
    directory = Path(directory)
    (directory / "trajectory.csv").write_text(trajectory_csv(result))
    (directory / "guidance.csv").write_text(guidance_csv(result))


# -- the directory ------------------------------------------------------------------------------


RUN_FILES = ("trajectory.csv", "guidance.csv", "obstacles.csv", "metrics.json", "scenario.yaml")
"""What :func:`write_run` writes (besides the marker)."""


def jsonable(value: Any) -> Any:
    """``value`` with numpy scalars and arrays as Python numbers and lists, floats at 12
    significant digits (:func:`~fluidnav.numbers.clean_float`) and non-finite floats as
    ``None``."""
    if isinstance(value, Mapping):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return jsonable(value.tolist())
    if hasattr(value, "item") and callable(value.item) and getattr(value, "ndim", 1) == 0:
        value = value.item()
    if isinstance(value, float):
        return clean_float(value) if math.isfinite(value) else None
    return value


def metrics_json(metrics: Mapping[str, Any]) -> str:
    """Metrics as JSON text: sorted keys, indent 2, numbers at 12 significant digits,
    ``inf``/``NaN`` as ``null``."""
    return json.dumps(jsonable(metrics), sort_keys=True, indent=2, allow_nan=False) + "\n"


def write_run(
    result: EpisodeResult,
    run_dict: Mapping[str, Any],
    out_dir: str | Path,
    *,
    force: bool = False,
    replace_own: bool = False,
    metrics: Mapping[str, Any] | None = None,
) -> list[Path]:
    """Write a run directory.

    Parameters
    ----------
    result : EpisodeResult
    run_dict : mapping
        The scenario as run (:func:`fluidnav.scenarios.as_run_dict`), written as
        ``scenario.yaml``.
    out_dir : str or Path
        Created when missing (with its parents).
    force, replace_own : bool
        See :func:`check_out_dir`. Files a previous fluidnav run listed in the marker are
        removed first, so no stale picture survives.
    metrics : mapping, optional
        Already computed :func:`fluidnav.metrics.episode_metrics`; computed when None.

    Returns
    -------
    list of Path
        The files written, in :data:`RUN_FILES` order, then :data:`SENSING_FILES` when the
        sensor recorded its perception.

    Raises
    ------
    OutputError
        See :func:`check_out_dir`; or the files cannot be written.
    """
    d = check_out_dir(out_dir, force=force, replace_own=replace_own)
    if metrics is None:
        from .metrics import episode_metrics

        metrics = episode_metrics(result)
    texts = {
        "trajectory.csv": trajectory_csv(result),
        "guidance.csv": guidance_csv(result),
        "obstacles.csv": obstacles_csv(result),
        "metrics.json": metrics_json(metrics),
        "scenario.yaml": dump_yaml(dict(run_dict)),
    }
    texts |= sensing_texts(result.sensing, _obstacle_ids(result.scenario), result.dims)
    try:
        d.mkdir(parents=True, exist_ok=True)
        old = _read_marker(d)
        for name in old or ():
            stale = d / name
            if stale.is_file() and name not in texts:
                stale.unlink()
            elif is_bag(stale):  # an exported ROS 2 bag of the earlier run
                shutil.rmtree(stale)
        paths = []
        for name, text in texts.items():
            _atomic_write(d / name, text)
            paths.append(d / name)
        _write_marker(d, texts)
    except OSError as exc:
        raise OutputError(f"{d}: cannot write the run: {exc.strerror or exc}") from None
    return paths


# -- reading it back -----------------------------------------------------------------------------


_STATUSES = ("reached", "collided", "stalled", "timeout")


def _read_csv(path: Path, columns: tuple[str, ...],
              more: bool = False) -> tuple[tuple[str, ...], list[list[str]]]:
    """The header and rows of a CSV file whose header is ``columns`` (followed by others when
    ``more``)."""
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise OutputError(f"{path}: not found (is this a run directory?)") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise OutputError(f"{path}: cannot be read ({exc.__class__.__name__})") from None
    rows = list(csv.reader(text.splitlines()))
    if not any(rows):
        raise OutputError(f"{path}: empty file, expected a header {','.join(columns)}")
    header = tuple(c.strip() for c in rows[0])
    if header[: len(columns)] != columns or (len(header) > len(columns) and not more):
        got = ",".join(rows[0])[:120]
        raise OutputError(f"{path}: line 1: expected the header {','.join(columns)}"
                          f"{',...' if more else ''}, got {got!r}")
    body = rows[1:]
    for i, row in enumerate(body, start=2):
        if len(row) != len(header):
            raise OutputError(f"{path}: line {i}: expected {len(header)} values, got {len(row)}")
    return header, body


def _floats(path: Path, rows: list[list[str]], columns: tuple[str, ...], names: tuple[str, ...],
            *, allow_inf: bool = False, allow_nan: bool = False) -> dict[str, np.ndarray]:
    """The named columns as float arrays (finite unless ``allow_inf``; NaN when
    ``allow_nan``)."""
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
            if (math.isnan(x) and not allow_nan) or (math.isinf(x) and not allow_inf):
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
    root = Path(run_dir)
    if not root.is_dir():
        raise OutputError(f"{root}: not a run directory (no such directory)")
    if scenario is None:
        scenario = _load_scenario(root / "scenario.yaml")
    tpath = root / "trajectory.csv"
    header, rows = _read_csv(tpath, TRAJECTORY_COLUMNS, more=True)
    if not rows:
        raise OutputError(f"{tpath}: no samples after the header")
    clear_cols = ("clearance_m", "envelope_clearance_m")
    num = [c for c in TRAJECTORY_COLUMNS if c not in ("mode", *clear_cols)]
    cols = _floats(tpath, rows, TRAJECTORY_COLUMNS, tuple(num))
    cols.update(_floats(tpath, rows, TRAJECTORY_COLUMNS, clear_cols[:1], allow_inf=True))
    cols.update(_floats(tpath, rows, TRAJECTORY_COLUMNS, clear_cols[1:], allow_inf=True,
                        allow_nan=True))
    own = header[len(TRAJECTORY_COLUMNS):]
    extra = _floats(tpath, rows, header, own, allow_inf=True) if own else {}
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
        _, grows = _read_csv(gpath, GUIDANCE_COLUMNS)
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
        envelope_clearance=cols["envelope_clearance_m"],
        nearest=np.full(n, -1, dtype=np.int64),
        target=target,
        threat=threat,
        planning_s=np.full(n, np.nan),
        extra=extra,
        sensing=load_record(root, _obstacle_ids(scenario), scenario.dims),
    )


def _load_scenario(path: Path) -> Scenario:
    """``scenario.yaml`` of a run, through the scenario loader."""
    if not path.exists():
        raise OutputError(f"{path}: not found (is this a run directory?)")
    try:
        from .scenarios.load import load_scenario
    except ImportError as exc:  # pragma: no cover - the loader ships with the package
        raise FluidnavError(f"cannot read {path}: the scenario loader is missing ({exc})") from None
    try:
        return load_scenario(path).scenario
    except ScenarioError as exc:
        if str(path) in str(exc) or path.name in str(exc):
            raise
        raise ScenarioError(f"{path}: {exc}") from None
