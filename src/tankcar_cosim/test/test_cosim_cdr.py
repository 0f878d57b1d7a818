"""The CDR layer (tankcar_cosim.cdr) against rclpy's serializer, the generated type support
(rosidl + Fast CDR), which is the reference and shares no code with it.

For every tankcar_msgs type, every other type a codec of the tree writes (rosgraph_msgs/Clock,
the visual channel's std_msgs/geometry_msgs/visualization_msgs types) and standard types that
exercise the rest of the layout rules (bounded strings and sequences, float32, int8/int16,
byte, fixed uint8 arrays, sequences of messages), random values (empty and non-ASCII strings,
empty, short and long arrays) are encoded by the layer and by ``serialize_message`` and:

- our sample is what a publisher sends: zero-padded to 4 bytes, equal to rclpy's at every byte
  where ours is not zero (rclpy leaves alignment gaps uninitialized, so a byte may differ only
  in a gap) and ``deserialize_message`` reads it back to the same message, which pins every
  data byte (a misplaced field would read back different);
- decoding rclpy's sample gives the values back; ``zero_padding`` of rclpy's sample is ours.
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

pytest.importorskip("rclpy")

from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402

from tankcar_cosim.cdr import (  # noqa: E402
    CdrCodec,
    CdrDecodingError,
    CdrEncodingError,
    codec,
    installed_layouts,
    msg_text,
    parse_msg,
    zero_padding,
)
from tankcar_cosim.cdr.layout import installed_file, schema_layouts  # noqa: E402
from tankcar_cosim.pytest_plugin import needs_workspace  # noqa: E402

pytestmark = needs_workspace

TANKCAR_TYPES = sorted(
    f"tankcar_msgs/msg/{path.stem}"
    for path in installed_file("tankcar_msgs/msg/StepCommand", ".msg").parent.glob("*.msg")
)
OTHER_CODEC_TYPES = [
    "rosgraph_msgs/msg/Clock",
    "std_msgs/msg/Header",
    "std_msgs/msg/Float64MultiArray",
    "geometry_msgs/msg/PoseStamped",
    "geometry_msgs/msg/PoseArray",
    "geometry_msgs/msg/TransformStamped",
    "geometry_msgs/msg/WrenchStamped",
    "visualization_msgs/msg/Marker",
    "visualization_msgs/msg/MarkerArray",
]
LAYOUT_RULE_TYPES = [
    "shape_msgs/msg/SolidPrimitive",  # float64[<=3], uint8 + constants
    "rmw_dds_common/msg/NodeEntitiesInfo",  # string<=256, sequences of messages
    "sensor_msgs/msg/BatteryState",  # float32, float32[], string[]
    "sensor_msgs/msg/LaserScan",  # float32 scalars and sequences
    "sensor_msgs/msg/Joy",  # int32[]
    "nav_msgs/msg/OccupancyGrid",  # int8[], nested Pose after uint32
    "diagnostic_msgs/msg/DiagnosticArray",  # byte, nested sequences
    "unique_identifier_msgs/msg/UUID",  # uint8[16]
    "std_msgs/msg/Int16MultiArray",
    "std_msgs/msg/Char",
]
ALL_TYPES = TANKCAR_TYPES + OTHER_CODEC_TYPES + LAYOUT_RULE_TYPES

TEXT_ALPHABET = list("abcxyz_/ 09") + ["é", "ü", "漢", "∆"]
INTEGER_RANGES = {
    "byte": (0, 256),
    "char": (0, 256),
    "uint8": (0, 256),
    "int8": (-128, 128),
    "int16": (-(2**15), 2**15),
    "uint16": (0, 2**16),
    "int32": (-(2**31), 2**31),
    "uint32": (0, 2**32),
    "int64": (-(2**63), 2**63),
    "uint64": (0, 2**64),
}
NUMPY_ELEMENT = {
    "float64": np.float64,
    "float32": np.float32,
    "bool": np.bool_,
    **{
        name: np.dtype(name if name not in ("byte", "char") else "uint8") for name in INTEGER_RANGES
    },
}


def _text(rng, bound=None) -> str:
    if bound is not None:  # bounded strings count bytes: ASCII only
        return "b" * int(rng.integers(0, bound + 1))
    return "".join(rng.choice(TEXT_ALPHABET, int(rng.choice([0, 1, 2, 3, 5, 8, 13]))))


def _scalar(rng, primitive: str):
    if primitive == "bool":
        return bool(rng.random() > 0.5)
    if primitive == "float64":
        return float(rng.normal() * 10.0 ** int(rng.integers(-300, 300)))
    if primitive == "float32":
        return float(np.float32(rng.normal() * 10.0 ** int(rng.integers(-30, 30))))
    low, high = INTEGER_RANGES[primitive]
    return int(rng.integers(low, high, dtype=np.uint64 if primitive == "uint64" else np.int64))


def _count(rng, field) -> int:
    if field.array == "fixed":
        return field.count
    bound = field.count if field.count is not None else 40
    return int(rng.choice([c for c in (0, 1, 2, 3, 7, 40) if c <= bound] or [0]))


def random_message(type_codec: CdrCodec, type_name: str, rng):
    """Random values of ``type_name`` as the codec takes and gives them."""
    layout = installed_layouts(type_codec.type_name)[type_name]
    values = []
    for field in layout.fields:
        if not field.array:
            if field.type == "string":
                values.append(_text(rng, field.string_bound))
            elif field.is_primitive:
                values.append(_scalar(rng, field.type))
            else:
                values.append(random_message(type_codec, field.type, rng))
            continue
        count = _count(rng, field)
        if field.type == "string":
            values.append([_text(rng, field.string_bound) for _ in range(count)])
        elif not field.is_primitive:
            values.append([random_message(type_codec, field.type, rng) for _ in range(count)])
        else:
            items = [_scalar(rng, field.type) for _ in range(count)]
            values.append(np.array(items, dtype=NUMPY_ELEMENT[field.type]))
    return type_codec.factories[type_name](*values)


def _ros_class(type_name: str):
    package, _, name = type_name.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


def to_ros(type_codec: CdrCodec, type_name: str, value):
    """The rclpy message of the same values, field by field."""
    message = _ros_class(type_name)()
    for field in installed_layouts(type_codec.type_name)[type_name].fields:
        item = getattr(value, field.name)
        if not field.is_primitive:
            if field.array:
                item = [to_ros(type_codec, field.type, element) for element in item]
            else:
                item = to_ros(type_codec, field.type, item)
        elif field.type == "byte":
            item = [bytes([v]) for v in item.tolist()] if field.array else bytes([item])
        elif field.array and field.type != "string":
            item = item.tolist() if field.type == "bool" or field.array == "sequence" else item
        setattr(message, field.name, item)
    return message


def assert_same_values(expected, actual, where: str) -> None:
    if isinstance(expected, np.ndarray):
        assert isinstance(actual, np.ndarray), where
        assert actual.dtype == expected.dtype and actual.shape == expected.shape, where
        assert actual.tobytes() == expected.tobytes(), where
        assert actual.flags.writeable, where
    elif isinstance(expected, list):
        assert isinstance(actual, list) and len(actual) == len(expected), where
        for index, (a, b) in enumerate(zip(expected, actual, strict=True)):
            assert_same_values(a, b, f"{where}[{index}]")
    elif hasattr(expected, "_fields"):
        assert type(actual) is type(expected), where
        for name in expected._fields:
            assert_same_values(getattr(expected, name), getattr(actual, name), f"{where}.{name}")
    else:
        assert type(actual) is type(expected) and actual == expected, where


@pytest.mark.parametrize("type_name", ALL_TYPES)
def test_codec_equals_rclpy_byte_for_byte(type_name):
    rng = np.random.default_rng(sum(type_name.encode()))
    type_codec = codec(type_name)
    ros_class = _ros_class(type_name)
    for _ in range(25):
        value = random_message(type_codec, type_name, rng)
        message = to_ros(type_codec, type_name, value)
        reference = serialize_message(message)
        ours = type_codec.encode(value)
        # serialize_message may end a few bytes early (no final padding) or late (garbage)
        assert len(ours) % 4 == 0 and len(reference) >= len(ours) - 3
        common = min(len(ours), len(reference))
        assert all(
            a == b or a == 0 for a, b in zip(ours[:common], reference[:common], strict=True)
        ), "a data byte differs from rclpy's"
        assert not any(ours[common:])
        assert deserialize_message(ours, ros_class) == message
        assert_same_values(value, type_codec.decode(reference), type_name)
        assert_same_values(value, type_codec.decode(ours), type_name)
        assert zero_padding(type_name, reference) == ours


def test_encode_fields_equals_encode():
    type_codec = codec("tankcar_msgs/msg/StepDone")
    value = random_message(type_codec, type_codec.type_name, np.random.default_rng(1))
    assert type_codec.encode_fields(*value) == type_codec.encode(value)


def test_the_layout_is_the_installed_definition():
    """Field names and types in .msg order, constants with their values (read off the text
    of StepCommand.msg and TrackInput.msg)."""
    command = installed_layouts("tankcar_msgs/msg/StepCommand")["tankcar_msgs/msg/StepCommand"]
    assert [(f.name, f.ros_type) for f in command.fields] == [
        ("run_id", "string"),
        ("phase", "uint8"),
        ("step", "uint64"),
        ("t_ns", "int64"),
        ("dt_ns", "int64"),
        ("reason", "string"),
        ("wall_time_ns", "int64"),
    ]
    assert [(c.name, c.value) for c in command.constants] == [
        ("PHASE_INITIALIZE", 0),
        ("PHASE_STEP", 1),
        ("PHASE_END", 2),
        ("PHASE_ABORT", 3),
    ]
    track = parse_msg("tankcar_msgs/TrackInput", msg_text("tankcar_msgs/msg/TrackInput"))
    assert sum(f.ros_type == "float64[5]" for f in track.fields) == 13


def test_parser_reads_every_msg_form():
    layout = parse_msg(
        "pkg/msg/T",
        "# comment\n"
        "Header header\n"
        "Other other   # same package\n"
        "geometry_msgs/Point[] points\n"
        "string<=5 name\n"
        "string<=5[<=2] names\n"
        "int32[3] triple\n"
        "float64[<=4] bounded\n"
        'string greeting "hello # not a comment"\n'
        "int8 MINUS=-1\n"
        "string TEXT = 'a#b'\n"
        "float64 HALF=0.5\n",
    )
    assert [(f.name, f.type, f.array, f.count, f.string_bound) for f in layout.fields] == [
        ("header", "std_msgs/msg/Header", "", None, None),
        ("other", "pkg/msg/Other", "", None, None),
        ("points", "geometry_msgs/msg/Point", "sequence", None, None),
        ("name", "string", "", None, 5),
        ("names", "string", "sequence", 2, 5),
        ("triple", "int32", "fixed", 3, None),
        ("bounded", "float64", "sequence", 4, None),
        ("greeting", "string", "", None, None),
    ]
    assert [(c.name, c.value) for c in layout.constants] == [
        ("MINUS", -1),
        ("TEXT", "a#b"),
        ("HALF", 0.5),
    ]


def test_a_bad_msg_line_is_refused_naming_type_and_line():
    with pytest.raises(ValueError, match=r"pkg/msg/T, line 2: 'float64\[x\]'"):
        parse_msg("pkg/msg/T", "int32 a\nfloat64[x] b\n")


def test_schema_layouts_read_a_bags_definition():
    """A bag's ros2msg schema (root text, then ==== / MSG: sections) gives the same codec
    as the installed definitions."""
    from tankcar_cosim.bag.schema import message_definition

    type_name = "visualization_msgs/msg/MarkerArray"
    layouts = schema_layouts(type_name, message_definition(type_name))
    assert layouts == dict(installed_layouts(type_name))
    value = random_message(codec(type_name), type_name, np.random.default_rng(5))
    assert CdrCodec(type_name, layouts).encode(value) == codec(type_name).encode(value)


def test_bad_values_are_refused_naming_the_type_and_field():
    type_codec = codec("tankcar_msgs/msg/VehicleState")
    value = random_message(type_codec, type_codec.type_name, np.random.default_rng(2))
    with pytest.raises(CdrEncodingError, match=r"VehicleState\.position: 3 elements, not the 114"):
        type_codec.encode(value._replace(position=np.zeros(3)))
    with pytest.raises(CdrEncodingError, match="tankcar_msgs/msg/VehicleState"):
        type_codec.encode(value._replace(step=-1))
    with pytest.raises(CdrEncodingError, match="tankcar_msgs/msg/VehicleState"):
        type_codec.encode(value._replace(run_id=None))
    solid = codec("shape_msgs/msg/SolidPrimitive")
    shape = random_message(solid, solid.type_name, np.random.default_rng(3))
    with pytest.raises(CdrEncodingError, match=r"dimensions: 4 elements, more than the bound 3"):
        solid.encode(shape._replace(dimensions=np.zeros(4)))


def test_bad_samples_are_refused_naming_the_type():
    type_codec = codec("tankcar_msgs/msg/Signal")
    value = random_message(type_codec, type_codec.type_name, np.random.default_rng(4))
    data = type_codec.encode(value._replace(names=["a", "b"], values=np.arange(2.0)))
    for cut in range(0, len(data) - 3):
        with pytest.raises(CdrDecodingError, match="tankcar_msgs/msg/Signal"):
            type_codec.decode(data[:cut])
    with pytest.raises(CdrDecodingError, match="not a little-endian"):
        type_codec.decode(b"\x00\x00" + data[2:])
    broken = bytearray(data)
    broken[4:8] = (2**31).to_bytes(4, "little")  # run_id length past the end
    with pytest.raises(CdrDecodingError, match=r"Signal\.run_id: not a CDR string"):
        type_codec.decode(bytes(broken))


@pytest.mark.parametrize(
    "type_name, constant_names",
    [
        ("tankcar_msgs/msg/StepDone", ("run_id", "participant", "message")),
        ("tankcar_msgs/msg/StepCommand", ("run_id", "reason")),
        ("tankcar_msgs/msg/SloshWrench", ("run_id", "sender", "mode_count")),
        ("visualization_msgs/msg/Marker", ("ns", "id", "text")),
    ],
)
def test_a_specialized_codec_equals_the_general_one(type_name, constant_names):
    """Fields fixed at build time (strings of every length modulo 8, scalars) give the
    general codec's bytes, as does a "usual" field given another value (general path); the
    specialized decoder reads its own samples and refuses (None) samples with other values
    of the fixed fields."""
    rng = np.random.default_rng(6)
    type_codec = codec(type_name)
    names = [field.name for field in type_codec.layout.fields]
    for _ in range(16):
        value = random_message(type_codec, type_name, rng)
        other = random_message(type_codec, type_name, rng)
        fixed = {name: getattr(value, name) for name in constant_names[:-1]}
        usual = {constant_names[-1]: getattr(value, constant_names[-1])}
        special = type_codec.specialize(fixed, usual)
        rest = [getattr(value, name) for name in names if name not in fixed]
        data = special.encode_fields(*rest)
        assert data == type_codec.encode(value)
        assert_same_values(value, special.decode(data), type_name)
        # a usual field with another value: the general codec's bytes
        unusual = value._replace(**{constant_names[-1]: getattr(other, constant_names[-1])})
        rest = [getattr(unusual, name) for name in names if name not in fixed]
        assert special.encode_fields(*rest) == type_codec.encode(unusual)
        changed = value._replace(**{constant_names[0]: getattr(other, constant_names[0])})
        if getattr(changed, constant_names[0]) != getattr(value, constant_names[0]):
            assert special.decode(type_codec.encode(changed)) is None
    with pytest.raises(ValueError, match="has no field"):
        type_codec.specialize({"no_such_field": 1})


def test_a_specialized_decoder_refuses_a_scalar_over_its_bound():
    type_codec = codec("tankcar_msgs/msg/StepDone")
    special = type_codec.specialize(
        {"run_id": "r", "participant": "p"}, {"message": ""}, {"phase": 3, "status": 3}
    )
    assert special.decode(special.encode_fields(5, 3, 3, "", 1, 2)).status == 3
    assert special.decode(special.encode_fields(5, 3, 4, "", 1, 2)) is None
    assert special.decode(special.encode_fields(5, 4, 0, "", 1, 2)) is None


def test_arrays_of_flat_messages_taken_as_numpy_arrays():
    """A sequence of Point / Pose / ColorRGBA (messages of one primitive type) given as a
    numpy array of shape (n, fields) gives the bytes of the same elements as messages."""
    rng = np.random.default_rng(9)
    marker_codec = codec("visualization_msgs/msg/Marker")
    for count in (0, 1, 5):
        value = random_message(marker_codec, marker_codec.type_name, rng)
        points = rng.normal(size=(count, 3))
        colors = rng.random((count, 4)).astype(np.float32)
        point, color = (
            marker_codec.factories[f"{t}"]
            for t in ("geometry_msgs/msg/Point", "std_msgs/msg/ColorRGBA")
        )
        as_messages = value._replace(
            points=[point(*map(float, p)) for p in points],
            colors=[color(*map(float, c)) for c in colors],
        )
        as_arrays = value._replace(points=points, colors=colors)
        assert marker_codec.encode(as_arrays) == marker_codec.encode(as_messages)
    poses_codec = codec("geometry_msgs/msg/PoseArray")
    value = random_message(poses_codec, poses_codec.type_name, rng)
    with pytest.raises(CdrEncodingError, match="7 float64 per element"):
        poses_codec.encode(value._replace(poses=np.zeros((2, 3))))
