"""The numpy fixed-prefix CDR decoding (tankcar_cosim.cdr.columns) against the reference
per-message decoder of mcap_ros2 (a third-party implementation of the same format), for
every step message type of the contract, with random values (the leading run_id and sender
strings of random lengths, so that the prefix starts at varying offsets)."""

import numpy as np
import pytest
from mcap.records import Schema
from mcap_ros2._dynamic import serialize_dynamic
from mcap_ros2.decoder import DecoderFactory

from tankcar_cosim.bag.schema import message_definition
from tankcar_cosim.cdr.columns import can_decode, decode_fixed_prefix, fixed_prefix_dtype
from tankcar_cosim.cdr.layout import installed_layout, parse_msg
from tankcar_cosim.pytest_plugin import needs_workspace

pytestmark = needs_workspace

# type -> (fields expected in the fixed prefix, extra variable-size fields to fill)
HEADER = {"run_id": "string", "sender": "string"}
CASES = {
    "WheelRailContacts": (None, HEADER),
    "VehicleState": (None, HEADER),
    "TrackInput": (None, HEADER),
    "SloshWrench": (
        ["step", "t_ns", "force_x", "force_y", "force_z", "moment_x", "moment_y", "moment_z"],
        {
            **HEADER,
            "section_lateral_force": "float",
            "mode_count": "uint",
            "modal_amplitude": "float",
            "wall_elevation_left": "float",
            "wall_elevation_right": "float",
            "surface_shape_amplitude": "float",
        },
    ),
    "StepDone": (
        ["step", "phase", "status"],
        {"run_id": "string", "participant": "string", "message": "string"},
    ),
}


def _random_value(rng, code: str, shape):
    count = int(np.prod(shape)) if shape else 1
    if code == "?":
        values = rng.integers(0, 2, count).astype(bool).tolist()
    elif code.lstrip("<").startswith("f"):
        values = rng.normal(0.0, 1e4, count).tolist()
    elif code in ("u1", "|u1", "i1", "|i1"):
        values = rng.integers(0, 128, count).tolist()
    else:
        values = rng.integers(0, 2**31, count).tolist()
    return values if shape else values[0]


def _message(rng, dtype, extra):
    message = {}
    for name in dtype.names:
        base, shape = dtype[name].base, dtype[name].shape
        message[name] = _random_value(rng, base.str if base.kind != "b" else "?", shape)
    for name, kind in extra.items():
        if kind == "uint":
            message[name] = int(rng.integers(0, 9))
        elif kind == "string":
            message[name] = "r" * int(rng.integers(0, 12))
        else:
            message[name] = rng.normal(size=int(rng.integers(0, 13))).tolist()
    return message


@pytest.mark.parametrize("type_short", list(CASES))
def test_fixed_prefix_matches_reference_decoder(type_short):
    type_name = f"tankcar_msgs/msg/{type_short}"
    definition = message_definition(type_name)
    dtype = fixed_prefix_dtype(installed_layout(type_name))
    expected_prefix, extra = CASES[type_short]
    if expected_prefix is not None:
        assert list(dtype.names) == expected_prefix
    rng = np.random.default_rng(7)
    encoder = serialize_dynamic(type_name, definition)[type_name]
    decoder = DecoderFactory().decoder_for(
        "cdr", Schema(id=1, name=type_name, encoding="ros2msg", data=definition.encode())
    )
    messages = [_message(rng, dtype, extra) for _ in range(25)]
    payloads = [encoder(m) for m in messages]
    assert all(can_decode(p, dtype) for p in payloads)
    table = decode_fixed_prefix(payloads, dtype)
    for row, payload in zip(table, payloads, strict=True):
        reference = decoder(payload)
        for name in dtype.names:
            np.testing.assert_array_equal(
                np.asarray(row[name]), np.asarray(getattr(reference, name))
            )


def _prefix(text: str):
    return fixed_prefix_dtype(parse_msg("pkg/msg/T", text))


def test_constants_and_defaults_are_not_fields_and_big_endian_is_refused():
    text = "uint8 MODE_A=1\nuint8 MODE_B = 2\nuint8 mode\nfloat64 x 1.5\nstring name\nfloat64 y\n"
    dtype = _prefix(text)
    assert dtype.names == ("mode", "x")
    assert dtype.fields["x"][1] == 8  # float64 aligned to 8 after one byte
    assert dtype.itemsize == 16
    assert not can_decode(b"\x00\x00" + bytes(16), dtype)  # big-endian CDR
    assert not can_decode(b"\x00\x01" + bytes(10), dtype)  # too short
    assert _prefix("string only\n") is None
    # after leading strings only a field aligned to 8 starts at a known phase
    assert _prefix("string a\nuint32 n\nfloat64 x\n") is None
    dtype = _prefix("string a\nstring b\nuint64 step\nfloat64 x\n")
    assert dtype.names == ("step", "x") and dtype.metadata["leading_strings"] == 2
    # a = "abc" (4 + 4 bytes), b = "" (4 + 1), then step aligned to 8 at body offset 16
    payload = b"\x00\x01\x00\x00" + b"\x04\x00\x00\x00abc\x00" + b"\x01\x00\x00\x00\x00"
    payload += bytes(3) + (7).to_bytes(8, "little") + np.float64(2.5).tobytes()
    assert can_decode(payload, dtype) and not can_decode(payload[:-1], dtype)
    row = decode_fixed_prefix([payload], dtype)[0]
    assert (int(row["step"]), float(row["x"])) == (7, 2.5)
