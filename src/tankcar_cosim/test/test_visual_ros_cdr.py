"""visual/ros_cdr against rclpy's serializer (the generated type support: rosidl + Fast CDR,
not this code): for every standard type of the visual channel, random scene values give the
bytes of ``serialize_message`` of the message rclpy builds from the same values, at every
byte that is not an alignment gap (rclpy leaves gaps uninitialized; ours are zero), and
``deserialize_message`` reads our bytes back to that message: so each function puts each
value in its field. The hand-written MarkerArray fast path equals the generated codec."""

from __future__ import annotations

import math

import numpy as np
import pytest

pytest.importorskip("rclpy")

from geometry_msgs.msg import (  # noqa: E402
    Point,
    Pose,
    PoseArray,
    PoseStamped,
    TransformStamped,
    WrenchStamped,
)
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402
from std_msgs.msg import ColorRGBA, Float64MultiArray, MultiArrayDimension  # noqa: E402
from visualization_msgs.msg import Marker, MarkerArray  # noqa: E402

from tankcar_cosim.pytest_plugin import needs_workspace  # noqa: E402
from tankcar_cosim.visual import ros_cdr  # noqa: E402

pytestmark = needs_workspace


def assert_same_bytes(ours: bytes, ros_message) -> None:
    """Our sample is rclpy's but for gap bytes (zero in ours), zero-padded to 4 bytes
    (serialize_message may end a few bytes early or late), and reads back equal."""
    reference = serialize_message(ros_message)
    assert len(ours) % 4 == 0 and len(reference) >= len(ours) - 3
    common = min(len(ours), len(reference))
    pairs = zip(ours[:common], reference[:common], strict=True)
    assert all(a == b or a == 0 for a, b in pairs)
    assert not any(ours[common:])
    assert deserialize_message(ours, type(ros_message)) == ros_message


def _text(rng) -> str:
    return "é" * int(rng.integers(0, 3)) + "x" * int(rng.integers(0, 7))


def _stamp(rng) -> int:
    return int(rng.integers(0, 2**31)) * 1_000_000_000 + int(rng.integers(0, 10**9))


def _ros_pose(position, orientation) -> Pose:
    pose = Pose()
    pose.position.x, pose.position.y, pose.position.z = (float(v) for v in position)
    (
        pose.orientation.x,
        pose.orientation.y,
        pose.orientation.z,
        pose.orientation.w,
    ) = (float(v) for v in orientation)
    return pose


def _header(message, stamp: int, frame_id: str) -> None:
    message.header.stamp.sec, message.header.stamp.nanosec = divmod(stamp, 1_000_000_000)
    message.header.frame_id = frame_id


def random_marker(rng) -> ros_cdr.Marker:
    count = int(rng.integers(0, 4))
    return ros_cdr.Marker(
        ns=_text(rng),
        id=int(rng.integers(-100, 100)),
        type=int(rng.integers(0, 12)),
        position=tuple(rng.normal(size=3)),
        orientation=tuple(rng.normal(size=4)),
        scale=tuple(rng.random(3)),
        color=tuple(float(np.float32(v)) for v in rng.random(4)),
        points=rng.normal(size=(count, 3)),
        text=_text(rng),
        action=int(rng.integers(0, 4)),
        frame_locked=bool(rng.random() > 0.5),
    )


def ros_marker(marker: ros_cdr.Marker, stamp: int, frame_id: str) -> Marker:
    message = Marker()
    _header(message, stamp, frame_id)
    message.ns, message.id, message.type, message.action = (
        marker.ns,
        marker.id,
        marker.type,
        marker.action,
    )
    message.pose = _ros_pose(marker.position, marker.orientation)
    message.scale.x, message.scale.y, message.scale.z = (float(v) for v in marker.scale)
    message.color = ColorRGBA(
        r=marker.color[0], g=marker.color[1], b=marker.color[2], a=marker.color[3]
    )
    message.frame_locked = marker.frame_locked
    message.points = [Point(x=float(p[0]), y=float(p[1]), z=float(p[2])) for p in marker.points]
    message.text = marker.text
    return message


def test_marker_array_bytes_equal_rclpy():
    rng = np.random.default_rng(3)
    for _ in range(30):
        markers = [random_marker(rng) for _ in range(int(rng.integers(0, 4)))]
        stamp, frame_id = _stamp(rng), _text(rng)
        data = ros_cdr.marker_array(markers, stamp, frame_id)
        reference = MarkerArray(markers=[ros_marker(m, stamp, frame_id) for m in markers])
        assert_same_bytes(data, reference)
        # the hand-written fast path writes what the generated codec writes
        assert data == ros_cdr.encode_marker_array(markers, stamp, frame_id)


def test_poses_wrench_and_arrays_equal_rclpy():
    rng = np.random.default_rng(5)
    for _ in range(30):
        stamp, frame_id = _stamp(rng), _text(rng)
        position, orientation = rng.normal(size=3), rng.normal(size=4)
        message = PoseStamped(pose=_ros_pose(position, orientation))
        _header(message, stamp, frame_id)
        assert_same_bytes(
            ros_cdr.pose_stamped(stamp, frame_id, position, orientation),
            message,
        )
        poses = [(rng.normal(size=3), rng.normal(size=4)) for _ in range(int(rng.integers(0, 4)))]
        message = PoseArray(poses=[_ros_pose(p, q) for p, q in poses])
        _header(message, stamp, frame_id)
        assert_same_bytes(ros_cdr.pose_array(stamp, frame_id, poses), message)
        message = TransformStamped(child_frame_id=_text(rng))
        _header(message, stamp, frame_id)
        t = message.transform
        t.translation.x, t.translation.y, t.translation.z = (float(v) for v in position)
        t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w = (float(v) for v in orientation)
        assert_same_bytes(
            ros_cdr.transform_stamped(
                stamp, frame_id, message.child_frame_id, position, orientation
            ),
            message,
        )
        force, torque = rng.normal(size=3), rng.normal(size=3)
        message = WrenchStamped()
        _header(message, stamp, frame_id)
        message.wrench.force.x, message.wrench.force.y, message.wrench.force.z = force
        message.wrench.torque.x, message.wrench.torque.y, message.wrench.torque.z = torque
        assert_same_bytes(ros_cdr.wrench_stamped(stamp, frame_id, force, torque), message)
        values = list(rng.normal(size=int(rng.integers(0, 9))))
        label = _text(rng)
        message = Float64MultiArray(data=values)
        message.layout.dim = [
            MultiArrayDimension(label=label, size=len(values), stride=len(values))
        ]
        assert_same_bytes(ros_cdr.float64_multi_array(label, values), message)
        back = deserialize_message(ros_cdr.float64_multi_array(label, values), Float64MultiArray)
        assert list(back.data) == values and back.layout.dim[0].label == label


def test_stamps_floor_to_seconds_and_nanoseconds():
    """builtin_interfaces/Time: sec = floor(t / 1e9), nanosec = the rest."""
    data = ros_cdr.pose_stamped(3_999_999_999, "world", (0, 0, 0), ros_cdr.IDENTITY)
    stamp = deserialize_message(data, PoseStamped).header.stamp
    assert (stamp.sec, stamp.nanosec) == (3, 999_999_999)
    assert math.isclose(deserialize_message(data, PoseStamped).pose.orientation.w, 1.0)
