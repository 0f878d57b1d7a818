"""The runtime's fast paths against the general forms they replace on the hot path.

check_record's generated fast path gives the field-by-field check's verdict, always.

The oracle is :func:`tankcar_cosim.messages.check_record_fields` (the check that names the
bad field). For every record type: the default record, and one fault at a time in every
field: NaN, +inf, -inf in each float scalar and in the first and last element of each float
array, a wrong size, a list, a 2-D array, an int array; 1.5, True, a numpy integer in each
integer field; a text or a complex number in a float field. Both paths must accept the same
records and raise the same exception with the same message.

The in-process sink's log time from the record equals the one read from its CDR bytes, and
data_header.header_end equals read_data_header(...).end, for every stepped type.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from tankcar_cosim.messages import (
    RECORD_TYPES,
    _checks,
    check_record,
    check_record_fields,
)


def verdict(check, record):
    try:
        check(record, "/tankcar/x")
    except Exception as error:  # noqa: BLE001 - the verdict is the exception itself
        return type(error), str(error)
    return None


def faults(record):
    """(description, faulty copy) for every field of the record's type."""
    floats, arrays, ints = _checks(type(record))
    for name in floats:
        for bad in (np.nan, np.inf, -np.inf, "text", 1j, np.float64(2.0), 3):
            faulty = copy.deepcopy(record)
            setattr(faulty, name, bad)
            yield f"{name}={bad!r}", faulty
    for name, size, is_float, _ros_type in arrays:
        value = np.asarray(getattr(record, name))
        length = value.shape[0] if size is None else size
        if is_float and length:
            for bad in (np.nan, np.inf, -np.inf):
                for position in (0, length - 1):
                    faulty = copy.deepcopy(record)
                    array = np.array(value, dtype=float)
                    array[position] = bad
                    setattr(faulty, name, array)
                    yield f"{name}[{position}]={bad}", faulty
        shapes = [
            ("wrong size", np.zeros(length + 1, dtype=value.dtype)),
            ("list", list(value)),
            ("2-D", np.zeros((1, max(length, 1)), dtype=value.dtype)),
            ("int array", np.zeros(length, dtype=np.int64)),
            ("empty", np.zeros(0, dtype=value.dtype)),
        ]
        for what, bad in shapes:
            faulty = copy.deepcopy(record)
            setattr(faulty, name, bad)
            yield f"{name}: {what}", faulty
    for name, _ros_type in ints:
        for bad in (1.5, True, np.int64(3), np.uint8(2), "7"):
            faulty = copy.deepcopy(record)
            setattr(faulty, name, bad)
            yield f"{name}={bad!r}", faulty


@pytest.mark.parametrize("type_name", sorted(RECORD_TYPES))
def test_fast_path_gives_the_field_check_verdict(type_name):
    record = RECORD_TYPES[type_name]()
    assert verdict(check_record, record) == verdict(check_record_fields, record) is None
    count = 0
    for description, faulty in faults(record):
        assert verdict(check_record, faulty) == verdict(check_record_fields, faulty), (
            f"{type_name}: {description}"
        )
        count += 1
    floats, arrays, ints = _checks(type(record))
    assert count >= len(floats) + len(arrays) + len(ints)  # every field was faulted


def test_a_non_record_is_refused_by_both_paths():
    class NotARecord:
        x = 1.0

    assert verdict(check_record, NotARecord()) == verdict(check_record_fields, NotARecord())
    assert verdict(check_record, NotARecord()) is not None


# --- the in-process sink's log time, from the record ------------------------------------


def _record_with_times(cls, rng):
    """A record of ``cls`` with random step/t_ns/dt_ns (the fields log times come from)."""
    record = cls()
    for name in ("step", "t_ns", "dt_ns"):
        if hasattr(record, name):
            setattr(record, name, int(rng.integers(0, 2**40)))
    return record


@pytest.mark.parametrize("type_name", sorted(RECORD_TYPES))
def test_log_time_from_the_record_equals_the_one_from_its_bytes(type_name):
    """bag.writer.log_time_from_record (BagSink) against log_time_from_cdr (the recorder
    and the reference: it reads the bytes a ROS run records)."""
    from tankcar_cosim.bag.writer import log_time_from_cdr, log_time_from_record
    from tankcar_cosim.record_cdr import record_encoder

    rng = np.random.default_rng(3)
    cls = RECORD_TYPES[type_name]
    for macro_step_ns in (1, 2_000_000, 7):
        for _ in range(5):
            record = _record_with_times(cls, rng)
            data = record_encoder(type_name).encode(record)
            assert log_time_from_record(record, macro_step_ns) == log_time_from_cdr(
                type_name, data, macro_step_ns
            )


@pytest.mark.parametrize("run_id", ["", "r", "run-42", "é" * 5, "x" * 33])
@pytest.mark.parametrize("sender", ["", "v", "vehicle", "cargo!", "é" * 3])
def test_header_end_equals_the_checked_header_read(run_id, sender):
    from tankcar_cosim.bag.writer import STEPPED_TYPES
    from tankcar_cosim.data_header import header_end, read_data_header
    from tankcar_cosim.record_cdr import record_encoder

    for type_name in sorted(STEPPED_TYPES):
        record = RECORD_TYPES[type_name](run_id=run_id or "a", sender=sender or "b", step=5)
        data = record_encoder(type_name).encode(record)
        assert header_end(data) == read_data_header(data).end


def test_a_sink_that_overrides_write_alone_gets_every_record_through_it():
    """A BagSink subclass that intercepts ``write`` (to count, drop or kill at a record) must
    see the records the runner checked itself too: the runner then does not use the
    inherited ``write_checked`` (inprocess.checked_writer)."""
    from tankcar_cosim.inprocess import checked_writer
    from tankcar_cosim.inprocess_bag import BagSink

    class Intercepting(BagSink):
        def write(self, topic, record, latched):
            super().write(topic, record, latched)

    class Both(Intercepting):
        def write_checked(self, topic, record, latched):
            super().write_checked(topic, record, latched)

    class Plain:
        def write(self, topic, record, latched):
            pass

    plain_bag_sink = BagSink.__new__(BagSink)
    assert checked_writer(plain_bag_sink) == plain_bag_sink.write_checked
    assert checked_writer(Intercepting.__new__(Intercepting)) is None
    both = Both.__new__(Both)
    assert checked_writer(both) == both.write_checked
    assert checked_writer(Plain()) is None
