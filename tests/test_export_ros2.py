"""The ROS 2 bag: REP 103/105 frames on known poses, and a bag written by rosbags read back by
another library (mcap + mcap-ros2-support), every message type and a pose checked."""

from __future__ import annotations

import csv
import math
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from fluidnav import cli
from fluidnav.export import frames

runner = CliRunner()


# -- frames on known poses -----------------------------------------------------------------------


def _axes(psi: float, theta: float, phi: float = 0.0) -> np.ndarray:
    """base_link's x (forward), y (left), z (up) axes in map (ENU), as rows."""
    return frames.base_link_rotation(psi, theta, phi).T


@pytest.mark.parametrize(("psi_deg", "theta_deg", "phi_deg", "forward", "left", "quat"), [
    # heading north, level: forward is map's +y (north); ROS yaw 90 deg
    (0, 0, 0, (0, 1, 0), (-1, 0, 0), (0, 0, math.sqrt(0.5), math.sqrt(0.5))),
    # heading east: base_link is map
    (90, 0, 0, (1, 0, 0), (0, 1, 0), (0, 0, 0, 1)),
    # heading south: yaw -90 deg
    (180, 0, 0, (0, -1, 0), (1, 0, 0), (0, 0, -math.sqrt(0.5), math.sqrt(0.5))),
    # heading west: yaw 180 deg
    (-90, 0, 0, (-1, 0, 0), (0, -1, 0), (0, 0, 1, 0)),
    # heading east, nose up 30 deg (SNAME pitch +30): forward climbs; ROS pitch -30 deg
    (90, 30, 0, (math.cos(math.pi / 6), 0, 0.5), (0, 1, 0),
     (0, -math.sin(math.pi / 12), 0, math.cos(math.pi / 12))),
    # heading east, rolled 20 deg starboard-down: the left side rises
    (90, 0, 20, (1, 0, 0), (0, math.cos(math.radians(20)), math.sin(math.radians(20))),
     (math.sin(math.radians(10)), 0, 0, math.cos(math.radians(10)))),
])
def test_known_poses_in_map_and_base_link(psi_deg: float, theta_deg: float, phi_deg: float,
                                          forward: tuple, left: tuple, quat: tuple) -> None:
    psi, theta, phi = (math.radians(x) for x in (psi_deg, theta_deg, phi_deg))
    axes = _axes(psi, theta, phi)
    np.testing.assert_allclose(axes[0], forward, atol=1e-15)
    np.testing.assert_allclose(axes[1], left, atol=1e-15)
    np.testing.assert_allclose(axes[2], np.cross(forward, left), atol=1e-15)
    np.testing.assert_allclose(frames.base_link_quaternion(psi, theta, phi), quat, atol=1e-15)
    np.testing.assert_allclose(frames.matrix_quaternion(frames.base_link_rotation(psi, theta,
                                                                                  phi)),
                               quat, atol=1e-15)


def test_positions_and_vectors_convert_from_ned_to_enu() -> None:
    np.testing.assert_array_equal(frames.enu([[10.0, 2.0, 5.0], [0.0, -3.0, -1.0]]),
                                  [[2.0, 10.0, -5.0], [-3.0, 0.0, 1.0]])
    np.testing.assert_array_equal(frames.enu([4.0, 7.0]), [7.0, 4.0, 0.0])  # the plane: z = 0
    # the NED forward vector of (psi, theta) is base_link's x axis, converted
    psi, theta = 0.7, -0.4
    fwd_ned = [math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi), -math.sin(theta)]
    np.testing.assert_allclose(frames.enu(fwd_ned), _axes(psi, theta)[0], atol=1e-15)
    assert np.linalg.det(frames.NED_TO_ENU) == 1.0 and np.linalg.det(frames.FRD_TO_FLU) == 1.0


@settings(max_examples=200, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-1.5, 1.5), st.floats(-math.pi, math.pi))
def test_the_closed_form_quaternion_is_the_matrix_route(psi: float, theta: float,
                                                        phi: float) -> None:
    """``Rz(pi/2 - psi) Ry(-theta) Rx(phi)`` in closed form is ``T R_ned_frd T_b``."""
    q = frames.base_link_quaternion(psi, theta, phi)
    m = frames.matrix_quaternion(frames.base_link_rotation(psi, theta, phi))
    assert abs(abs(float(q @ m)) - 1.0) < 1e-12  # the same rotation (up to the sign)
    assert q[3] >= 0.0 and abs(float(np.linalg.norm(q)) - 1.0) < 1e-12


def test_body_rates_turn_the_attitude_as_the_vehicle_does() -> None:
    """(p, -q, -r) with p = -r tan(theta) is the angular velocity of base_link while the
    vehicle's own kinematics turn it (psi' = r / cos(theta), theta' = q, no roll):
    dR/dt = R [w]x, the derivative by central differences."""
    for psi, theta, r, q in ((0.3, 0.4, 0.2, -0.1), (-2.0, -0.5, -0.26, 0.17), (1.0, 0, 0.1, 0)):
        w = frames.body_rates(np.array([theta]), np.array([q]), np.array([r]))[0]
        skew = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]])
        h = 1e-6

        def at(s: float, psi: float = psi, theta: float = theta, r: float = r,
               q: float = q) -> np.ndarray:
            return frames.base_link_rotation(psi + s * r / math.cos(theta), theta + s * q)

        derivative = (at(h) - at(-h)) / (2 * h)
        np.testing.assert_allclose(derivative, at(0.0) @ skew, atol=1e-9)


# -- the bag, written by rosbags, read by mcap ----------------------------------------------------


SCENE = """
schema_version: 1
name: bagged
dims: 3
t_max_s: 12
start: {position_m: [0, 0, 10], heading_deg: 10, pitch_deg: 0}
goal: {position_m: [100, 0, 10]}
obstacles:
  - {id: rock, shape: sphere, center_m: [30, 12, 10], radius_m: 3}
  - {id: pile, shape: cylinder, center_m: [40, -14, 10], radius_m: 1.5, height_m: 20,
     orientation_deg: [0, 90, 0]}
  - {id: box, shape: cuboid, center_m: [20, -12, 12], half_extents_m: [4, 2, 3],
     orientation_deg: [30, 0, 0]}
  - {id: mound, shape: cone, center_m: [50, 20, 25], radius_m: 6, height_m: 8}
  - {id: blob, shape: superquadric, center_m: [60, -20, 10], semi_axes_m: [3, 3, 3],
     exponents: [1, 1, 3]}
  - {id: boat, shape: ellipsoid, center_m: [30, -25, 10], semi_axes_m: [5, 2, 2],
     velocity_mps: [0, 1.0, 0]}
  - {id: sudden, shape: sphere, center_m: [45, 0, 10], radius_m: 2, appear_at_s: 6}
"""


def _mcap() -> tuple[Any, Any]:
    reader = pytest.importorskip("mcap.reader", reason="the test reads the bag with mcap "
                                 "(pip install mcap)")
    decoder = pytest.importorskip("mcap_ros2.decoder", reason="the test decodes with "
                                  "mcap-ros2-support")
    return reader, decoder


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """A run exported by ``fluidnav export ros2`` and read back with mcap: every message."""
    pytest.importorskip("rosbags", reason="the [ros2] extra (rosbags) writes the bag")
    reader_mod, decoder_mod = _mcap()
    d = tmp_path_factory.mktemp("bag")
    (d / "bagged.yaml").write_text(SCENE)
    res = runner.invoke(cli.app, ["run", str(d / "bagged.yaml"), "--out", str(d / "run"),
                                  "--no-plot"])
    assert res.exit_code == 0, res.output
    res = runner.invoke(cli.app, ["export", "ros2", str(d / "run")])
    assert res.exit_code == 0, res.output
    mcap = d / "run" / "rosbag" / "rosbag.mcap"
    assert res.stdout.startswith(f"wrote {mcap} (")
    messages: dict[str, list[tuple[int, Any]]] = defaultdict(list)
    with mcap.open("rb") as f:
        reader = reader_mod.make_reader(f, decoder_factories=[decoder_mod.DecoderFactory()])
        header, summary = reader.get_header(), reader.get_summary()
        for _, channel, message, ros in reader.iter_decoded_messages(log_time_order=True):
            messages[channel.topic].append((message.log_time, ros))
    with (d / "run" / "trajectory.csv").open() as f:
        trajectory = list(csv.DictReader(f))
    with (d / "run" / "obstacles.csv").open() as f:
        obstacles = list(csv.DictReader(f))
    return {"dir": d, "mcap": mcap, "header": header, "summary": summary,
            "messages": messages, "trajectory": trajectory, "obstacles": obstacles}


def test_the_bag_holds_every_topic_with_its_type(bag: dict[str, Any]) -> None:
    from fluidnav.export.ros2 import TOPICS

    summary = bag["summary"]
    assert bag["header"].profile == "ros2"
    got = {c.topic: (summary.schemas[c.schema_id].name, summary.schemas[c.schema_id].encoding,
                     c.message_encoding) for c in summary.channels.values()}
    assert got == {t: (kind, "ros2msg", "cdr") for t, kind in TOPICS.items()}
    n = len(bag["trajectory"])
    counts = Counter({t: len(m) for t, m in bag["messages"].items()})
    assert counts == {"/tf": n, "/fluidnav/pose": n, "/fluidnav/odom": n, "/fluidnav/mode": n,
                      "/fluidnav/obstacles/moving": n, "/fluidnav/path": 1,
                      "/fluidnav/obstacles": 2}  # at t = 0 and when `sudden` appears
    latched = {c.topic for c in summary.channels.values()
               if "durability: 1" in c.metadata.get("offered_qos_profiles", "")}
    assert latched == {"/fluidnav/path", "/fluidnav/obstacles"}
    assert {c.compression for c in summary.chunk_indexes} == {"zstd"}
    meta = (bag["dir"] / "run" / "rosbag" / "metadata.yaml").read_text()
    assert "storage_identifier: mcap" in meta and "version: 8" in meta


def test_a_pose_is_the_trajectory_in_map_and_base_link(bag: dict[str, Any]) -> None:
    """Sample j of /fluidnav/pose, /tf and /fluidnav/odom: the trajectory.csv row in ENU, its
    heading and pitch as base_link's orientation; stamps are the simulation's time."""
    traj, msgs = bag["trajectory"], bag["messages"]
    j = len(traj) // 2
    row = traj[j]
    x, y, z = (float(row[c]) for c in ("x_m", "y_m", "z_m"))
    psi, theta = math.radians(float(row["psi_deg"])), math.radians(float(row["theta_deg"]))
    t_ns, pose = msgs["/fluidnav/pose"][j]
    assert t_ns == round(float(row["t_s"]) * 1e9)
    assert pose.header.frame_id == "map"
    assert pose.header.stamp.sec * 10**9 + pose.header.stamp.nanosec == t_ns
    p, o = pose.pose.position, pose.pose.orientation
    np.testing.assert_allclose([p.x, p.y, p.z], [y, x, -z], rtol=1e-15)
    np.testing.assert_allclose([o.x, o.y, o.z, o.w], frames.base_link_quaternion(psi, theta),
                               atol=1e-15)
    forward = frames.base_link_rotation(psi, theta)[:, 0]
    ned = [math.cos(theta) * math.cos(psi), math.cos(theta) * math.sin(psi), -math.sin(theta)]
    np.testing.assert_allclose(forward, frames.enu(ned), atol=1e-15)
    tf = msgs["/tf"][j][1].transforms[0]
    assert (tf.header.frame_id, tf.child_frame_id) == ("map", "base_link")
    tr, rot = tf.transform.translation, tf.transform.rotation
    assert [tr.x, tr.y, tr.z] == [p.x, p.y, p.z]
    assert [rot.x, rot.y, rot.z, rot.w] == [o.x, o.y, o.z, o.w]
    odom = msgs["/fluidnav/odom"][j][1]
    assert (odom.header.frame_id, odom.child_frame_id) == ("map", "base_link")
    op, oo = odom.pose.pose.position, odom.pose.pose.orientation
    assert [op.x, op.y, op.z, oo.x, oo.y, oo.z, oo.w] == [p.x, p.y, p.z, o.x, o.y, o.z, o.w]
    # the twist's velocity: the track differentiated (central differences), in base_link
    v = odom.twist.twist.linear
    ahead, behind = traj[j + 1], traj[j - 1]
    dt = float(ahead["t_s"]) - float(behind["t_s"])
    v_ned = [(float(ahead[c]) - float(behind[c])) / dt for c in ("x_m", "y_m", "z_m")]
    body = frames.base_link_rotation(psi, theta).T @ frames.enu(v_ned)
    np.testing.assert_allclose([v.x, v.y, v.z], body, atol=1e-9)
    assert abs(v.x - float(row["speed_mps"])) < 1e-3  # along its own x axis, at its speed
    assert math.hypot(v.y, v.z) < 1.5 * math.radians(15) * 0.1  # (the turn within a step)
    w = odom.twist.twist.angular
    r, q = math.radians(float(row["r_dps"])), math.radians(float(row["q_dps"]))
    np.testing.assert_allclose([w.x, w.y, w.z], [-r * math.tan(theta), -q, -r], atol=1e-12)
    modes = [m.data for _, m in msgs["/fluidnav/mode"]]
    assert modes == [r["mode"] for r in traj]


def test_the_path_is_the_whole_track(bag: dict[str, Any]) -> None:
    (t_ns, path), = bag["messages"]["/fluidnav/path"]
    assert t_ns == 0 and path.header.frame_id == "map"
    assert len(path.poses) == len(bag["trajectory"])
    last, row = path.poses[-1].pose.position, bag["trajectory"][-1]
    np.testing.assert_allclose([last.x, last.y, last.z],
                               [float(row["y_m"]), float(row["x_m"]), -float(row["z_m"])])


def test_the_obstacles_are_their_shapes_where_they_are(bag: dict[str, Any]) -> None:
    msgs = bag["messages"]
    (t0, first), (t1, second) = msgs["/fluidnav/obstacles"]
    assert t0 == 0 and t1 == 6 * 10**9  # `sudden` appears at 6 s
    for array in (first, second):
        assert array.markers[0].action == 3  # DELETEALL: each array is the whole state
    shapes = {m.id: m for m in second.markers[1:] if m.ns == "obstacles"}
    labels = {m.id: m.text for m in second.markers[1:] if m.ns == "obstacles/labels"}
    assert labels == {0: "rock", 1: "pile", 2: "box", 3: "mound", 4: "blob", 6: "sudden"}
    assert 6 not in {m.id for m in first.markers if m.ns == "obstacles"}
    kinds = {k: (m.type, round(m.scale.x, 9), round(m.scale.y, 9), round(m.scale.z, 9))
             for k, m in shapes.items()}
    assert kinds == {0: (2, 6.0, 6.0, 6.0), 1: (3, 3.0, 3.0, 20.0), 2: (1, 8.0, 4.0, 6.0),
                     3: (11, 1.0, 1.0, 1.0), 4: (11, 1.0, 1.0, 1.0), 6: (2, 4.0, 4.0, 4.0)}
    rock = shapes[0].pose.position
    assert [rock.x, rock.y, rock.z] == [12.0, 30.0, -10.0]
    apex = min(p.z for p in shapes[3].points)  # the cone's apex, 8 m up its own -z axis
    assert (len(shapes[3].points) % 3, apex) == (0, -8.0)
    o = shapes[3].pose.orientation  # an upright cone: its -z axis is map's +z
    rot = frames.NED_TO_ENU  # obstacle frame = NED for an unrotated obstacle
    np.testing.assert_allclose([o.x, o.y, o.z, o.w], frames.matrix_quaternion(rot), atol=1e-15)
    q = shapes[1].pose.orientation  # the pile pitched 90 deg: its axis lies horizontal
    axis = 2 * np.array([q.x * q.z + q.w * q.y, q.y * q.z - q.w * q.x, 0.5 - q.x**2 - q.y**2])
    np.testing.assert_allclose(np.abs(axis), [0, 1, 0], atol=1e-12)  # along north


def test_the_moving_obstacle_moves_as_in_obstacles_csv(bag: dict[str, Any]) -> None:
    moving = bag["messages"]["/fluidnav/obstacles/moving"]
    rows = [r for r in bag["obstacles"] if r["obstacle"] == "boat"]
    assert len(rows) == len(moving)
    for (t_ns, array), row in zip(moving, rows, strict=True):
        assert t_ns == round(float(row["t_s"]) * 1e9)
        assert array.markers[0].action == 3
        vehicle = array.markers[1]
        assert (vehicle.ns, vehicle.type, vehicle.scale.x) == ("vehicle", 2, 1.0)
        boat, label = array.markers[2:]
        assert (boat.ns, boat.id, boat.type, label.text) == ("moving", 5, 2, "boat")
        assert (boat.scale.x, boat.scale.y, boat.scale.z) == (10.0, 4.0, 4.0)
        p = boat.pose.position
        np.testing.assert_allclose([p.x, p.y, p.z],
                                   [float(row["y_m"]), float(row["x_m"]), -float(row["z_m"])],
                                   rtol=5e-12)
    assert moving[-1][1].markers[2].pose.position.x > moving[0][1].markers[2].pose.position.x


# -- the command ----------------------------------------------------------------------------------


def test_export_refuses_to_overwrite_and_a_rerun_drops_the_stale_bag(bag: dict[str, Any]) -> None:
    d = bag["dir"]
    res = runner.invoke(cli.app, ["export", "ros2", str(d / "run")])
    assert res.exit_code == 2
    assert "rosbag: exists; use --force to replace it" in res.stderr
    other = d / "other"
    other.mkdir()
    (other / "notes.txt").write_text("mine")
    res = runner.invoke(cli.app, ["export", "ros2", str(d / "run"), "--out", str(other),
                                  "--force"])
    assert res.exit_code == 2 and "holds more than a bag" in res.stderr
    assert (other / "notes.txt").read_text() == "mine"
    res = runner.invoke(cli.app, ["export", "ros2", str(d / "nowhere")])
    assert res.exit_code == 2 and "no such directory" in res.stderr
    # run again into the same directory: the earlier run's bag goes with its other files
    copy = d / "again"
    res = runner.invoke(cli.app, ["run", str(d / "bagged.yaml"), "--out", str(copy),
                                  "--no-plot"])
    assert res.exit_code == 0
    assert runner.invoke(cli.app, ["export", "ros2", str(copy)]).exit_code == 0
    assert (copy / "rosbag" / "rosbag.mcap").is_file()
    res = runner.invoke(cli.app, ["run", str(d / "bagged.yaml"), "--out", str(copy),
                                  "--no-plot", "--force"])
    assert res.exit_code == 0 and not (copy / "rosbag").exists()


def test_a_planar_run_exports_at_z_0(tmp_path: Path) -> None:
    pytest.importorskip("rosbags", reason="the [ros2] extra (rosbags) writes the bag")
    reader_mod, decoder_mod = _mcap()
    from dataclasses import replace

    from fluidnav.export.ros2 import write_bag
    from fluidnav.scenarios import load_scenario
    from fluidnav.sim.episode import run_episode

    sc = replace(load_scenario("planar").scenario, t_max_s=3.0)
    mcap = write_bag(run_episode(sc), tmp_path / "planar")
    with mcap.open("rb") as f:
        reader = reader_mod.make_reader(f, decoder_factories=[decoder_mod.DecoderFactory()])
        decoded = {c.topic: m for _, c, _, m in reader.iter_decoded_messages()}
    assert decoded["/fluidnav/pose"].pose.position.z == 0.0
    shapes = {m.text or m.id: m for m in decoded["/fluidnav/obstacles"].markers[1:]}
    assert {"islet", "shoal", "quay", "caisson"} <= set(shapes)
    kinds = [m.type for m in decoded["/fluidnav/obstacles"].markers[1:] if m.ns == "obstacles"]
    assert kinds == [3, 3, 1, 11]  # circle, ellipse: CYLINDER; rectangle: CUBE; a prism mesh
    caisson = [m for m in decoded["/fluidnav/obstacles"].markers if m.ns == "obstacles"][3]
    assert {round(p.z, 12) for p in caisson.points} == {-0.5, 0.5}
