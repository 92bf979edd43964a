"""A run as a ROS 2 bag (MCAP), for RViz, Foxglove and any ROS 2 tool; no ROS needed.

``fluidnav export ros2 RUN_DIR`` (or :func:`export_run`) writes the rosbag2 directory
``RUN_DIR/rosbag/`` (``rosbag.mcap`` and ``metadata.yaml``). Frames follow REP 103/105: the
world frame ``map`` is ENU and the body frame ``base_link`` FLU, converted from fluidnav's NED
and FRD by :mod:`fluidnav.export.frames`. Time stamps are the simulation's time from 0 (play
the bag with ``--clock`` and ``use_sim_time``).

- ``/tf`` (``tf2_msgs/msg/TFMessage``): map -> base_link, every sample;
- ``/fluidnav/pose`` (``geometry_msgs/msg/PoseStamped``): every sample;
- ``/fluidnav/odom`` (``nav_msgs/msg/Odometry``): every sample, the twist in base_link;
- ``/fluidnav/mode`` (``std_msgs/msg/String``): ``track``, ``evade`` or ``recover``, every
  sample;
- ``/fluidnav/path`` (``nav_msgs/msg/Path``): the whole track, once at t = 0;
- ``/fluidnav/obstacles`` (``visualization_msgs/msg/MarkerArray``): the static obstacles, at
  t = 0 and whenever one appears;
- ``/fluidnav/obstacles/moving`` (``visualization_msgs/msg/MarkerArray``): the moving
  obstacles and the vehicle (a sphere of its diameter), every sample.

The path and the static obstacles are offered "latched" (transient local), so a viewer that
starts late still gets them; each MarkerArray starts with a DELETEALL and holds every marker
of its topic, so a viewer that seeks shows exactly what exists then. Each obstacle is drawn as
its solid (a sphere or ellipsoid as SPHERE, a cylinder as CYLINDER, a cuboid as CUBE, a cone
and a superquadric as TRIANGLE_LIST meshes; in 2-D the shapes stand 1 m tall about z = 0),
with its id as a TEXT_VIEW_FACING label.

Written with ``rosbags`` (``pip install 'fluidnav[ros2]'``): pure Python, it carries the
standard message definitions of every ROS 2 distribution (the types used here have the same
definition and hash from Humble to Kilted), serialises CDR, and writes the rosbag2 metadata
that ``ros2 bag`` wants beside the MCAP. The ``mcap`` package alone would have needed the
definitions of every message and the CDR encoding written here by hand.
"""

from __future__ import annotations

import math
import shutil
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import FluidnavError, OutputError
from ..geometry import FloatArray
from ..obstacles import Obstacle
from ..sim.result import EpisodeResult
from ..sim.world import obstacle_tracks
from .frames import (
    NED_TO_ENU,
    base_link_quaternion,
    body_rates,
    body_velocity,
    enu,
    matrix_quaternion,
)

__all__ = ["TOPICS", "MAP_FRAME", "BODY_FRAME", "BAG_DIR", "write_bag", "export_run",
           "obstacle_marker_shape"]

MAP_FRAME, BODY_FRAME = "map", "base_link"
BAG_DIR = "rosbag"
"""Name of the bag directory :func:`export_run` writes into the run directory."""

TOPICS = {
    "/tf": "tf2_msgs/msg/TFMessage",
    "/fluidnav/pose": "geometry_msgs/msg/PoseStamped",
    "/fluidnav/odom": "nav_msgs/msg/Odometry",
    "/fluidnav/mode": "std_msgs/msg/String",
    "/fluidnav/path": "nav_msgs/msg/Path",
    "/fluidnav/obstacles": "visualization_msgs/msg/MarkerArray",
    "/fluidnav/obstacles/moving": "visualization_msgs/msg/MarkerArray",
}
"""Topic -> message type of every topic :func:`write_bag` writes."""

_LATCHED = ("/fluidnav/path", "/fluidnav/obstacles")
_STATIC_RGBA = (0.55, 0.6, 0.68, 0.85)
_MOVING_RGBA = (0.95, 0.55, 0.15, 0.9)
_VEHICLE_RGBA = (0.1, 0.45, 0.95, 1.0)
_PLANAR_HEIGHT_M = 1.0
SPHERE, CYLINDER, CUBE, TRIANGLE_LIST, TEXT = 2, 3, 1, 11, 9


def _rosbags() -> Any:
    try:
        import rosbags.rosbag2 as rosbag2
        import rosbags.typesys as typesys
    except ModuleNotFoundError:
        raise FluidnavError("export ros2 needs the package rosbags: pip install "
                            "'fluidnav[ros2]'") from None
    return rosbag2, typesys


# -- obstacle shapes ------------------------------------------------------------------------------


def _ring(n: int) -> FloatArray:
    u = np.linspace(0.0, 2.0 * math.pi, n + 1)[:-1]
    return np.stack([np.cos(u), np.sin(u)], axis=-1)


def _cone_mesh(radius: float, height: float, n: int = 32) -> FloatArray:
    """Triangles of a cone, base circle at z = 0, apex at z = -height (obstacle frame)."""
    rim = np.concatenate([radius * _ring(n), np.zeros((n, 1))], axis=1)
    nxt = np.roll(rim, -1, axis=0)
    apex = np.broadcast_to([0.0, 0.0, -height], rim.shape)
    centre = np.zeros_like(rim)
    return np.concatenate([np.stack([apex, rim, nxt], axis=1),
                           np.stack([centre, nxt, rim], axis=1)]).reshape(-1, 3)


def _spow(x: FloatArray, p: FloatArray) -> FloatArray:
    return np.sign(x) * np.abs(x) ** p


def _superquadric_mesh(axes: FloatArray, exps: FloatArray, n_u: int = 24,
                       n_v: int = 12) -> FloatArray:
    """Triangles of the superquadric surface (obstacle frame): the unit sphere's grid mapped
    by ``X_i = s_i sign(w_i) |w_i|^(1/e_i)``, which lies on ``Gamma = 1``."""
    u = np.linspace(-math.pi, math.pi, n_u + 1)
    v = np.linspace(-math.pi / 2, math.pi / 2, n_v + 1)
    uu, vv = np.meshgrid(u, v)
    w = np.stack([np.cos(vv) * np.cos(uu), np.cos(vv) * np.sin(uu), np.sin(vv)], axis=-1)
    g = axes * _spow(w, 1.0 / exps)
    a, b, c, d = g[:-1, :-1], g[:-1, 1:], g[1:, 1:], g[1:, :-1]
    return np.concatenate([np.stack([a, b, c], axis=-2).reshape(-1, 3, 3),
                           np.stack([a, c, d], axis=-2).reshape(-1, 3, 3)]).reshape(-1, 3)


def _prism_mesh(outline: FloatArray, height: float) -> FloatArray:
    """Triangles of a prism over a closed convex 2-D outline, z in [-height/2, height/2]."""
    h = 0.5 * height
    lo = np.concatenate([outline, np.full((len(outline), 1), -h)], axis=1)
    hi = lo + [0.0, 0.0, 2.0 * h]
    nlo, nhi = np.roll(lo, -1, axis=0), np.roll(hi, -1, axis=0)
    mid_lo, mid_hi = np.broadcast_to([0.0, 0.0, -h], lo.shape), np.broadcast_to([0, 0, h],
                                                                                  lo.shape)
    return np.concatenate([
        np.stack([mid_hi, hi, nhi], axis=1), np.stack([mid_lo, nlo, lo], axis=1),
        np.stack([lo, nlo, nhi], axis=1), np.stack([lo, nhi, hi], axis=1),
    ]).reshape(-1, 3)


def obstacle_marker_shape(o: Obstacle) -> tuple[int, tuple[float, float, float], FloatArray]:
    """How an obstacle's solid is drawn: ``(marker type, scale, triangle points)``.

    The scale and points are in the obstacle's own frame (the marker's pose carries the
    orientation): SPHERE (sphere, ellipsoid, circle, ellipse) and CUBE (cuboid, rectangle)
    scaled to the solid, CYLINDER (cylinder) of its radius and height, and TRIANGLE_LIST
    meshes (cone, superquadric, superellipse; points ``(m, 3)``, empty otherwise). In 2-D the
    solid stands ``1 m`` tall.

    Examples
    --------
    >>> from fluidnav.obstacles import cone, cylinder, sphere
    >>> obstacle_marker_shape(sphere((0, 0, 5), 2.0))[:2]
    (2, (4.0, 4.0, 4.0))
    >>> obstacle_marker_shape(cylinder((0, 0, 5), 1.5, 30.0))[:2]
    (3, (3.0, 3.0, 30.0))
    >>> kind, _, points = obstacle_marker_shape(cone((0, 0, 50), 10.0, 20.0))
    >>> kind, points.shape, float(points[:, 2].min())  # the apex 20 m up (-z, obstacle frame)
    (11, (192, 3), -20.0)
    """
    solid = dict(o.solid)
    none = np.zeros((0, 3))
    h2 = _PLANAR_HEIGHT_M
    if o.shape in ("sphere", "circle"):
        d = 2.0 * float(solid.get("radius_m", o.semi_axes[0]))
        return (CYLINDER, (d, d, h2), none) if o.dim == 2 else (SPHERE, (d, d, d), none)
    if o.shape in ("ellipsoid", "ellipse"):
        a = [2.0 * float(x) for x in solid.get("semi_axes_m", o.semi_axes)]
        if o.dim == 2:
            return CYLINDER, (a[0], a[1], h2), none
        return SPHERE, (a[0], a[1], a[2]), none
    if o.shape in ("cuboid", "rectangle"):
        e = [2.0 * float(x) for x in solid["half_extents_m"]]
        return CUBE, (e[0], e[1], e[2] if o.dim == 3 else h2), none
    if o.shape == "cylinder":
        d = 2.0 * float(solid["radius_m"])
        return CYLINDER, (d, d, float(solid["height_m"])), none
    if o.shape == "cone":
        return TRIANGLE_LIST, (1.0, 1.0, 1.0), _cone_mesh(float(solid["radius_m"]),
                                                          float(solid["height_m"]))
    axes, exps = np.asarray(o.semi_axes), np.asarray(o.exponents)
    if o.dim == 2:
        ring = _ring(48)
        return TRIANGLE_LIST, (1.0, 1.0, 1.0), _prism_mesh(axes * _spow(ring, 1.0 / exps), h2)
    return TRIANGLE_LIST, (1.0, 1.0, 1.0), _superquadric_mesh(axes, exps)


def _obstacle_rotation(o: Obstacle) -> FloatArray:
    """The obstacle frame's axes in ENU, (3, 3) (a proper rotation)."""
    rot = np.eye(3)
    rot[: o.dim, : o.dim] = o.rotation
    return NED_TO_ENU @ rot


# -- messages ----------------------------------------------------------------------------------


class _Messages:
    """Builds the messages of one bag from the typestore's classes."""

    def __init__(self, typestore: Any) -> None:
        self.store = typestore
        self.T = T = typestore.types
        self.Header, self.Time = T["std_msgs/msg/Header"], T["builtin_interfaces/msg/Time"]
        self.Pose, self.Point = T["geometry_msgs/msg/Pose"], T["geometry_msgs/msg/Point"]
        self.Quat, self.Vec = T["geometry_msgs/msg/Quaternion"], T["geometry_msgs/msg/Vector3"]
        self.Color = T["std_msgs/msg/ColorRGBA"]
        self.Marker = T["visualization_msgs/msg/Marker"]
        self.MarkerArray = T["visualization_msgs/msg/MarkerArray"]
        self.zero_cov = np.zeros(36)

    def header(self, stamp_ns: int, frame: str = MAP_FRAME) -> Any:
        return self.Header(stamp=self.Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9),
                           frame_id=frame)

    def pose(self, p: Sequence[float] | FloatArray, q: Sequence[float] | FloatArray) -> Any:
        return self.Pose(position=self.Point(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                         orientation=self.Quat(x=float(q[0]), y=float(q[1]), z=float(q[2]),
                                               w=float(q[3])))

    def marker(self, stamp_ns: int, ns: str, mid: int, kind: int, pose: Any,
               scale: tuple[float, float, float], rgba: tuple[float, ...], *,
               points: FloatArray | None = None, text: str = "", action: int = 0) -> Any:
        T = self.T
        pts = [] if points is None else [self.Point(x=float(a), y=float(b), z=float(c))
                                         for a, b, c in points.tolist()]
        return self.Marker(
            header=self.header(stamp_ns), ns=ns, id=mid, type=kind, action=action, pose=pose,
            scale=self.Vec(x=scale[0], y=scale[1], z=scale[2]), color=self.Color(*rgba),
            lifetime=T["builtin_interfaces/msg/Duration"](sec=0, nanosec=0), frame_locked=False,
            points=pts, colors=[], texture_resource="",
            texture=T["sensor_msgs/msg/CompressedImage"](header=self.header(0, ""), format="",
                                                         data=np.zeros(0, np.uint8)),
            uv_coordinates=[], text=text, mesh_resource="",
            mesh_file=T["visualization_msgs/msg/MeshFile"](filename="",
                                                           data=np.zeros(0, np.uint8)),
            mesh_use_embedded_materials=False,
        )

    def obstacle_markers(self, stamp_ns: int, ns: str, k: int, o: Obstacle, center: FloatArray,
                         rgba: tuple[float, ...]) -> list[Any]:
        """The solid of obstacle ``k`` at ``center`` (NED), and its label."""
        kind, scale, points = obstacle_marker_shape(o)
        p = enu(center)
        solid = self.marker(stamp_ns, ns, k, kind, self.pose(p, matrix_quaternion(
            _obstacle_rotation(o))), scale, rgba, points=points)
        up = p + [0.0, 0.0, (o.bounding_radius if o.dim == 3 else _PLANAR_HEIGHT_M) + 1.0]
        label = self.marker(stamp_ns, f"{ns}/labels", k, TEXT, self.pose(up, [0, 0, 0, 1.0]),
                            (0.0, 0.0, 2.0), (1.0, 1.0, 1.0, 1.0), text=o.id or f"obstacle{k}")
        return [solid, label]

    def delete_all(self, stamp_ns: int) -> Any:
        return self.marker(stamp_ns, "", 0, 0, self.pose([0, 0, 0], [0, 0, 0, 1.0]),
                           (1.0, 1.0, 1.0), (0, 0, 0, 0), action=3)


# -- the bag ---------------------------------------------------------------------------------


def _stamps(t: FloatArray) -> list[int]:
    return [int(round(x * 1e9)) for x in np.asarray(t, dtype=np.float64).tolist()]


def _latched(rosbag2: Any) -> Any:
    """The QoS of a latched topic (reliable, transient local, keep last 1)."""
    from rosbags.interfaces import (
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    zero = QosTime(sec=0, nsec=0)
    return Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL,
               zero, zero, QosLiveliness.AUTOMATIC, zero, False)


def _track(result: EpisodeResult) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Positions (ENU), orientations, body velocities and body rates of every sample."""
    phi = np.radians(result.extra["phi_deg"]) if "phi_deg" in result.extra else None
    p_rate = np.radians(result.extra["p_dps"]) if "p_dps" in result.extra else None
    quat = base_link_quaternion(result.psi, result.theta, 0.0 if phi is None else phi)
    vel = body_velocity(result.t, result.position, result.psi, result.theta, phi)
    rates = body_rates(result.theta, result.q, result.r, p_rate)
    return enu(result.position), quat, vel, rates


def write_bag(result: EpisodeResult, path: str | Path) -> Path:
    """Write ``result`` as a rosbag2 directory ``path`` (MCAP storage, zstd chunks).

    Parameters
    ----------
    result : EpisodeResult
        A run (:func:`fluidnav.run_episode`, or :func:`fluidnav.runs.load_run`).
    path : str or Path
        The bag directory to create; it must not exist.

    Returns
    -------
    Path
        The MCAP file (``path / (path.name + ".mcap")``), which Foxglove opens and
        ``ros2 bag play`` plays.

    Raises
    ------
    OutputError
        ``path`` exists.
    FluidnavError
        rosbags is missing.
    """
    rosbag2, typesys = _rosbags()
    path = Path(path)
    if path.exists():
        raise OutputError(f"{path}: exists; remove it or choose another --out")
    store = typesys.get_typestore(typesys.Stores.ROS2_HUMBLE)
    msg = _Messages(store)
    writer = rosbag2.Writer(path, version=8, storage_plugin=rosbag2.StoragePlugin.MCAP)
    writer.set_compression(rosbag2.enums.CompressionMode.STORAGE,
                           rosbag2.enums.CompressionFormat.ZSTD)
    try:
        writer.open()
    except (OSError, rosbag2.WriterError) as exc:
        raise OutputError(f"{path}: cannot write the bag: {exc}") from None
    try:
        conns = {topic: writer.add_connection(
            topic, kind, typestore=store,
            offered_qos_profiles=[_latched(rosbag2)] if topic in _LATCHED else [])
            for topic, kind in TOPICS.items()}

        def put(topic: str, stamp_ns: int, message: Any) -> None:
            writer.write(conns[topic], stamp_ns, store.serialize_cdr(message, TOPICS[topic]))

        _write_track(result, msg, put)
        _write_obstacles(result, msg, put)
    except BaseException:
        writer.abort()
        raise
    writer.close()
    return path / f"{path.name}.mcap"


def _write_track(result: EpisodeResult, msg: _Messages,
                 put: Callable[[str, int, Any], None]) -> None:
    """The vehicle: /tf, pose, odometry, mode at every sample, and the path once."""
    T = msg.T
    stamps = _stamps(result.t)
    pos, quat, vel, rates = _track(result)
    poses = [T["geometry_msgs/msg/PoseStamped"](header=msg.header(s), pose=msg.pose(p, q))
             for s, p, q in zip(stamps, pos, quat, strict=True)]
    put("/fluidnav/path", stamps[0], T["nav_msgs/msg/Path"](header=msg.header(stamps[0]),
                                                            poses=poses))
    Twist, TwistCov = T["geometry_msgs/msg/Twist"], T["geometry_msgs/msg/TwistWithCovariance"]
    Transform, Tf = T["geometry_msgs/msg/Transform"], T["geometry_msgs/msg/TransformStamped"]
    for j, s in enumerate(stamps):
        p, v, w = pos[j], vel[j], rates[j]
        put("/tf", s, T["tf2_msgs/msg/TFMessage"](transforms=[Tf(
            header=msg.header(s), child_frame_id=BODY_FRAME, transform=Transform(
                translation=msg.Vec(x=float(p[0]), y=float(p[1]), z=float(p[2])),
                rotation=poses[j].pose.orientation))]))
        put("/fluidnav/pose", s, poses[j])
        put("/fluidnav/odom", s, T["nav_msgs/msg/Odometry"](
            header=msg.header(s), child_frame_id=BODY_FRAME,
            pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=poses[j].pose,
                                                           covariance=msg.zero_cov),
            twist=TwistCov(twist=Twist(linear=msg.Vec(*(float(x) for x in v)),
                                       angular=msg.Vec(*(float(x) for x in w))),
                           covariance=msg.zero_cov)))
        put("/fluidnav/mode", s, T["std_msgs/msg/String"](data=str(result.mode[j])))


def _write_obstacles(result: EpisodeResult, msg: _Messages,
                     put: Callable[[str, int, Any], None]) -> None:
    """The static obstacles when the set changes, the moving ones and the vehicle at every
    sample; each array starts with a DELETEALL."""
    sc = result.scenario
    stamps = _stamps(result.t)
    centers, exists = obstacle_tracks(sc.obstacles, sc.dims, result.t)
    moving = [k for k, o in enumerate(sc.obstacles) if o.is_moving]
    static = [k for k, o in enumerate(sc.obstacles) if not o.is_moving]
    changes = sorted({0} | {int(np.argmax(exists[k])) for k in static if exists[k].any()})
    for j in changes:
        markers = [msg.delete_all(stamps[j])]
        for k in static:
            if exists[k, j]:
                markers += msg.obstacle_markers(stamps[j], "obstacles", k, sc.obstacles[k],
                                                centers[k, j], _STATIC_RGBA)
        put("/fluidnav/obstacles", stamps[j], msg.MarkerArray(markers=markers))
    pos = enu(result.position)
    r = 2.0 * result.scenario.vehicle.radius_m
    for j, s in enumerate(stamps):
        markers = [msg.delete_all(s), msg.marker(
            s, "vehicle", 0, SPHERE, msg.pose(pos[j], [0.0, 0.0, 0.0, 1.0]), (r, r, r),
            _VEHICLE_RGBA)]
        for k in moving:
            if exists[k, j]:
                markers += msg.obstacle_markers(s, "moving", k, sc.obstacles[k], centers[k, j],
                                                _MOVING_RGBA)
        put("/fluidnav/obstacles/moving", s, msg.MarkerArray(markers=markers))


def export_run(run_dir: str | Path, out: str | Path | None = None, *,
               force: bool = False) -> Path:
    """Write the run in ``run_dir`` as a ROS 2 bag (see the module's description).

    Parameters
    ----------
    run_dir : str or Path
        A directory written by ``fluidnav run``.
    out : str or Path, optional
        The bag directory (default ``run_dir / "rosbag"``, added to the run's marker).
    force : bool
        Replace an existing bag there (only a directory that holds nothing but a bag).

    Returns
    -------
    Path
        The MCAP file.

    Raises
    ------
    OutputError
        The run cannot be read, or ``out`` exists (without ``force``, or not a bag).
    """
    from ..runs import is_bag, load_run, record_outputs

    root = Path(run_dir)
    result = load_run(root)
    bag = Path(out) if out is not None else root / BAG_DIR
    if bag.exists():
        if not force:
            raise OutputError(f"{bag}: exists; use --force to replace it")
        if not is_bag(bag):
            raise OutputError(f"{bag}: exists and holds more than a bag; refusing to replace it")
        shutil.rmtree(bag)
    mcap = write_bag(result, bag)
    record_outputs(root, [bag])
    return mcap
