"""Record <-> ROS message conversion, CDR padding and log times (rclpy, no DDS)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("rclpy")

from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402

from tankcar_cosim.bag.writer import log_time_from_cdr  # noqa: E402
from tankcar_cosim.cdr import zero_padding  # noqa: E402
from tankcar_cosim.messages import (  # noqa: E402
    RECORD_TYPES,
    Clock,
    StepCommand,
    StepDone,
    field_specs,
)
from tankcar_cosim.pytest_plugin import needs_workspace  # noqa: E402
from tankcar_cosim.ros.ros_conversion import converter, serialize_record  # noqa: E402

pytestmark = needs_workspace


def random_record(cls, rng):
    values = {}
    for spec in field_specs(cls):
        if spec.element == "string":
            text = lambda: "x" * int(rng.integers(0, 7))  # noqa: E731 - odd lengths: padding
            values[spec.name] = [text() for _ in range(3)] if spec.is_array else text()
        elif spec.is_array:
            n = spec.size if spec.size is not None else int(rng.integers(0, 6))
            if spec.element == "bool":
                values[spec.name] = rng.random(n) > 0.5
            else:
                values[spec.name] = rng.normal(size=n)
        elif spec.element in ("float64", "float32"):
            values[spec.name] = float(rng.normal())
        elif spec.element == "bool":
            values[spec.name] = bool(rng.random() > 0.5)
        else:
            values[spec.name] = int(rng.integers(0, 200))
    return cls(**values)


def same(a, b) -> bool:
    for spec in field_specs(type(a)):
        x, y = getattr(a, spec.name), getattr(b, spec.name)
        if isinstance(x, np.ndarray):
            if x.dtype != y.dtype or not np.array_equal(x, y):
                return False
        elif x != y:
            return False
    return True


@pytest.mark.parametrize("type_name", sorted(RECORD_TYPES))
def test_round_trip_through_cdr_is_exact(type_name):
    """record -> ROS -> CDR -> ROS -> record returns the same values, bit for bit."""
    rng = np.random.default_rng(1)
    conv = converter(type_name)
    for _ in range(5):
        record = random_record(RECORD_TYPES[type_name], rng)
        if RECORD_TYPES[type_name] is Clock:
            record.t_ns = abs(record.t_ns) * 1_000_003
        back = conv.deserialize(conv.serialize(record, "/t"), "/t")
        assert same(record, back)


@pytest.mark.parametrize("type_name", sorted(RECORD_TYPES))
def test_zero_padding_keeps_the_content_and_zeroes_gaps(type_name):
    """Garbage in the gaps is removed; the message decodes to the same values; idempotent."""
    rng = np.random.default_rng(2)
    conv = converter(type_name)
    record = random_record(RECORD_TYPES[type_name], rng)
    if RECORD_TYPES[type_name] is Clock:
        record.t_ns = 5
    data = conv.serialize(record, "/t")
    clean = zero_padding(type_name, data)
    assert len(clean) % 4 == 0
    assert zero_padding(type_name, clean) == clean
    assert same(conv.from_ros(deserialize_message(clean, conv.message_type)), record)
    # Only bytes that were gaps may change: re-serializing a decoded copy of the clean
    # buffer and cleaning it again gives the same bytes.
    again = serialize_message(deserialize_message(clean, conv.message_type))
    assert zero_padding(type_name, again) == clean


def test_log_time_parsing_of_control_messages():
    """StepCommand t_ns and StepDone step * dt are found at their CDR offsets."""
    for run_id in ("", "a", "abcdefg", "x" * 13):
        command = StepCommand(run_id=run_id, phase=1, step=7, t_ns=14_000_000, dt_ns=2_000_000)
        data = serialize_record(command)
        assert log_time_from_cdr(StepCommand.ROS_TYPE, data, 2_000_000) == 14_000_000
        done = StepDone(run_id=run_id, participant="p" * len(run_id), step=9)
        data = serialize_record(done)
        assert log_time_from_cdr(StepDone.ROS_TYPE, data, 2_000_000) == 18_000_000
    clock = serialize_record(Clock(t_ns=3_500_000_001))
    assert log_time_from_cdr(Clock.ROS_TYPE, clock, 0) == 3_500_000_001


def test_receiver_refuses_an_index_it_does_not_wait_for():
    """SPEC 4.2: a receiver refuses a message whose index is not the one it waits for."""
    from tankcar_cosim.messages import Signal
    from tankcar_cosim.participant import Port
    from tankcar_cosim.ros.lockstep_node import StepError, _InputBuffer

    buffer = _InputBuffer(Port("/tankcar/x", "tankcar_msgs/msg/Signal", 1))
    buffer.accept(Signal(step=0))
    buffer.accept(Signal(step=1))
    with pytest.raises(StepError, match=r"input /tankcar/x: expected index 2, received 4"):
        buffer.accept(Signal(step=4))
