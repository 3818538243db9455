"""ROS bags in and out (`pip install predictive-sdm[ros]`), through rosbags: ROS 1 bags and
ROS 2 bags (sqlite3 or MCAP storage), no ROS install needed.

`read_bag` turns a teleoperation bag into Demonstrations of a robot (the seed's
car unless an arena's `[robot]` table is given): a perception topic
(`std_msgs/msg/Float32MultiArray` or `Float64MultiArray` of the perception's
values; a `sensor_msgs/msg/LaserScan` for a robot whose perception is its range
finder's bins), or several `sensor_msgs/msg/Illuminance` / `sensor_msgs/msg/Range`
topics stacked in the order given, and a motor topic
(`ackermann_msgs/msg/AckermannDriveStamped`, or `geometry_msgs/msg/Twist` /
`TwistStamped`: turned into steering by the car's geometry, taken as it is by a
differential drive), with poses from `geometry_msgs/msg/PoseStamped` or
`nav_msgs/msg/Odometry`. At each perception stamp the last motor command is taken.
`write_bag` writes demonstrations as a ROS 2 bag that opens in Foxglove and
RViz: psdm's own topics for the seed's car, TurtleBot3's (/scan, /cmd_vel,
/odom, /tf) for a differential robot with a laser scanner. docs/ecosystem.md
has the rules (stamps, gaps, v = 0, REP 117).
"""

from __future__ import annotations

import math
import os
import shutil
import tempfile
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from psdm._psdm import PERCEPTION_DIM, LogError, PsdmError
from psdm.body import range_finder, range_only
from psdm.world import Demonstration

_F64 = npt.NDArray[np.float64]

# ackermann_msgs is not in rosbags' stores: its two definitions, as ROS 2 ships them.
_ACKERMANN = {
    "ackermann_msgs/msg/AckermannDrive": (
        "float32 steering_angle\nfloat32 steering_angle_velocity\nfloat32 speed\nfloat32 acceleration\nfloat32 jerk\n"
    ),
    "ackermann_msgs/msg/AckermannDriveStamped": "std_msgs/Header header\nackermann_msgs/AckermannDrive drive\n",
}
ARRAYS = ("std_msgs/msg/Float32MultiArray", "std_msgs/msg/Float64MultiArray")
SCALARS = {"sensor_msgs/msg/Illuminance": "illuminance", "sensor_msgs/msg/Range": "range"}
LASER = "sensor_msgs/msg/LaserScan"
TWISTS = ("geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped")
MOTORS = ("ackermann_msgs/msg/AckermannDriveStamped", *TWISTS)
ODOMETRY = "nav_msgs/msg/Odometry"
POSES = ("geometry_msgs/msg/PoseStamped", ODOMETRY)
#: Below this speed (m/s) a Twist's steering is not atan(L w / v): the last one is held.
STILL_M_PER_S = 1e-3


def typestore() -> Any:
    """ROS 2 Humble's message types, with ackermann_msgs added."""
    store = get_typestore(Stores.ROS2_HUMBLE)
    types: dict[str, Any] = {}
    for name, text in _ACKERMANN.items():
        types.update(get_types_from_msg(text, name))
    store.register(types)
    return store


@dataclass
class BagReport:
    """What reading a bag found, beyond the demonstrations."""

    path: str
    messages: dict[str, int] = field(default_factory=dict)
    #: Messages whose stamp was earlier than the one before on their topic (sorted by stamp).
    out_of_order: dict[str, int] = field(default_factory=dict)
    #: Perception steps dropped because some topic had no message yet (no motor, no pose, ...).
    dropped_steps: int = 0
    #: Gaps between perception stamps longer than the split limit, (at s, length s).
    gaps: list[tuple[float, float]] = field(default_factory=list)
    #: The longest interval between perception stamps, s.
    longest_interval_s: float = 0.0
    #: Topics whose header stamps repeat (a driver that leaves them at 0, say), with
    #: how many repeat: their messages are timed by the bag's receive times instead.
    receive_times: dict[str, int] = field(default_factory=dict)

    def lines(self) -> list[str]:
        """One line per thing a user should know (empty when there is nothing)."""
        out = [
            f"{self.path}: {n} message(s) on {t} out of order, sorted by stamp"
            for t, n in self.out_of_order.items()
            if n
        ]
        if self.dropped_steps:
            out.append(
                f"{self.path}: {self.dropped_steps} perception step(s) before the first motor/pose message dropped"
            )
        out += [f"{self.path}: gap of {g:.3f} s at t = {at:.3f} s: a new demonstration starts" for at, g in self.gaps]
        out += [
            f"{self.path}: {n} header stamp(s) on {t} repeat an earlier one; the bag's receive times are used"
            for t, n in self.receive_times.items()
        ]
        return out


@dataclass
class BagRead:
    demonstrations: list[Demonstration]
    report: BagReport


def _seconds(t_ns: int) -> float:
    """Nanoseconds as seconds, computed as a header stamp's are (sec + 1e-9 nanosec),
    so that a receive time and a header stamp of the same instant agree to the bit."""
    return float(t_ns // 10**9) + 1e-9 * float(t_ns % 10**9)


def _stamp(msg: Any, t_ns: int) -> float:
    header = getattr(msg, "header", None)
    if header is not None:
        return float(header.stamp.sec) + 1e-9 * float(header.stamp.nanosec)
    return _seconds(t_ns)


def _series(
    reader: Any, topic: str, kinds: Sequence[str], what: str, path: str, report: BagReport
) -> tuple[list[Any], str, _F64]:
    """A topic's messages sorted by stamp, their type and stamps; counts, late
    messages and a fall-back to receive times go into `report`."""
    conns = [c for c in reader.connections if c.topic == topic]
    if not conns:
        have = ", ".join(sorted({c.topic for c in reader.connections})) or "none"
        raise LogError(f"{path}: no topic {topic!r} for the {what} (topics: {have})")
    types = {c.msgtype for c in conns}
    if len(types) != 1 or next(iter(types)) not in kinds:
        raise LogError(
            f"{path}: topic {topic!r} carries {', '.join(sorted(types))}; the {what} must be {' or '.join(kinds)}"
        )
    msgtype = next(iter(types))
    msgs, stamps, received = [], [], []
    try:
        for conn, t, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, conn.msgtype)
            msgs.append(m)
            stamps.append(_stamp(m, t))
            received.append(_seconds(t))
    except Exception as e:  # rosbags raises its own errors for truncated or corrupt storage
        raise LogError(f"{path}: topic {topic!r} cannot be read ({type(e).__name__}: {e})") from None
    if not msgs:
        raise LogError(f"{path}: topic {topic!r} has no messages; the {what} needs some")
    s = np.array(stamps)
    repeats = len(s) - len(np.unique(s))
    if repeats:
        # Repeated header stamps would time every such message alike (the last
        # command for all of them); the receive times still tell them apart.
        r = np.array(received)
        if len(r) - len(np.unique(r)) == len(r) - 1 and len(r) > 1:
            raise LogError(f"{path}: topic {topic!r}: every message has the same header stamp and receive time")
        report.receive_times[topic] = repeats
        s = r
    report.messages[topic] = len(msgs)
    report.out_of_order[topic] = int(np.sum(np.diff(s) < 0))
    order = np.argsort(s, kind="stable")
    return [msgs[i] for i in order], msgtype, s[order]


def _last_at(stamps: _F64, at: _F64) -> npt.NDArray[np.int64]:
    """Index of the last message with stamp <= each time in `at`, or -1."""
    return np.searchsorted(stamps, at, side="right").astype(np.int64) - 1


#: The topics `write_bag` (`psdm record --bag`) writes for the seed's car, which
#: `read_bag` reads when it is given none.
PSDM_TOPICS = {"perception": "/psdm/perception", "motor": "/psdm/motor", "pose": "/psdm/pose"}
#: TurtleBot3's teleoperation topics: what `write_bag` writes for a differential
#: robot with a laser scanner, and what `read_bag` reads, given such a robot and
#: no topics.
TURTLEBOT_TOPICS = {"perception": "/scan", "motor": "/cmd_vel", "pose": "/odom"}


def _is_laser(robot: Any) -> bool:
    """Whether a robot's perception is its range finder's bins and nothing else."""
    return robot is not None and range_only(robot.perception_layout)


def _scan_geometry(robot: Any) -> tuple[float, float, float, float, float]:
    """A robot's LaserScan angle_min, angle_max, angle_increment, range_min and
    range_max, from its scanner's beam angles (the simulator's,
    `Arena.scan_angles`) and settings."""
    scanner = range_finder(robot)
    assert scanner is not None  # a laser robot (_is_laser)
    angles = robot.scan_angles
    amin = float(angles[0])
    inc = float(angles[1] - angles[0]) if len(angles) > 1 else 0.0
    return amin, amin + inc * (len(angles) - 1), inc, float(scanner["min_range_m"]), float(scanner["max_range_m"])


def read_bag(
    path: str | os.PathLike[str],
    *,
    motor_topic: str | None = None,
    perception_topic: str | None = None,
    perception_topics: Sequence[str] | None = None,
    pose_topic: str | None = None,
    wheelbase_m: float | None = None,
    split_gap_s: float | None = None,
    robot: Any = None,
) -> BagRead:
    """Demonstrations from a bag (a ROS 1 .bag file or a ROS 2 bag directory).

    `robot` (a psdm.Arena: its `[robot]` table's body; default the seed's car)
    says what the perception and the motor are. Give `perception_topic` (a
    Float32/Float64MultiArray of the perception's values, or for a robot whose
    perception is its range finder's bins a LaserScan, binned as the body says:
    +inf is no return, the max range; NaN is invalid and an error) or
    `perception_topics` (16 Illuminance/Range topics of the seed's car, stacked
    in that order, each step taken at the first topic's stamps). A car needs
    `wheelbase_m` for a Twist motor topic (default: the robot's); a
    differential drive takes a Twist's (linear.x, angular.z) as it is.
    `pose_topic` (PoseStamped or Odometry) fills the poses (else zeros).
    `split_gap_s` starts a new demonstration wherever perception stamps are
    further apart (default: one demonstration per bag). Given no topic at all,
    the topics `write_bag` writes are read: psdm's (`PSDM_TOPICS`, the pose
    where the bag has it) or, for a laser robot, TurtleBot3's
    (`TURTLEBOT_TOPICS`, /odom required).
    """
    p = Path(path)
    where = str(p)
    drive = "ackermann" if robot is None else robot.drive
    dim = PERCEPTION_DIM if robot is None else robot.perception_dim
    if wheelbase_m is None and robot is not None and drive == "ackermann":
        wheelbase_m = float(robot.config["robot"]["wheelbase_m"])
    defaults = motor_topic is None and perception_topic is None and perception_topics is None
    laser_defaults = defaults and _is_laser(robot)
    if laser_defaults:
        motor_topic, perception_topic = TURTLEBOT_TOPICS["motor"], TURTLEBOT_TOPICS["perception"]
        pose_topic = TURTLEBOT_TOPICS["pose"] if pose_topic is None else pose_topic
    elif defaults:
        motor_topic, perception_topic = PSDM_TOPICS["motor"], PSDM_TOPICS["perception"]
    if motor_topic is None:
        raise LogError(f"{where}: give the motor topic (motor_topic=, on the command line --motor-topic)")
    if (perception_topic is None) == (perception_topics is None):
        raise LogError(
            f"{where}: give one of perception_topic= / --perception-topic (an array topic) or"
            f" perception_topics= / --perception-topics ({PERCEPTION_DIM} scalar topics)"
        )
    if perception_topics is not None and len(perception_topics) != PERCEPTION_DIM:
        raise LogError(f"{where}: perception_topics: expected {PERCEPTION_DIM} topics, got {len(perception_topics)}")
    if perception_topics is not None and dim != PERCEPTION_DIM:
        raise LogError(
            f"{where}: perception_topics: {PERCEPTION_DIM} scalar topics are the seed's car's;"
            f" this robot perceives {dim}"
        )
    if split_gap_s is not None and not split_gap_s > 0:
        raise LogError(f"{where}: split_gap_s: expected a positive number of seconds, got {split_gap_s}")
    if not p.exists():
        raise FileNotFoundError(f"{where}: no such bag")
    report = BagReport(where)
    try:
        reader = AnyReader([p], default_typestore=typestore())
        reader.open()
    except Exception as e:
        raise LogError(f"{where}: not a readable ROS bag ({type(e).__name__}: {e})") from None
    if defaults and pose_topic is None and any(c.topic == PSDM_TOPICS["pose"] for c in reader.connections):
        pose_topic = PSDM_TOPICS["pose"]
    scans = None
    try:
        if perception_topic is not None:
            kinds = (*ARRAYS, LASER) if _is_laser(robot) else ARRAYS
            msgs, kind, t = _series(reader, perception_topic, kinds, "perception", where, report)
            if kind == LASER:
                P, scans = _scans(msgs, robot, where, perception_topic)
            else:
                rows = [np.asarray(m.data, dtype=np.float64) for m in msgs]
                bad = [i for i, r in enumerate(rows) if r.shape != (dim,)]
                if bad:
                    size = rows[bad[0]].size
                    raise LogError(
                        f"{where}: topic {perception_topic!r} message {bad[0]} has {size} values; "
                        f"a perception has {dim}"
                    )
                P = np.stack(rows)
        else:
            assert perception_topics is not None
            columns, t, keep = [], np.empty(0), np.empty(0, dtype=bool)
            for i, topic in enumerate(perception_topics):
                msgs, kind, s = _series(reader, topic, tuple(SCALARS), "perception", where, report)
                values = np.array([float(getattr(m, SCALARS[kind])) for m in msgs])
                if i == 0:
                    t, keep = s, np.ones(len(s), dtype=bool)
                    columns.append(values)
                    continue
                j = _last_at(s, t)
                keep &= j >= 0
                columns.append(values[np.maximum(j, 0)])
            P = np.stack(columns, axis=1)
            report.dropped_steps += int((~keep).sum())
            P, t = P[keep], t[keep]
        mmsgs, mtype, mt = _series(reader, motor_topic, MOTORS, "motor", where, report)
        motors = _motors(mmsgs, mtype, wheelbase_m, where, motor_topic, drive)
        j = _last_at(mt, t)
        keep = j >= 0
        poses = np.zeros((len(t), 3))
        if pose_topic is not None:
            pmsgs, _, pt = _series(reader, pose_topic, POSES, "pose", where, report)
            k = _last_at(pt, t)
            keep &= k >= 0
            poses = np.array([_pose(pmsgs[i]) for i in np.maximum(k, 0)]).reshape(len(t), 3)
        report.dropped_steps += int((~keep).sum())
        P, M, poses, t = P[keep], motors[np.maximum(j, 0)][keep], poses[keep], t[keep]
        scans = None if scans is None else scans[keep]
    finally:
        reader.close()
    if len(t) == 0:
        raise LogError(f"{where}: no perception step has a motor command before it (the motor topic starts too late)")
    intervals = np.diff(t)
    report.longest_interval_s = float(intervals.max()) if len(intervals) else 0.0
    cuts = [0]
    if split_gap_s is not None:
        for gap in np.flatnonzero(intervals > split_gap_s).tolist():
            report.gaps.append((float(t[gap] - t[0]), float(intervals[gap])))
            cuts.append(gap + 1)
    cuts.append(len(t))
    demos = []
    body: dict[str, Any] = {} if robot is None else {"layout": robot.perception_layout, "drive": drive}
    for a, b in zip(cuts[:-1], cuts[1:], strict=True):
        raw = None if scans is None else scans[a:b]
        try:
            demos.append(Demonstration(P[a:b], M[a:b], pose=poses[a:b], time=t[a:b] - t[a], scans=raw, **body))
        except PsdmError as e:
            raise LogError(f"{where}: {e}") from None
    return BagRead(demos, report)


def load_bag(path: str | os.PathLike[str], **kw: Any) -> list[Demonstration]:
    """The demonstrations of `read_bag` (the same keywords), without the report."""
    return read_bag(path, **kw).demonstrations


def _scans(msgs: list[Any], robot: Any, where: str, topic: str) -> tuple[_F64, _F64]:
    """The perception (T, bins) and the raw ranges (T, beams) of LaserScan
    messages, as the robot's scanner makes them; one error for a scan of another
    beam count or other angles, and for a NaN range."""
    amin, _, inc, _, _ = _scan_geometry(robot)
    beams = len(robot.scan_angles)
    for i, m in enumerate(msgs):
        if len(m.ranges) != beams:
            raise LogError(
                f"{where}: topic {topic!r} scan {i} has {len(m.ranges)} ranges; the robot's scanner has {beams}"
            )
        if (
            abs(float(m.angle_increment) - inc) > 1e-4
            or abs(math.remainder(float(m.angle_min) - amin, math.tau)) > 1e-4
        ):
            raise LogError(
                f"{where}: topic {topic!r} scan {i} has angle_min {float(m.angle_min):.4f}, increment "
                f"{float(m.angle_increment):.5f} rad; the robot's scanner has {amin:.4f}, {inc:.5f}"
            )
    raw = np.stack([np.asarray(m.ranges, dtype=np.float64) for m in msgs])
    try:
        return robot.perceive_scans(raw), raw
    except PsdmError as e:  # a NaN range, REP 117's invalid reading
        raise LogError(f"{where}: topic {topic!r}: {str(e).removeprefix('scans: ')}") from None


def _motors(msgs: list[Any], kind: str, wheelbase_m: float | None, where: str, topic: str, drive: str) -> _F64:
    if drive == "differential":
        if kind not in TWISTS:
            raise LogError(f"{where}: motor topic {topic!r} carries {kind}; a differential drive's is a Twist")
        tws = [m.twist if kind.endswith("Stamped") else m for m in msgs]
        return np.array([[float(tw.linear.x), float(tw.angular.z)] for tw in tws])
    if kind == "ackermann_msgs/msg/AckermannDriveStamped":
        return np.array([[float(m.drive.speed), float(m.drive.steering_angle)] for m in msgs])
    if wheelbase_m is None or not wheelbase_m > 0:
        raise LogError(
            f"{where}: motor topic {topic!r} carries {kind}: give wheelbase_m (the car's axle distance, m) "
            "to turn its yaw rate into steering"
        )
    out, steer = [], 0.0
    for m in msgs:
        tw = m.twist if kind.endswith("Stamped") else m
        v, w = float(tw.linear.x), float(tw.angular.z)
        # delta = atan(L w / v); standing still (|v| < STILL_M_PER_S) keeps the last steering.
        if abs(v) >= STILL_M_PER_S:
            steer = math.atan(wheelbase_m * w / v)
        out.append([v, steer])
    return np.array(out)


def _pose(msg: Any) -> tuple[float, float, float]:
    # An Odometry's pose is a PoseWithCovariance: its .pose is the Pose.
    pose = msg.pose.pose if hasattr(msg, "child_frame_id") else msg.pose
    q = pose.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    return (float(pose.position.x), float(pose.position.y), yaw)


def write_bag(
    demos: Sequence[Demonstration],
    path: str | os.PathLike[str],
    *,
    storage: str = "mcap",
    gap_s: float = 10.0,
    frame: str = "world",
    child_frame: str = "base_link",
    robot: Any = None,
) -> None:
    """Writes demonstrations as a ROS 2 bag directory (`storage` "mcap" or "sqlite3").

    The seed's car: /psdm/perception (Float64MultiArray, 16 values), /psdm/motor
    (AckermannDriveStamped: speed, steering_angle), /psdm/pose (PoseStamped in
    `frame`) and /tf (`frame` -> `child_frame`). A differential robot with a
    laser scanner (`robot`, the arena whose body it is; the demonstrations need
    their raw `scans`): TurtleBot3's topics, /scan (LaserScan in base_scan),
    /cmd_vel (Twist), /odom (Odometry, odom -> base_footprint), /tf (odom ->
    base_footprint) and /tf_static (base_footprint -> base_scan).
    Demonstrations follow each other `gap_s` apart, so `read_bag(...,
    split_gap_s=...)` with a smaller limit splits them again. Written to a
    temporary directory first, then renamed.
    """
    if storage not in ("mcap", "sqlite3"):
        raise LogError(f"{path}: storage: expected 'mcap' or 'sqlite3', got {storage!r}")
    out = Path(path)
    if out.exists():
        raise LogError(f"{out}: exists; a bag is a new directory")
    laser = [d.drive == "differential" and range_only(d.layout) for d in demos]
    if any(laser):
        if not all(laser) or not _is_laser(robot) or robot.drive != "differential":
            raise LogError(
                f"{out}: a laser robot's demonstrations are written with robot= its arena (a differential "
                "drive with a range finder), all of them alike"
            )
        missing = [i for i, d in enumerate(demos) if d.scans is None]
        if missing:
            raise LogError(
                f"{out}: demonstration {missing[0]} has no raw scans (a log keeps only the bins); "
                "record it with psdm record --bag, or arena.record()"
            )
    elif any(d.perception.shape[1] != PERCEPTION_DIM or d.drive != "ackermann" for d in demos):
        raise LogError(f"{out}: a bag holds the seed's car's demonstrations or a laser robot's, not this body's")
    store = typestore()
    T = store.types
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    parent = out.parent if str(out.parent) else Path(".")
    tmp_root = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=parent))
    tmp = tmp_root / out.name
    try:
        if any(laser):
            with Writer(tmp, version=9, storage_plugin=plugin) as w:
                _write_turtlebot(w, store, demos, robot, gap_s)
            os.replace(tmp, out)
            return
        with Writer(tmp, version=9, storage_plugin=plugin) as w:
            kinds = ("std_msgs/msg/Float64MultiArray", "ackermann_msgs/msg/AckermannDriveStamped")
            c_p = w.add_connection(PSDM_TOPICS["perception"], kinds[0], typestore=store)
            c_m = w.add_connection(PSDM_TOPICS["motor"], kinds[1], typestore=store)
            c_pose = w.add_connection(PSDM_TOPICS["pose"], "geometry_msgs/msg/PoseStamped", typestore=store)
            c_tf = w.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=store)
            base = 0.0
            for d in demos:
                for i in range(len(d)):
                    ts = base + float(d.time[i])
                    ns = round(ts * 1e9)
                    stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
                    header = T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)
                    layout = T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
                    perception = T["std_msgs/msg/Float64MultiArray"](layout=layout, data=np.asarray(d.perception[i]))
                    speed, steer = (float(v) for v in d.motor[i])
                    drive = T["ackermann_msgs/msg/AckermannDrive"](
                        steering_angle=steer, steering_angle_velocity=0.0, speed=speed, acceleration=0.0, jerk=0.0
                    )
                    motor = T["ackermann_msgs/msg/AckermannDriveStamped"](header=header, drive=drive)
                    x, y, th = (float(v) for v in d.pose[i])
                    q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(th / 2), w=math.cos(th / 2))
                    pt = T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0)
                    pose = T["geometry_msgs/msg/PoseStamped"](
                        header=header, pose=T["geometry_msgs/msg/Pose"](position=pt, orientation=q)
                    )
                    tr = T["geometry_msgs/msg/Transform"](
                        translation=T["geometry_msgs/msg/Vector3"](x=x, y=y, z=0.0), rotation=q
                    )
                    tf = T["tf2_msgs/msg/TFMessage"](
                        transforms=[
                            T["geometry_msgs/msg/TransformStamped"](
                                header=header, child_frame_id=child_frame, transform=tr
                            )
                        ]
                    )
                    for conn, msg in ((c_p, perception), (c_m, motor), (c_pose, pose), (c_tf, tf)):
                        w.write(conn, ns, store.serialize_cdr(msg, conn.msgtype))
                base += float(d.time[-1]) + gap_s if len(d) else 0.0
        os.replace(tmp, out)
    finally:
        shutil.rmtree(tmp_root, ignore_errors=True)


def _write_turtlebot(w: Any, store: Any, demos: Sequence[Demonstration], robot: Any, gap_s: float) -> None:
    """A laser robot's demonstrations on TurtleBot3's topics and frames."""
    T = store.types
    amin, amax, inc, rmin, rmax = _scan_geometry(robot)
    dt = float(robot.config["robot"]["dt_secs"])
    c_scan = w.add_connection(TURTLEBOT_TOPICS["perception"], LASER, typestore=store)
    c_cmd = w.add_connection(TURTLEBOT_TOPICS["motor"], "geometry_msgs/msg/Twist", typestore=store)
    c_odom = w.add_connection(TURTLEBOT_TOPICS["pose"], ODOMETRY, typestore=store)
    c_tf = w.add_connection("/tf", "tf2_msgs/msg/TFMessage", typestore=store)
    c_static = w.add_connection("/tf_static", "tf2_msgs/msg/TFMessage", typestore=store)

    def vec(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> Any:
        return T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z)

    def header(ns: int, frame: str) -> Any:
        stamp = T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)
        return T["std_msgs/msg/Header"](stamp=stamp, frame_id=frame)

    def transform(ns: int, parent: str, child: str, x: float, y: float, q: Any) -> Any:
        tr = T["geometry_msgs/msg/Transform"](translation=vec(x, y), rotation=q)
        return T["geometry_msgs/msg/TransformStamped"](header=header(ns, parent), child_frame_id=child, transform=tr)

    level = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    # The scanner sits at the body centre, body_offset_m ahead of the axle midpoint.
    offset = float(robot.config["robot"]["body_offset_m"])
    static = T["tf2_msgs/msg/TFMessage"](transforms=[transform(0, "base_footprint", "base_scan", offset, 0.0, level)])
    w.write(c_static, 0, store.serialize_cdr(static, c_static.msgtype))
    zeros36 = np.zeros(36)
    base = 0.0
    for d in demos:
        scans = np.asarray(d.scans, dtype=np.float32)
        for i in range(len(d)):
            ns = round((base + float(d.time[i])) * 1e9)
            scan = T[LASER](
                header=header(ns, "base_scan"),
                angle_min=amin,
                angle_max=amax,
                angle_increment=inc,
                time_increment=0.0,
                scan_time=dt,
                range_min=rmin,
                range_max=rmax,
                ranges=scans[i],
                intensities=np.zeros(0, dtype=np.float32),
            )
            v, omega = (float(x) for x in d.motor[i])
            twist = T["geometry_msgs/msg/Twist"](linear=vec(v), angular=vec(z=omega))
            x, y, th = (float(c) for c in d.pose[i])
            q = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=math.sin(th / 2), w=math.cos(th / 2))
            pose = T["geometry_msgs/msg/Pose"](position=T["geometry_msgs/msg/Point"](x=x, y=y, z=0.0), orientation=q)
            odom = T[ODOMETRY](
                header=header(ns, "odom"),
                child_frame_id="base_footprint",
                pose=T["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=zeros36),
                twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=zeros36),
            )
            tf = T["tf2_msgs/msg/TFMessage"](transforms=[transform(ns, "odom", "base_footprint", x, y, q)])
            for conn, msg in ((c_scan, scan), (c_cmd, twist), (c_odom, odom), (c_tf, tf)):
                w.write(conn, ns, store.serialize_cdr(msg, conn.msgtype))
        base += float(d.time[-1]) + gap_s if len(d) else 0.0
