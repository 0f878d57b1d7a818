"""CDR of the standard ROS message types of the visual channel. No ROS import.

The visual channel (:mod:`tankcar_cosim.visual.scene`) is written by the recorder and by
the in-process runner, and the two bags must hold the same bytes; so both encode here,
from plain Python values, instead of one filling rclpy messages. Types encoded:
``std_msgs/Float64MultiArray``, ``geometry_msgs/PoseStamped``, ``geometry_msgs/PoseArray``,
``geometry_msgs/TransformStamped``, ``geometry_msgs/WrenchStamped`` and
``visualization_msgs/MarkerArray`` (every field of each ``Marker``, the nested
``sensor_msgs/CompressedImage`` texture and ``MeshFile`` left empty).

The bytes come from the codecs the CDR layer (:mod:`tankcar_cosim.cdr`, wire format
there) generates from the installed definitions, which ``test_cosim_cdr.py`` checks
against rclpy for each of these types; this module maps the scene's values onto the
messages' fields (``test_visual_ros_cdr.py``: the same messages as rclpy's). Poses and
points go to the codec as numpy arrays (one copy for all of them, not one object each).

One hand-written fast path: :func:`marker_array` (some 45 markers a frame) writes each
Marker with a few appends and prebuilt tails for its empty fields, 2.5 times faster than
the generated codec given a message object per marker (docs/cosim.md, "Visual channel");
``test_visual_ros_cdr.py`` checks it against :func:`marker_array_message` encoded by the
layer, byte for byte.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from tankcar_cosim.cdr import codec, installed_layouts

_MARKER_ARRAY = codec("visualization_msgs/msg/MarkerArray")
_POSE_STAMPED = codec("geometry_msgs/msg/PoseStamped")
_POSE_ARRAY = codec("geometry_msgs/msg/PoseArray")
_TRANSFORM_STAMPED = codec("geometry_msgs/msg/TransformStamped")
_WRENCH_STAMPED = codec("geometry_msgs/msg/WrenchStamped")
_FLOAT64_MULTI_ARRAY = codec("std_msgs/msg/Float64MultiArray")


_MARKER_TYPES = _MARKER_ARRAY.factories  # the message types a MarkerArray holds
_MARKER = _MARKER_TYPES["visualization_msgs/msg/Marker"]
_HEADER = _MARKER_TYPES["std_msgs/msg/Header"]
_TIME = _MARKER_TYPES["builtin_interfaces/msg/Time"]
_DURATION = _MARKER_TYPES["builtin_interfaces/msg/Duration"]
_POSE = _MARKER_TYPES["geometry_msgs/msg/Pose"]
_POINT = _MARKER_TYPES["geometry_msgs/msg/Point"]
_QUATERNION = _MARKER_TYPES["geometry_msgs/msg/Quaternion"]
_VECTOR3 = _MARKER_TYPES["geometry_msgs/msg/Vector3"]
_COLOR = _MARKER_TYPES["std_msgs/msg/ColorRGBA"]
_TEXTURE = _MARKER_TYPES["sensor_msgs/msg/CompressedImage"]
_MESH_FILE = _MARKER_TYPES["visualization_msgs/msg/MeshFile"]
_TRANSFORM = _TRANSFORM_STAMPED.factories["geometry_msgs/msg/Transform"]
_WRENCH = _WRENCH_STAMPED.factories["geometry_msgs/msg/Wrench"]
_MULTI_ARRAY_LAYOUT = _FLOAT64_MULTI_ARRAY.factories["std_msgs/msg/MultiArrayLayout"]
_DIMENSION = _FLOAT64_MULTI_ARRAY.factories["std_msgs/msg/MultiArrayDimension"]

# Marker.type and Marker.action: the constants of visualization_msgs/msg/Marker.msg
_MARKER_CONSTANTS = {
    constant.name: constant.value
    for constant in installed_layouts("visualization_msgs/msg/Marker")[
        "visualization_msgs/msg/Marker"
    ].constants
}
ARROW = _MARKER_CONSTANTS["ARROW"]
CUBE = _MARKER_CONSTANTS["CUBE"]
SPHERE = _MARKER_CONSTANTS["SPHERE"]
CYLINDER = _MARKER_CONSTANTS["CYLINDER"]
LINE_STRIP = _MARKER_CONSTANTS["LINE_STRIP"]
LINE_LIST = _MARKER_CONSTANTS["LINE_LIST"]
TEXT_VIEW_FACING = _MARKER_CONSTANTS["TEXT_VIEW_FACING"]
TRIANGLE_LIST = _MARKER_CONSTANTS["TRIANGLE_LIST"]
ADD = _MARKER_CONSTANTS["ADD"]
DELETEALL = _MARKER_CONSTANTS["DELETEALL"]

IDENTITY = (0.0, 0.0, 0.0, 1.0)  # quaternion x, y, z, w

_NANOSECONDS = 1_000_000_000
_LIFETIME = _DURATION(0, 0)  # until replaced (every frame replaces every marker)
_NO_TEXTURE = _TEXTURE(_HEADER(_TIME(0, 0), ""), "", np.zeros(0, np.uint8))
_NO_MESH = _MESH_FILE("", np.zeros(0, np.uint8))
_NO_COLORS = np.zeros((0, 4), np.float32)
_NO_UV = np.zeros((0, 2), np.float32)


@dataclass
class Marker:
    """The fields of visualization_msgs/Marker that the scene sets (the rest stay empty)."""

    ns: str
    id: int
    type: int
    position: tuple[float, float, float] = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = IDENTITY
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)
    color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    points: np.ndarray | Sequence[Sequence[float]] = field(default_factory=tuple)  # (n, 3)
    text: str = ""
    action: int = ADD
    frame_locked: bool = False


def header(stamp_ns: int, frame_id: str):
    """std_msgs/Header; builtin_interfaces/Time from integer nanoseconds (sec floors)."""
    return _HEADER(_TIME(*divmod(int(stamp_ns), _NANOSECONDS)), frame_id)


def _pose(position: Sequence[float], orientation: Sequence[float]):
    return _POSE(_POINT(*position), _QUATERNION(*orientation))


def marker_message(marker: Marker, marker_header):
    """The visualization_msgs/Marker of a scene marker (values as the codec takes them)."""
    points = marker.points
    if not isinstance(points, np.ndarray):
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    return _MARKER(
        marker_header,
        marker.ns,
        marker.id,
        marker.type,
        marker.action,
        _pose(marker.position, marker.orientation),
        _VECTOR3(*marker.scale),
        _COLOR(*marker.color),
        _LIFETIME,
        marker.frame_locked,
        points,
        _NO_COLORS,
        "",  # texture_resource
        _NO_TEXTURE,
        _NO_UV,
        marker.text,
        "",  # mesh_resource
        _NO_MESH,
        False,  # mesh_use_embedded_materials
    )


def marker_array_message(markers: Sequence[Marker], stamp_ns: int, frame_id: str) -> list:
    """The ``markers`` field of the visualization_msgs/MarkerArray of scene markers."""
    marker_header = header(stamp_ns, frame_id)
    return [marker_message(marker, marker_header) for marker in markers]


def encode_marker_array(markers: Sequence[Marker], stamp_ns: int, frame_id: str) -> bytes:
    """:func:`marker_array` through the generated codec (the reference of the fast path)."""
    return _MARKER_ARRAY.encode_fields(marker_array_message(markers, stamp_ns, frame_id))


# --- the fast path of marker_array -------------------------------------------------------
# Offsets are counted from the end of the 4-byte CDR header (len(buffer) - 4).
_U32 = struct.Struct("<I")
_HEAD_TIME = struct.Struct("<iI")
_I32X3 = struct.Struct("<3i")
# pose (7 float64), scale (3 float64), color (4 float32), lifetime (int32 0, uint32 0)
_BODY = struct.Struct("<10d4f8x")
# colors (0), texture_resource "", texture.header (stamp 0, frame_id ""), texture.format "",
# texture.data (0), uv_coordinates (0); then after the text: mesh_resource "",
# mesh_file.filename "", mesh_file.data (0), mesh_use_embedded_materials false
_EMPTY = b"\x01\x00\x00\x00\x00"  # a string "": length 1, the NUL
_TAIL_BEFORE_TEXT = (
    bytes(4) + _EMPTY + bytes(3) + bytes(8) + _EMPTY + bytes(3) + _EMPTY + bytes(3) + bytes(8)
)
_TAIL_AFTER_TEXT = _EMPTY + bytes(3) + _EMPTY + bytes(3) + bytes(4) + b"\x00"


def _header_bytes(stamp_ns: int, frame_id: str) -> bytes:
    """std_msgs/Header from a 4-aligned offset (no 8-byte field: the same bytes anywhere)."""
    sec, nanosec = divmod(int(stamp_ns), _NANOSECONDS)
    frame = frame_id.encode()
    return _HEAD_TIME.pack(sec, nanosec) + _U32.pack(len(frame) + 1) + frame + b"\x00"


def _put_marker(buffer: bytearray, marker: Marker, header_bytes: bytes) -> None:
    """One Marker: pad to 4, header, ns, 3 int32, then from an 8-aligned offset pose and
    scale (10 float64), color (4 float32), lifetime 0, the bool; the points; the tail, which
    starts 4-aligned and holds no 8-byte field, so its layout is fixed but for the text."""
    buffer.extend(bytes(-(len(buffer) - 4) & 3))
    buffer += header_bytes
    buffer.extend(bytes(-(len(buffer) - 4) & 3))
    ns = marker.ns.encode()
    buffer += _U32.pack(len(ns) + 1)
    buffer += ns
    buffer.append(0)
    buffer.extend(bytes(-(len(buffer) - 4) & 3))
    buffer += _I32X3.pack(marker.id, marker.type, marker.action)
    buffer.extend(bytes(-(len(buffer) - 4) & 7))
    buffer += _BODY.pack(*marker.position, *marker.orientation, *marker.scale, *marker.color)
    buffer.append(1 if marker.frame_locked else 0)
    points = np.ascontiguousarray(marker.points, dtype="<f8").reshape(-1)
    buffer.extend(bytes(-(len(buffer) - 4) & 3))
    buffer += _U32.pack(points.size // 3)
    if points.size:
        buffer.extend(bytes(-(len(buffer) - 4) & 7))
        buffer += points.tobytes()
    buffer += _TAIL_BEFORE_TEXT
    text = marker.text.encode()
    buffer += _U32.pack(len(text) + 1)
    buffer += text
    buffer.append(0)
    buffer.extend(bytes(-(len(buffer) - 4) & 3))
    buffer += _TAIL_AFTER_TEXT


def marker_array(markers: Sequence[Marker], stamp_ns: int, frame_id: str) -> bytes:
    """visualization_msgs/MarkerArray, every marker with the same header."""
    buffer = bytearray(b"\x00\x01\x00\x00")
    buffer += _U32.pack(len(markers))
    header_bytes = _header_bytes(stamp_ns, frame_id)
    for marker in markers:
        _put_marker(buffer, marker, header_bytes)
    buffer.extend(bytes(-len(buffer) & 3))
    return bytes(buffer)


def pose_stamped(
    stamp_ns: int, frame_id: str, position: Sequence[float], orientation: Sequence[float]
) -> bytes:
    return _POSE_STAMPED.encode_fields(header(stamp_ns, frame_id), _pose(position, orientation))


def pose_array(
    stamp_ns: int, frame_id: str, poses: Sequence[tuple[Sequence[float], Sequence[float]]]
) -> bytes:
    """geometry_msgs/PoseArray of (position, orientation) pairs."""
    values = np.array([(*position, *orientation) for position, orientation in poses])
    return _POSE_ARRAY.encode_fields(header(stamp_ns, frame_id), values.reshape(-1, 7))


def transform_stamped(
    stamp_ns: int,
    frame_id: str,
    child_frame_id: str,
    translation: Sequence[float],
    rotation: Sequence[float],
) -> bytes:
    transform = _TRANSFORM(_VECTOR3(*translation), _QUATERNION(*rotation))
    return _TRANSFORM_STAMPED.encode_fields(header(stamp_ns, frame_id), child_frame_id, transform)


def wrench_stamped(
    stamp_ns: int, frame_id: str, force: Sequence[float], torque: Sequence[float]
) -> bytes:
    wrench = _WRENCH(_VECTOR3(*force), _VECTOR3(*torque))
    return _WRENCH_STAMPED.encode_fields(header(stamp_ns, frame_id), wrench)


def float64_multi_array(label: str, values: Sequence[float]) -> bytes:
    """std_msgs/Float64MultiArray with one dimension ``label`` (size = stride = count)."""
    count = len(values)
    layout = _MULTI_ARRAY_LAYOUT([_DIMENSION(label, count, count)], 0)
    return _FLOAT64_MULTI_ARRAY.encode_fields(layout, np.asarray(values, dtype=np.float64))
