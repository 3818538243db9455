"""psdm.bags and `psdm train --bag` / `psdm record --bag`: ROS 2 bags (MCAP and
sqlite3) written with rosbags in the test, read back into demonstrations; a model
trained from a bag is the model trained from the same data as CSV; bad bags are
one-line errors."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

import psdm
from psdm.experiments.suites import builtin_arena

from conftest import extra

extra("rosbags")
from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: E402

from psdm.bags import PSDM_TOPICS, read_bag, typestore, write_bag  # noqa: E402
from psdm_cli.main import app  # noqa: E402

ARENA = builtin_arena("aliasing")
TOPICS = dict(perception_topic="/psdm/perception", motor_topic="/psdm/motor", pose_topic="/psdm/pose")


@pytest.fixture(scope="module")
def demos():
    """Two recorded drives, with motors rounded to float32: what an
    AckermannDrive message carries, so a bag and a CSV hold the same numbers."""
    arena = psdm.Arena.load(ARENA)
    out = []
    for i, route in enumerate(("A", "B")):
        d = arena.record(route, noise=True, seed=i)
        motor = d.motor.astype(np.float32).astype(np.float64)
        out.append(psdm.Demonstration(d.perception, motor, pose=d.pose, time=d.time, route=route))
    return out


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_written_bag_reads_back_as_the_demonstrations(tmp_path, demos, storage):
    bag = tmp_path / f"drive.{storage}"
    write_bag(demos, bag, storage=storage)
    assert (bag / "metadata.yaml").exists()
    read = read_bag(bag, split_gap_s=5.0, **TOPICS)
    assert len(read.demonstrations) == 2
    for got, want in zip(read.demonstrations, demos, strict=True):
        np.testing.assert_array_equal(got.perception, want.perception)
        np.testing.assert_array_equal(got.motor, want.motor)
        np.testing.assert_allclose(got.pose, want.pose, atol=1e-12)
        np.testing.assert_allclose(got.time, want.time, atol=1e-9)
    assert [round(g, 9) for _, g in read.report.gaps] == [10.0]
    # Without a split limit, one demonstration per bag.
    assert len(read_bag(bag, **TOPICS).demonstrations) == 1


def _arrays(path: Path) -> dict[str, np.ndarray]:
    nav = psdm.Navigator.load(path)
    mem = nav.memory
    return {
        "addresses": mem.addresses,
        "banks": mem.banks,
        "center": nav.perception_center,
        "scale": nav.perception_scale,
    }


def test_a_model_trained_from_a_bag_is_the_model_trained_from_the_same_csv(tmp_path, demos):
    bag = tmp_path / "drive.mcap"
    write_bag(demos, bag)
    csvs = []
    for i, d in enumerate(demos):
        csvs.append(tmp_path / f"d{i}.csv")
        psdm.save_log(d, csvs[-1])
    runner = CliRunner()
    common = ["--memory", "predictive", "--history", "4", "--epochs", "2", "--locations", "300", "--quiet"]
    r1 = runner.invoke(
        app,
        ["train", "--bag", str(bag), "--perception-topic", "/psdm/perception", "--motor-topic", "/psdm/motor"]
        + ["--pose-topic", "/psdm/pose", "--split-gap", "5", "-o", str(tmp_path / "bag.psdm"), *common],
    )
    assert r1.exit_code == 0, r1.output
    args = ["train"] + [x for c in csvs for x in ("--log", str(c))] + ["-o", str(tmp_path / "csv.psdm"), *common]
    r2 = runner.invoke(app, args)
    assert r2.exit_code == 0, r2.output
    a, b = _arrays(tmp_path / "bag.psdm"), _arrays(tmp_path / "csv.psdm")
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)


def _scalar_bag(
    path: Path,
    *,
    motor: str = "twist",
    late: bool = False,
    storage=StoragePlugin.SQLITE3,
    motor_stamp_zero: bool = False,
) -> list[str]:
    """16 Illuminance/Range topics at 4 Hz and a Twist motor topic at 2 Hz starting
    0.3 s late; one perception message out of order when `late`; with
    `motor_stamp_zero` the motor's header stamps are all 0 (received on time)."""
    store = typestore()
    T = store.types
    names = [f"/photo/{i}" for i in range(6)] + [f"/floor/{i}" for i in range(6)] + [f"/ir/{i}" for i in range(4)]
    with Writer(path, version=9, storage_plugin=storage) as w:
        conns = []
        for i, n in enumerate(names):
            kind = "sensor_msgs/msg/Range" if 6 <= i < 12 else "sensor_msgs/msg/Illuminance"
            conns.append((w.add_connection(n, kind, typestore=store), kind, i))
        mtype = {"twist": "geometry_msgs/msg/TwistStamped", "ackermann": "ackermann_msgs/msg/AckermannDriveStamped"}[
            motor
        ]
        cm = w.add_connection("/cmd", mtype, typestore=store)

        def header(t: float):
            ns = round(t * 1e9)
            return T["std_msgs/msg/Header"](
                stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9), frame_id="base"
            )

        steps = list(range(12))
        if late:
            steps[3], steps[4] = steps[4], steps[3]  # received in order, stamped out of order
        for idx, k in enumerate(steps):
            t, received = 0.25 * k, round(0.25 * idx * 1e9)
            for conn, kind, i in conns:
                if kind.endswith("Range"):
                    msg = T[kind](
                        header=header(t),
                        radiation_type=1,
                        field_of_view=0.1,
                        min_range=0.0,
                        max_range=1.0,
                        range=0.01 * i + k,
                    )
                else:
                    msg = T[kind](header=header(t), illuminance=0.01 * i + k, variance=0.0)
                w.write(conn, received, store.serialize_cdr(msg, kind))
        for k in range(6):
            t = 0.3 + 0.5 * k
            v = 0.0 if k == 2 else 0.2
            if motor == "twist":
                vec = T["geometry_msgs/msg/Vector3"]
                tw = T["geometry_msgs/msg/Twist"](
                    linear=vec(x=v, y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=0.5 + 0.1 * k)
                )
                msg = T[mtype](header=header(0.0 if motor_stamp_zero else t), twist=tw)
            else:
                drive = T["ackermann_msgs/msg/AckermannDrive"](
                    steering_angle=0.1 * k, steering_angle_velocity=0.0, speed=v, acceleration=0.0, jerk=0.0
                )
                msg = T[mtype](header=header(t), drive=drive)
            w.write(cm, round(t * 1e9), store.serialize_cdr(msg, mtype))
    return names


def test_scalar_topics_stack_in_order_and_a_twist_becomes_steering(tmp_path):
    bag = tmp_path / "scalars"
    names = _scalar_bag(bag, late=True)
    read = read_bag(bag, perception_topics=names, motor_topic="/cmd", wheelbase_m=0.2)
    (d,) = read.demonstrations
    # Steps at 0, 0.25 come before the first command (0.3 s): dropped and reported.
    assert read.report.dropped_steps == 2 and len(d) == 10
    assert read.report.out_of_order["/photo/0"] == 1
    k = np.arange(2, 12)
    np.testing.assert_allclose(d.perception, psdm_perception(k), rtol=1e-6)
    # At each perception stamp the last command: 0.5 s (k = 2, 3) -> command 0, ...
    cmd = (0.25 * k - 0.3) // 0.5
    v = np.where(cmd == 2, 0.0, 0.2)
    w = 0.5 + 0.1 * cmd
    steer = np.arctan(0.2 * w / 0.2)
    # v = 0 (command 2) holds the steering of command 1.
    steer[cmd == 2] = math.atan(0.2 * 0.6 / 0.2)
    np.testing.assert_allclose(d.motor, np.stack([v, steer], axis=1), rtol=1e-6)
    assert any("out of order" in line for line in read.report.lines())


def test_repeated_header_stamps_fall_back_to_receive_times(tmp_path):
    # A driver that leaves the stamp at 0: timed by stamp, every step would take the
    # last command; the receive times give the commands of the bag stamped right.
    right, zero = tmp_path / "right", tmp_path / "zero"
    names = _scalar_bag(right)
    _scalar_bag(zero, motor_stamp_zero=True)
    a = read_bag(right, perception_topics=names, motor_topic="/cmd", wheelbase_m=0.2)
    b = read_bag(zero, perception_topics=names, motor_topic="/cmd", wheelbase_m=0.2)
    np.testing.assert_array_equal(a.demonstrations[0].motor, b.demonstrations[0].motor)
    assert len(np.unique(b.demonstrations[0].motor[:, 1])) > 1
    assert b.report.receive_times == {"/cmd": 5} and not a.report.receive_times
    assert any("/cmd repeat an earlier one; the bag's receive times are used" in x for x in b.report.lines())


def psdm_perception(k: np.ndarray) -> np.ndarray:
    """What the 16 scalar topics carried at step k: 0.01 i + k in column i."""
    return k[:, None] + 0.01 * np.arange(16)[None, :]


def test_bad_bags_are_one_line_errors(tmp_path, demos):
    bag = tmp_path / "ok.mcap"
    write_bag(demos[:1], bag)
    scalars = tmp_path / "scalars"
    names = _scalar_bag(scalars)
    cases = [
        (dict(perception_topic="/nope", motor_topic="/psdm/motor"), bag, "no topic '/nope'"),
        (
            dict(perception_topic="/psdm/motor", motor_topic="/psdm/motor"),
            bag,
            "carries ackermann_msgs/msg/AckermannDriveStamped",
        ),
        (dict(perception_topic="/psdm/perception", motor_topic="/psdm/pose"), bag, "the motor must be"),
        (dict(perception_topics=names, motor_topic="/cmd"), scalars, "give wheelbase_m"),
        (dict(perception_topics=names[:3], motor_topic="/cmd", wheelbase_m=0.2), scalars, "expected 16 topics"),
    ]
    for kw, path, what in cases:
        with pytest.raises(psdm.LogError, match=what):
            read_bag(path, **kw)
    # A truncated storage file, and a file that is not a bag at all.
    mcap = next(bag.glob("*.mcap"))
    mcap.write_bytes(mcap.read_bytes()[: mcap.stat().st_size // 2])
    with pytest.raises(psdm.LogError, match="ok.mcap"):
        read_bag(bag, **TOPICS)
    junk = tmp_path / "junk.bag"
    junk.write_bytes(b"not a bag")
    with pytest.raises(psdm.LogError, match="not a readable ROS bag"):
        read_bag(junk, **TOPICS)
    # From the command line: one line, exit status 2, no model written.
    r = CliRunner().invoke(
        app,
        [
            "train",
            "--bag",
            str(bag),
            "--perception-topic",
            "/x",
            "--motor-topic",
            "/psdm/motor",
            "-o",
            str(tmp_path / "m.psdm"),
        ],
    )
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1, r.output
    assert not (tmp_path / "m.psdm").exists()
    r = CliRunner().invoke(
        app, ["train", "--bag", str(bag), "--perception-topic", "/x", "-o", str(tmp_path / "m.psdm")]
    )
    assert r.exit_code == 2 and "--motor-topic" in r.output


def test_a_bag_psdm_wrote_trains_with_no_options(tmp_path):
    bag = tmp_path / "drive.mcap"
    runner = CliRunner()
    assert runner.invoke(app, ["record", str(ARENA), "--route", "C", "--bag", str(bag), "--quiet"]).exit_code == 0
    r = runner.invoke(app, ["train", "--bag", str(bag), "-o", str(tmp_path / "m.psdm"), "--quiet"])
    assert r.exit_code == 0, r.output
    read = read_bag(bag)  # the same defaults from Python: psdm's topics, the pose included
    (d,) = read.demonstrations
    assert np.any(d.pose != 0) and read.report.messages.keys() == set(PSDM_TOPICS.values())


def test_record_writes_a_bag_that_trains(tmp_path):
    bag = tmp_path / "drive.mcap"
    r = CliRunner().invoke(app, ["record", str(ARENA), "--route", "C", "--bag", str(bag), "--seed", "3", "--json"])
    assert r.exit_code == 0, r.output
    read = read_bag(bag, **TOPICS)
    (d,) = read.demonstrations
    want = psdm.Arena.load(ARENA).record("C", noise=True, seed=3)
    np.testing.assert_array_equal(d.perception, want.perception)
    np.testing.assert_allclose(d.pose, want.pose, atol=1e-12)
    from rosbags.highlevel import AnyReader

    with AnyReader([bag], default_typestore=typestore()) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        tf = next(
            reader.deserialize(raw, c.msgtype)
            for c, _, raw in reader.messages([c for c in reader.connections if c.topic == "/tf"])
        )
    assert topics["/tf"] == "tf2_msgs/msg/TFMessage" and topics["/psdm/pose"] == "geometry_msgs/msg/PoseStamped"
    assert tf.transforms[0].header.frame_id == "world" and tf.transforms[0].child_frame_id == "base_link"
    r = CliRunner().invoke(app, ["record", str(ARENA), "--route", "C", "--bag", str(bag)])
    assert r.exit_code == 2 and "exists" in r.output


def test_without_the_extra_a_bag_is_an_error_naming_it(monkeypatch, tmp_path):
    import sys

    monkeypatch.setitem(sys.modules, "psdm.bags", None)  # as if rosbags were not installed
    with pytest.raises(psdm.ParameterError, match=r"\[ros\] extra"):
        psdm.logs.load_bag(tmp_path, perception_topic="/p", motor_topic="/m")
    r = CliRunner().invoke(app, ["record", str(ARENA), "--route", "A", "--bag", str(tmp_path / "b")])
    assert r.exit_code == 2 and "[ros] extra" in r.output


# A laser robot: TurtleBot3's topics and frames, LaserScan binned as the body says.
LIDAR = psdm.example_arena_path("lidar-homing")


def test_a_laser_robots_bag_trains_the_model_its_demonstrations_train(tmp_path):
    """`psdm record --bag` on a laser arena, then `psdm train --bag ... --robot`,
    gives the same model, to the bit, as training on the same drive's log."""
    runner = CliRunner()
    bag, log = tmp_path / "drive", tmp_path / "drive.csv"
    r = runner.invoke(app, ["record", str(LIDAR), "--route", "east", "--seed", "2", "-o", str(log), "--bag", str(bag)])
    assert r.exit_code == 0, r.output
    common = ["--locations", "300", "--history", "4", "--quiet"]
    args = ["--perception-topic", "/scan", "--motor-topic", "/cmd_vel", "--pose-topic", "/odom", "--robot", str(LIDAR)]
    r = runner.invoke(app, ["train", "--bag", str(bag), *args, "-o", str(tmp_path / "bag.psdm"), *common])
    assert r.exit_code == 0, r.output
    r = runner.invoke(app, ["train", "--log", str(log), "-o", str(tmp_path / "log.psdm"), *common])
    assert r.exit_code == 0, r.output
    a, b = _arrays(tmp_path / "bag.psdm"), _arrays(tmp_path / "log.psdm")
    for k in a:
        np.testing.assert_array_equal(a[k], b[k], err_msg=k)
    assert psdm.Navigator.load(tmp_path / "bag.psdm").layout == psdm.Arena.load(LIDAR).perception_layout
    # The bag is TurtleBot3's: its topics, types and frames.
    from rosbags.highlevel import AnyReader

    with AnyReader([bag], default_typestore=typestore()) as reader:
        topics = {c.topic: c.msgtype for c in reader.connections}
        first = {}
        for c, _, raw in reader.messages():
            first.setdefault(c.topic, reader.deserialize(raw, c.msgtype))
    assert topics == {
        "/scan": "sensor_msgs/msg/LaserScan",
        "/cmd_vel": "geometry_msgs/msg/Twist",
        "/odom": "nav_msgs/msg/Odometry",
        "/tf": "tf2_msgs/msg/TFMessage",
        "/tf_static": "tf2_msgs/msg/TFMessage",
    }
    assert first["/scan"].header.frame_id == "base_scan" and len(first["/scan"].ranges) == 360
    assert (first["/odom"].header.frame_id, first["/odom"].child_frame_id) == ("odom", "base_footprint")
    static = first["/tf_static"].transforms[0]
    assert (static.header.frame_id, static.child_frame_id) == ("base_footprint", "base_scan")
    # With the robot and no topics, TurtleBot3's are read.
    (d,) = read_bag(bag, robot=psdm.Arena.load(LIDAR)).demonstrations
    assert d.drive == "differential" and d.perception.shape == (d.scans.shape[0], 24)


def _turtlebot_bag(path: Path, *, beams: int = 360, nan: bool = False, odom: bool = True, stamped: bool = False):
    """A bag as a TurtleBot3 writes it, with rosbags directly: a square room 6 m
    wide seen from its centre (+inf where a beam is past the 3.5 m range), 5 Hz;
    TwistStamped on /cmd_vel when `stamped`."""
    store = typestore()
    T = store.types
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        cs = w.add_connection("/scan", "sensor_msgs/msg/LaserScan", typestore=store)
        twist = "geometry_msgs/msg/TwistStamped" if stamped else "geometry_msgs/msg/Twist"
        cc = w.add_connection("/cmd_vel", twist, typestore=store)
        co = w.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=store) if odom else None
        angles = 2 * math.pi * np.arange(beams) / beams
        # The wall at 3 m in x or y: 3 / max(|cos|, |sin|); past 3.5 m, no return.
        ranges = (3.0 / np.maximum(np.abs(np.cos(angles)), np.abs(np.sin(angles)))).astype(np.float32)
        ranges[ranges > 3.5] = np.inf
        if nan:
            ranges[7] = np.nan
        vec = T["geometry_msgs/msg/Vector3"]
        for k in range(10):
            ns = 200_000_000 * k
            header = T["std_msgs/msg/Header"](
                stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9), frame_id="base_scan"
            )
            scan = T["sensor_msgs/msg/LaserScan"](
                header=header,
                angle_min=0.0,
                angle_max=float(angles[-1]),
                angle_increment=2 * math.pi / beams,
                time_increment=0.0,
                scan_time=0.2,
                range_min=0.12,
                range_max=3.5,
                ranges=ranges,
                intensities=np.zeros(0, dtype=np.float32),
            )
            tw = T["geometry_msgs/msg/Twist"](linear=vec(x=0.1, y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=0.3))
            cmd = T[twist](header=header, twist=tw) if stamped else tw
            w.write(cs, ns, store.serialize_cdr(scan, cs.msgtype))
            w.write(cc, ns, store.serialize_cdr(cmd, cc.msgtype))
            if co is not None:
                q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(0.03 * k), w=math.cos(0.03 * k))
                pose = T["geometry_msgs/msg/Pose"](
                    position=T["geometry_msgs/msg/Point"](x=0.02 * k, y=0.0, z=0.0), orientation=q
                )
                odom = T["nav_msgs/msg/Odometry"](
                    header=header,
                    child_frame_id="base_footprint",
                    pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36)),
                    twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=tw, covariance=np.zeros(36)),
                )
                w.write(co, ns, store.serialize_cdr(odom, co.msgtype))


def test_a_turtlebot_bag_reads_as_the_laser_robot_perceives(tmp_path):
    robot = psdm.Arena.load(LIDAR)
    for stamped in (False, True):
        bag = tmp_path / f"tb{stamped}"
        _turtlebot_bag(bag, stamped=stamped)
        (d,) = read_bag(bag, robot=robot).demonstrations
        assert len(d) == 10 and d.layout == robot.perception_layout
        # Each bin is the least of its 15 beams: bin 0 (beams -7..7, straight at
        # the wall) the wall's 3 m; bin 3 (beams 38..52, toward a corner) sees no
        # return (+inf): the max range.
        assert np.isinf(d.scans).any()
        np.testing.assert_allclose(d.perception[:, 0], 3.0, rtol=1e-6)
        np.testing.assert_array_equal(d.perception[:, 3], 3.5)
        assert d.perception.max() <= 3.5 and d.perception.min() >= 3.0 - 1e-6
        np.testing.assert_array_equal(d.perception, robot.perceive_scans(d.scans))
        # A differential drive takes the Twist as it is: (v, omega); the Odometry gives the poses.
        np.testing.assert_allclose(d.motor, [[0.1, 0.3]] * 10)
        np.testing.assert_allclose(d.pose[:, 0], 0.02 * np.arange(10))
        np.testing.assert_allclose(d.pose[:, 2], 0.06 * np.arange(10), atol=1e-12)


def test_bad_laser_bags_are_one_line_errors(tmp_path):
    robot = psdm.Arena.load(LIDAR)
    cases = [
        (dict(beams=180), {}, "scan 0 has 180 ranges; the robot's scanner has 360"),
        (dict(nan=True), {}, "range 7 is NaN"),
        (dict(odom=False), {}, "no topic '/odom'"),
        ({}, dict(motor_topic="/scan", perception_topic="/scan"), "the motor must be"),
        ({}, dict(perception_topic="/cmd_vel", motor_topic="/cmd_vel"), "carries geometry_msgs/msg/Twist"),
    ]
    for i, (bag_kw, read_kw, what) in enumerate(cases):
        bag = tmp_path / f"bad{i}"
        _turtlebot_bag(bag, **bag_kw)
        with pytest.raises(psdm.LogError, match=what) as e:
            read_bag(bag, robot=robot, **read_kw)
        assert str(bag) in str(e.value) and "\n" not in str(e.value)
    # A LaserScan needs a robot whose perception is its scanner's.
    bag = tmp_path / "bad0"
    with pytest.raises(psdm.LogError, match="carries sensor_msgs/msg/LaserScan"):
        read_bag(bag, perception_topic="/scan", motor_topic="/cmd_vel")
    # From the command line: one line, exit status 2, no model.
    r = CliRunner().invoke(app, ["train", "--bag", str(tmp_path / "bad1"), "--robot", str(LIDAR), "-o", "m.psdm"])
    assert r.exit_code == 2 and len(r.output.strip().splitlines()) == 1 and "NaN" in r.output, r.output
