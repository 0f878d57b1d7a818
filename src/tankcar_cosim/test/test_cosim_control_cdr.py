"""control_cdr: its functions pass the fields in the .msg order (StepCommand, StepDone and
Clock samples equal ``serialize_message`` with the padding zeroed, as a publisher sends it,
and decode to what ``deserialize_message`` reads; the reference is the generated type
support, rosidl + Fast CDR), and the hot loop's specialized fast paths give exactly what the
general codec gives, for every alignment case of the strings. The generated codec itself is
checked for every type in test_cosim_cdr.py."""

import itertools

import pytest
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock

from tankcar_cosim.cdr import zero_padding
from tankcar_cosim.control_cdr import (
    ControlCdrError,
    StepCommandDecoder,
    StepCommandEncoder,
    StepDoneDecoder,
    StepDoneEncoder,
    decode_step_command,
    decode_step_done,
    encode_clock,
    encode_step_command,
    encode_step_done,
)
from tankcar_msgs.msg import StepCommand, StepDone

# strings of every length modulo 8 (each alignment case), non-ASCII, empty
TEXTS = [
    "",
    "a",
    "ab",
    "abc",
    "abcd",
    "abcde",
    "abcdef",
    "abcdefg",
    "0123456789abcdef" * 2,
    "participant mass failed at step 5: ValueError: ümlaut",
]
INTEGERS = [(0, 0, 1), (7, 14_000_000, 2_000_000), (2**64 - 1, -(2**63), 2**63 - 1)]


def _reference(message, type_name):
    return zero_padding(type_name, serialize_message(message))


@pytest.mark.parametrize("run_id, reason", list(zip(TEXTS, TEXTS[::-1], strict=True)))
def test_step_command_bytes_equal_rclpy(run_id, reason):
    for phase, (step, t_ns, dt_ns) in zip((0, 1, 2, 3), INTEGERS * 2, strict=False):
        message = StepCommand(
            run_id=run_id,
            phase=phase,
            step=step,
            t_ns=t_ns,
            dt_ns=dt_ns,
            reason=reason,
            wall_time_ns=-(t_ns // 3),
        )
        data = encode_step_command(run_id, phase, step, t_ns, dt_ns, reason, message.wall_time_ns)
        assert data == _reference(message, "tankcar_msgs/msg/StepCommand")
        decoded = decode_step_command(data)
        back = deserialize_message(data, StepCommand)
        assert decoded == (
            back.run_id,
            back.phase,
            back.step,
            back.t_ns,
            back.dt_ns,
            back.reason,
            back.wall_time_ns,
        )


@pytest.mark.parametrize(
    "run_id, participant", list(zip(TEXTS, TEXTS[3:] + TEXTS[:3], strict=True))
)
def test_step_done_bytes_equal_rclpy(run_id, participant):
    for text, (step, wall, compute) in zip(TEXTS[::3], INTEGERS + INTEGERS[:1], strict=True):
        message = StepDone(
            run_id=run_id,
            participant=participant,
            step=step,
            phase=3,
            status=2,
            message=text,
            wall_time_ns=wall,
            compute_time_ns=compute,
        )
        data = encode_step_done(run_id, participant, step, 3, 2, text, wall, compute)
        assert data == _reference(message, "tankcar_msgs/msg/StepDone")
        back = deserialize_message(data, StepDone)
        assert decode_step_done(data) == (
            back.run_id,
            back.participant,
            back.step,
            back.phase,
            back.status,
            back.message,
            back.wall_time_ns,
            back.compute_time_ns,
        )


@pytest.mark.parametrize("t_ns", [0, 1, 999_999_999, 1_000_000_000, 123_456_789_012])
def test_clock_bytes_equal_rclpy(t_ns):
    message = Clock()
    message.clock.sec, message.clock.nanosec = divmod(t_ns, 1_000_000_000)
    assert encode_clock(t_ns) == serialize_message(message)


def test_decoding_refuses_truncated_and_foreign_buffers():
    data = encode_step_done("run", "mass", 5, 1, 0, "", 1, 2)
    with pytest.raises(ControlCdrError, match="StepDone"):
        decode_step_done(data[:20])
    with pytest.raises(ControlCdrError, match="little-endian"):
        decode_step_done(b"\x00\x00\x00\x00" + data[4:])
    command = encode_step_command("run", 1, 5, 10, 2, "", 0)
    with pytest.raises(ControlCdrError, match="StepCommand"):
        decode_step_command(command[:-8])


@pytest.mark.parametrize("run_id", TEXTS)
def test_prebuilt_encoders_equal_the_general_ones(run_id):
    for participant, text in itertools.product(TEXTS, ("", "x", "a reason of some length")):
        encoder = StepDoneEncoder(run_id, participant)
        for step, wall, compute in INTEGERS:
            assert encoder.encode(step, 1, 3, text, wall, compute) == encode_step_done(
                run_id, participant, step, 1, 3, text, wall, compute
            )
    command_encoder = StepCommandEncoder(run_id)
    for text in ("", "abc", "end of run signalled by track at step 9"):
        for step, t_ns, dt_ns in INTEGERS:
            assert command_encoder.encode(2, step, t_ns, dt_ns, text, -5) == (
                encode_step_command(run_id, 2, step, t_ns, dt_ns, text, -5)
            )


def test_the_command_decoder_fast_path_equals_the_general_decoder():
    """The decoder learns a run id from a command without reason; later commands of that
    run, of other runs, with a reason, or malformed, decode as the general decoder does."""
    decoder = StepCommandDecoder()
    samples = []
    for run_id in ("run-a", "another run id", "run-a"):
        for phase, (step, t_ns, dt_ns) in zip((0, 1, 1, 2), INTEGERS + INTEGERS[:1], strict=True):
            samples.append(encode_step_command(run_id, phase, step, t_ns, dt_ns, "", 7))
        samples.append(encode_step_command(run_id, 3, 9, 18, 2, "participant x failed", 8))
    for data in samples:
        assert decoder.decode(data) == decode_step_command(data)
    corrupted = bytearray(samples[1])
    corrupted[-13] = 5  # the reason's length: no longer an empty string
    with pytest.raises(ControlCdrError):
        decode_step_command(bytes(corrupted))
    with pytest.raises(ControlCdrError):
        decoder.decode(bytes(corrupted))


def test_the_done_decoder_fast_path_equals_the_general_decoder():
    decoder = StepDoneDecoder()
    samples = []
    for run_id, participant in itertools.product(("run-a", "run b!"), ("mass", "spring", "x")):
        for step, wall, compute in INTEGERS:
            samples.append(encode_step_done(run_id, participant, step, 1, 0, "", wall, compute))
        samples.append(encode_step_done(run_id, participant, 4, 1, 2, "failed", 1, 2))
    for data in samples + samples[::-1]:
        assert decoder.decode(data) == decode_step_done(data)
    corrupted = bytearray(samples[1])
    corrupted[40] = 7  # the message's length: 7 bytes (6 NULs of padding, then the NUL)
    fields = decoder.decode(bytes(corrupted))
    assert fields == decode_step_done(bytes(corrupted)) and fields.message == "\x00" * 6
    corrupted[40] = 9  # the string now ends inside wall_time_ns, not at a NUL
    with pytest.raises(ControlCdrError):
        decoder.decode(bytes(corrupted))


def test_fast_paths_of_several_participants_of_one_size_and_a_memoryview():
    """Participants whose answers have the same size share a chain of fast paths (each
    falls back to the next): every one decodes as the general decoder does, and so does a
    memoryview of a known answer (read by the general path)."""
    decoder = StepDoneDecoder()
    samples = [encode_step_done("run", name, 3, 1, 0, "", 4, 5) for name in ("ab", "cd", "ef")]
    assert len({len(sample) for sample in samples}) == 1
    for _ in range(2):
        for data in samples:
            assert decoder.decode(data) == decode_step_done(data)
        assert decoder.decode(memoryview(samples[0])) == decode_step_done(samples[0])
    command_decoder = StepCommandDecoder()
    command = encode_step_command("run", 1, 3, 4, 5, "", 6)
    for _ in range(2):
        assert command_decoder.decode(memoryview(command)) == decode_step_command(command)
