"""What the sonar's perception recorded over an episode: its tracks and some of its returns.

One row per confirmed track per ping: the track, whether it was reported moving, its estimated
position and the velocity the planner was given, the standard deviations of its estimate, its
planning margin, and the obstacle it came from with where that obstacle truly was (the truth,
for the record and the pictures: the perception never reads it). The returns of one ping a
second (world frame, each with its obstacle, -1 for clutter) are kept for the pictures.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import OutputError
from ..geometry import FloatArray

__all__ = [
    "SensingRecord",
    "RecordBuilder",
    "RETURNS_EVERY_S",
    "MAX_RETURNS_PER_PING",
    "TRACK_COLUMNS",
    "RETURN_COLUMNS",
    "tracks_csv",
    "returns_csv",
    "read_record",
    "SENSING_FILES",
    "sensing_texts",
    "load_record",
]

SENSING_FILES = ("tracks.csv", "returns.csv")
"""What a run directory adds when the sensor recorded its perception."""

RETURNS_EVERY_S = 1.0
"""The returns of one ping in this many seconds are recorded, s."""

MAX_RETURNS_PER_PING = 500
"""At most this many returns of a recorded ping are kept (evenly)."""

TRACK_COLUMNS = (
    "t_s", "track", "state", "x_m", "y_m", "z_m", "vx_mps", "vy_mps", "vz_mps",
    "sigma_position_m", "sigma_velocity_mps", "margin_m", "obstacle", "true_x_m", "true_y_m",
    "true_z_m", "true_vx_mps", "true_vy_mps", "true_vz_mps", "half_x_m", "half_y_m",
    "half_z_m", "yaw_deg", "seen",
)
"""``tracks.csv``: a row per confirmed track per ping; ``state`` is ``moving`` or ``static``;
the velocity is the one the planner was given; ``obstacle`` the id of the obstacle most of the
track's returns came from (empty: clutter), whose true centre and velocity follow (empty
without one); then the envelope fitted to the track's returns (before it is grown by the
vehicle's radius, safety margin and planning margin), about the estimated position: a static
track's box, half-widths along its axes turned by ``yaw_deg`` from north, a moving one's sphere
(its radius three times, yaw 0); ``seen`` is 1 when the ping had returns of it (0: the track
coasted). 2-D runs write ``z`` columns of zeros."""

_OLD_TRACK_COLUMNS = TRACK_COLUMNS[:-5]
"""The header of a ``tracks.csv`` written before the envelope's columns (read with NaN)."""

RETURN_COLUMNS = ("t_s", "x_m", "y_m", "z_m", "obstacle")
"""``returns.csv``: the returns of a ping a second (world frame; ``obstacle`` empty: clutter)."""


@dataclass(frozen=True, slots=True, kw_only=True)
class SensingRecord:
    """The perception's record of an episode (``m`` track rows, ``r`` returns).

    Attributes
    ----------
    t : (m,) s
    track : (m,) int, the track's number
    moving : (m,) bool, reported moving (else at rest)
    position : (m, D) m, the estimated position (a resting track: its box's centre)
    velocity : (m, D) m/s, the velocity the planner was given (zero at rest)
    sigma_position, sigma_velocity : (m,) m and m/s, square roots of the traces of the
        position and velocity blocks of the constant-velocity filter's covariance
    margin : (m,) m, the planning margin (zero at rest)
    obstacle : (m,) int, the obstacle (index in the scenario) most of its returns came from,
        -1: clutter
    true_position, true_velocity : (m, D), that obstacle's centre and velocity (NaN for -1)
    half : (m, D) m, the fitted envelope's half-widths about ``position`` (NaN when unknown)
    yaw : (m,) rad, the turn of a static track's box
    seen : (m,) bool, the ping had returns of the track (else it coasted)
    return_t : (r,) s
    return_position : (r, D) m, world frame
    return_obstacle : (r,) int, -1: clutter
    """

    t: FloatArray
    track: np.ndarray
    moving: np.ndarray
    position: FloatArray
    velocity: FloatArray
    sigma_position: FloatArray
    sigma_velocity: FloatArray
    margin: FloatArray
    obstacle: np.ndarray
    true_position: FloatArray
    true_velocity: FloatArray
    return_t: FloatArray
    return_position: FloatArray
    return_obstacle: np.ndarray
    half: FloatArray | None = None
    yaw: FloatArray | None = None
    seen: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.t.shape[0])

    @property
    def dims(self) -> int:
        """2 or 3."""
        return int(self.position.shape[1])

    def velocity_error(self) -> FloatArray:
        """``|velocity - true_velocity|`` of every row (NaN where there is no truth), m/s."""
        return np.linalg.norm(self.velocity - self.true_velocity, axis=1)


class RecordBuilder:
    """Collects the rows of a :class:`SensingRecord`, ping by ping (no array grown in place:
    one small array per ping, stacked once at the end)."""

    def __init__(self, dims: int) -> None:
        self.dims = dims
        self.parts: list[tuple[np.ndarray, ...]] = []
        self.returns: list[tuple[np.ndarray, ...]] = []
        self.next_returns = -np.inf

    def add_tracks(self, t: float, track: np.ndarray, moving: np.ndarray, position: FloatArray,
                   velocity: FloatArray, sigma_p: FloatArray, sigma_v: FloatArray,
                   margin: FloatArray, obstacle: np.ndarray, true_position: FloatArray,
                   true_velocity: FloatArray, half: FloatArray, yaw: FloatArray,
                   seen: np.ndarray) -> None:
        """The rows of one ping."""
        if len(track):
            self.parts.append((np.full(len(track), t), track, moving, position, velocity,
                               sigma_p, sigma_v, margin, obstacle, true_position,
                               true_velocity, half, yaw, seen))

    def wants_returns(self, t: float) -> bool:
        """Whether the returns of a ping at ``t`` are to be kept."""
        return t >= self.next_returns - 1e-9

    def add_returns(self, t: float, position: FloatArray, obstacle: np.ndarray) -> None:
        """The returns of a ping at ``t`` (thinned to :data:`MAX_RETURNS_PER_PING`)."""
        self.next_returns = t + RETURNS_EVERY_S
        n = len(obstacle)
        if n > MAX_RETURNS_PER_PING:
            keep = np.linspace(0, n - 1, MAX_RETURNS_PER_PING).astype(np.int64)
            position, obstacle = position[keep], obstacle[keep]
        self.returns.append((np.full(len(obstacle), t), position, obstacle))

    def build(self) -> SensingRecord:
        """The record of everything added."""
        d = self.dims
        cols: list[np.ndarray] = []
        shapes = [(), (), (), (d,), (d,), (), (), (), (), (d,), (d,), (d,), (), ()]
        kinds = [float, np.int64, bool, float, float, float, float, float, np.int64, float,
                 float, float, float, bool]
        for i, (shape, kind) in enumerate(zip(shapes, kinds, strict=True)):
            if self.parts:
                cols.append(np.concatenate([p[i] for p in self.parts]).astype(kind))
            else:
                cols.append(np.zeros((0, *shape), dtype=kind))
        if self.returns:
            rt = np.concatenate([r[0] for r in self.returns])
            rp = np.concatenate([r[1] for r in self.returns]).astype(float)
            ro = np.concatenate([r[2] for r in self.returns]).astype(np.int64)
        else:
            rt, rp, ro = np.zeros(0), np.zeros((0, d)), np.zeros(0, dtype=np.int64)
        return SensingRecord(
            t=cols[0], track=cols[1], moving=cols[2], position=cols[3], velocity=cols[4],
            sigma_position=cols[5], sigma_velocity=cols[6], margin=cols[7], obstacle=cols[8],
            true_position=cols[9], true_velocity=cols[10], return_t=rt, return_position=rp,
            return_obstacle=ro, half=cols[11], yaw=cols[12], seen=cols[13],
        )


# -- the files ----------------------------------------------------------------------------


def _fmt(values: np.ndarray, spec: str) -> np.ndarray:
    """Numbers as text, NaN as an empty field (vectorised)."""
    v = np.asarray(values, dtype=np.float64)
    ok = np.isfinite(v)
    return np.where(ok, np.char.mod(spec, np.where(ok, v, 0.0)), "")


def _xyz(a: np.ndarray) -> list[np.ndarray]:
    """Three columns of an (n, D) array (z zero in 2-D)."""
    cols = [a[:, i] for i in range(a.shape[1])]
    return cols + [np.zeros(a.shape[0])] * (3 - len(cols))


def _text(header: tuple[str, ...], cols: list[np.ndarray]) -> str:
    lines = [",".join(header)]
    if cols and len(cols[0]):
        table = np.stack([np.asarray(c, dtype=str) for c in cols], axis=1)
        lines += [",".join(row) for row in table.tolist()]
    return "\n".join(lines) + "\n"


def _names(ids: list[str]) -> np.ndarray:
    """Obstacle ids by index, with '' for -1 (the last entry)."""
    return np.array(list(ids) + [""], dtype=object)


def tracks_csv(record: SensingRecord | None, ids: list[str], dims: int) -> str:
    """``tracks.csv`` of a record (:data:`TRACK_COLUMNS`; ``ids`` name the obstacles by
    index); the header alone for None.

    Examples
    --------
    >>> rec = RecordBuilder(2).build()
    >>> tracks_csv(rec, [], 2).startswith("t_s,track,state,x_m")
    True
    """
    if record is None or not len(record):
        return ",".join(TRACK_COLUMNS) + "\n"
    f = "%.4f"
    cols = [_fmt(record.t, "%.2f"), record.track.astype(str),
            np.where(record.moving, "moving", "static")]
    cols += [_fmt(c, f) for c in _xyz(record.position) + _xyz(record.velocity)]
    cols += [_fmt(record.sigma_position, f), _fmt(record.sigma_velocity, f),
             _fmt(record.margin, f), _names(ids)[record.obstacle].astype(str)]
    cols += [_fmt(c, f) for c in _xyz(record.true_position) + _xyz(record.true_velocity)]
    n = len(record)
    half = record.half if record.half is not None else np.full((n, dims), np.nan)
    yaw = record.yaw if record.yaw is not None else np.full(n, np.nan)
    seen = record.seen if record.seen is not None else np.ones(n, dtype=bool)
    cols += [_fmt(c, f) for c in _xyz(half)] + [_fmt(np.degrees(yaw), "%.2f"),
                                                 seen.astype(np.int64).astype(str)]
    return _text(TRACK_COLUMNS, cols)


def returns_csv(record: SensingRecord | None, ids: list[str], dims: int) -> str:
    """``returns.csv`` of a record (:data:`RETURN_COLUMNS`); the header alone for None."""
    if record is None or not len(record.return_t):
        return ",".join(RETURN_COLUMNS) + "\n"
    cols = [_fmt(record.return_t, "%.2f")]
    cols += [_fmt(c, "%.3f") for c in _xyz(record.return_position)]
    cols.append(_names(ids)[record.return_obstacle].astype(str))
    return _text(RETURN_COLUMNS, cols)


def _table(text: str, header: tuple[str, ...], where: str) -> list[list[str]]:
    lines = text.splitlines()
    if not lines or tuple(c.strip() for c in lines[0].split(",")) != header:
        got = lines[0][:120] if lines else ""
        raise OutputError(f"{where}: line 1: expected the header {','.join(header)}, got "
                          f"{got!r}")
    rows = [line.split(",") for line in lines[1:] if line]
    for i, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise OutputError(f"{where}: line {i}: expected {len(header)} values, got "
                              f"{len(row)}")
    return rows


def _column(rows: list[list[str]], j: int, name: str, where: str, *,
            empty: bool = False) -> FloatArray:
    out = np.empty(len(rows))
    for i, row in enumerate(rows):
        text = row[j]
        if empty and text == "":
            out[i] = np.nan
            continue
        try:
            out[i] = float(text)
        except ValueError:
            raise OutputError(f"{where}: line {i + 2}: column {name}: expected a number, got "
                              f"{text!r}") from None
        if not np.isfinite(out[i]):
            raise OutputError(f"{where}: line {i + 2}: column {name}: expected a finite "
                              f"number, got {text!r}")
    return out


def _obstacles(rows: list[list[str]], j: int, ids: list[str], where: str) -> np.ndarray:
    index = {name: k for k, name in enumerate(ids)}
    out = np.empty(len(rows), dtype=np.int64)
    for i, row in enumerate(rows):
        if row[j] and row[j] not in index:
            raise OutputError(f"{where}: line {i + 2}: column obstacle: no obstacle "
                              f"{row[j]!r} in the scenario")
        out[i] = index.get(row[j], -1)
    return out


def read_record(tracks_text: str, returns_text: str | None, ids: list[str], dims: int,
                where: tuple[str, str] = ("tracks.csv", "returns.csv")) -> SensingRecord:
    """A record from the texts of ``tracks.csv`` and ``returns.csv`` (None: no returns).

    Raises
    ------
    OutputError
        A malformed file; the message names it, the line and the column.
    """
    first = tracks_text.split("\n", 1)[0].strip().split(",")
    header = _OLD_TRACK_COLUMNS if tuple(first) == _OLD_TRACK_COLUMNS else TRACK_COLUMNS
    rows = _table(tracks_text, header, where[0])
    col = {c: j for j, c in enumerate(header)}

    def num(name: str, empty: bool = False) -> FloatArray:
        return _column(rows, col[name], name, where[0], empty=empty)

    def vec(names: tuple[str, ...], empty: bool = False) -> FloatArray:
        return np.stack([num(c, empty) for c in names[:dims]], axis=-1) if rows else (
            np.zeros((0, dims)))

    for i, row in enumerate(rows):
        if row[col["state"]] not in ("moving", "static"):
            raise OutputError(f"{where[0]}: line {i + 2}: column state: expected moving or "
                              f"static, got {row[col['state']]!r}")
    rt, rp, ro = np.zeros(0), np.zeros((0, dims)), np.zeros(0, dtype=np.int64)
    if returns_text is not None:
        rrows = _table(returns_text, RETURN_COLUMNS, where[1])
        if rrows:
            rt = _column(rrows, 0, "t_s", where[1])
            rp = np.stack([_column(rrows, 1 + i, c, where[1])
                           for i, c in enumerate(("x_m", "y_m", "z_m")[:dims])], axis=-1)
            ro = _obstacles(rrows, 4, ids, where[1])
    return SensingRecord(
        t=num("t_s"), track=num("track").astype(np.int64),
        moving=np.array([r[col["state"]] == "moving" for r in rows], dtype=bool),
        position=vec(("x_m", "y_m", "z_m")), velocity=vec(("vx_mps", "vy_mps", "vz_mps")),
        sigma_position=num("sigma_position_m"), sigma_velocity=num("sigma_velocity_mps"),
        margin=num("margin_m"), obstacle=_obstacles(rows, col["obstacle"], ids, where[0]),
        true_position=vec(("true_x_m", "true_y_m", "true_z_m"), True),
        true_velocity=vec(("true_vx_mps", "true_vy_mps", "true_vz_mps"), True),
        return_t=rt, return_position=rp, return_obstacle=ro,
        half=vec(("half_x_m", "half_y_m", "half_z_m"), True) if "yaw_deg" in col else None,
        yaw=np.radians(num("yaw_deg", True)) if "yaw_deg" in col else None,
        seen=num("seen").astype(bool) if "seen" in col else None,
    )


def sensing_texts(record: SensingRecord | None, ids: list[str], dims: int) -> dict[str, str]:
    """The files of :data:`SENSING_FILES` by name (none for None: the ideal sensor)."""
    if record is None:
        return {}
    return {"tracks.csv": tracks_csv(record, ids, dims),
            "returns.csv": returns_csv(record, ids, dims)}


def load_record(root: Path, ids: list[str], dims: int) -> SensingRecord | None:
    """The record in the run directory ``root`` (None without ``tracks.csv``).

    Raises
    ------
    OutputError
        A file cannot be read or is malformed.
    """
    paths = [root / name for name in SENSING_FILES]
    if not paths[0].exists():
        return None
    texts: list[str | None] = []
    for path in paths:
        try:
            texts.append(path.read_text(encoding="utf-8") if path.exists() else None)
        except (OSError, UnicodeDecodeError) as exc:
            raise OutputError(f"{path}: cannot be read ({exc.__class__.__name__})") from None
    return read_record(texts[0] or "", texts[1], ids, dims, (str(paths[0]), str(paths[1])))
