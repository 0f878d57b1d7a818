"""record_cdr against rclpy's serializer: for every record type, the bytes built from the
record equal ``serialize_message(to_ros(record))`` with the padding zeroed (what a
publisher sends, tankcar_cosim.cdr.zero_padding). The reference is the generated type
support (rosidl + Fast CDR), not this code; random records cover empty and odd-length
sequences and strings."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rclpy")

from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402

from tankcar_cosim.cdr import zero_padding  # noqa: E402
from tankcar_cosim.messages import RECORD_TYPES, Clock, Signal, field_specs  # noqa: E402
from tankcar_cosim.pytest_plugin import needs_workspace  # noqa: E402
from tankcar_cosim.record_cdr import (  # noqa: E402
    RecordDecodingError,
    RecordEncodingError,
    record_decoder,
    record_encoder,
)
from tankcar_cosim.ros.ros_conversion import converter  # noqa: E402

pytestmark = needs_workspace


def random_record(cls, rng):
    values = {}
    for spec in field_specs(cls):
        if spec.element == "string":
            text = lambda: "é" * int(rng.integers(0, 4)) + "x" * int(rng.integers(0, 9))  # noqa: E731
            values[spec.name] = (
                [text() for _ in range(int(rng.integers(0, 4)))] if spec.is_array else text()
            )
        elif spec.is_array:
            n = spec.size if spec.size is not None else int(rng.integers(0, 4))
            if spec.element == "bool":
                values[spec.name] = rng.random(n) > 0.5
            else:
                values[spec.name] = rng.normal(size=n) * 10.0 ** rng.integers(-300, 300)
        elif spec.element in ("float64", "float32"):
            values[spec.name] = float(rng.normal())
        elif spec.element == "bool":
            values[spec.name] = bool(rng.random() > 0.5)
        elif spec.element == "uint64":
            values[spec.name] = int(rng.integers(0, 2**63)) * 2 + 1
        elif spec.element == "int64":
            values[spec.name] = int(rng.integers(-(2**63), 2**63))
        else:
            values[spec.name] = int(rng.integers(0, 200))
    return cls(**values)


@pytest.mark.parametrize("type_name", sorted(RECORD_TYPES))
def test_record_bytes_equal_rclpy(type_name):
    rng = np.random.default_rng(7)
    cls = RECORD_TYPES[type_name]
    encoder = record_encoder(type_name)
    conv = converter(type_name)
    for _ in range(40):
        record = random_record(cls, rng)
        if cls is Clock:
            record.t_ns = abs(record.t_ns) % (2**31 * 10**9)  # int32 seconds
        expected = zero_padding(type_name, serialize_message(conv.to_ros(record)))
        assert encoder.encode(record) == expected


def test_an_integer_out_of_range_is_refused_naming_the_type():
    with pytest.raises(RecordEncodingError, match="tankcar_msgs/msg/Signal"):
        record_encoder("tankcar_msgs/msg/Signal").encode(Signal(step=-1))


def _same(a, b) -> bool:
    for spec in field_specs(type(a)):
        x, y = getattr(a, spec.name), getattr(b, spec.name)
        if isinstance(x, np.ndarray):
            if x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
                return False
            if not y.flags.writeable:
                return False
        elif type(x) is not type(y) or x != y:
            return False
    return True


@pytest.mark.parametrize("type_name", sorted(RECORD_TYPES))
def test_decoded_records_equal_rclpy_deserialization(type_name):
    """decode(sample) == from_ros(deserialize_message(sample)): values, types, dtypes."""
    rng = np.random.default_rng(8)
    cls = RECORD_TYPES[type_name]
    decoder = record_decoder(type_name)
    conv = converter(type_name)
    for _ in range(40):
        record = random_record(cls, rng)
        if cls is Clock:
            record.t_ns = abs(record.t_ns) % (2**31 * 10**9)
        data = zero_padding(type_name, serialize_message(conv.to_ros(record)))
        expected = conv.from_ros(deserialize_message(data, conv.message_type))
        assert _same(expected, decoder.decode(data))


def test_a_truncated_sample_is_refused_naming_the_type():
    record = Signal(step=3, t_ns=4, names=["a", "b"], values=np.arange(2.0))
    data = record_encoder("tankcar_msgs/msg/Signal").encode(record)
    decoder = record_decoder("tankcar_msgs/msg/Signal")
    for cut in (6, 20, len(data) - 8):
        with pytest.raises(RecordDecodingError, match="tankcar_msgs/msg/Signal"):
            decoder.decode(data[:cut])


def test_fixed_arrays_read_as_one_block_are_independent_writable_float64():
    """The 13 float64[5] of TrackInput are read in one block (views of one array): each
    field is writable float64 of its own size, and writing one changes no other."""
    type_name = "tankcar_msgs/msg/TrackInput"
    cls = RECORD_TYPES[type_name]
    record = random_record(cls, np.random.default_rng(3))
    decoded = record_decoder(type_name).decode(record_encoder(type_name).encode(record))
    arrays = [s.name for s in field_specs(cls) if s.is_array and s.element == "float64"]
    assert len(arrays) == 13
    before = {name: getattr(decoded, name).copy() for name in arrays}
    for name in arrays:
        value = getattr(decoded, name)
        assert value.dtype == np.float64 and value.shape == (5,) and value.flags.writeable
        np.testing.assert_array_equal(value, getattr(record, name))
    getattr(decoded, arrays[4])[:] = 7.0
    for name in arrays:
        expected = np.full(5, 7.0) if name == arrays[4] else before[name]
        np.testing.assert_array_equal(getattr(decoded, name), expected)


def test_a_sample_cut_inside_a_block_of_fixed_arrays_is_refused():
    type_name = "tankcar_msgs/msg/TrackInput"
    record = random_record(RECORD_TYPES[type_name], np.random.default_rng(4))
    data = record_encoder(type_name).encode(record)
    with pytest.raises(RecordDecodingError, match=r"TrackInput\.s: 65 elements exceed"):
        record_decoder(type_name).decode(data[: len(data) - 100])


def test_a_clock_out_of_range_is_refused_naming_the_type():
    with pytest.raises(RecordEncodingError, match="rosgraph_msgs/msg/Clock"):
        record_encoder("rosgraph_msgs/msg/Clock").encode(Clock(t_ns=2**31 * 10**9))
