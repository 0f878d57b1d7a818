"""CDR of the lockstep's control messages (StepCommand, StepDone, /clock). No ROS import.

The coordinator and every participant exchange StepCommand and StepDone on every macro
step; building and reading them as generated ROS message objects (Python setters with
type checks, conversion to C, rmw serialization; and the reverse on receipt) is a large
part of a step's Python time. The runtime publishes these bytes with
``Publisher.publish(bytes)`` (rclpy's serialized-message path) and reads raw subscriptions
with :func:`decode_step_command` / :func:`decode_step_done`.

Every codec here is generated from the installed ``.msg`` definitions by the CDR layer
(:mod:`tankcar_cosim.cdr`; wire format there), which ``test_cosim_cdr.py`` checks against
``rclpy.serialization``: a field added to StepCommand.msg or StepDone.msg reaches these
bytes with no hand edit (only the argument lists below name the fields). The hot loop's
fast paths are :meth:`CdrCodec.specialize` codecs of the same layer: the run id (and
participant) of a run, and an empty ``reason`` / ``message`` (every STEP and every OK
answer), folded into one ``struct`` with the fixed fields; a sample that is not of that
kind goes through the general codec. ``test_cosim_control_cdr.py`` checks fast against
general.
"""

from __future__ import annotations

import struct

from tankcar_cosim.cdr import HEADER, CdrDecodingError, codec
from tankcar_cosim.cdr.layout import installed_layouts

__all__ = [
    "HEADER",
    "PHASE_MAX",
    "STATUS_MAX",
    "ControlCdrError",
    "StepCommandDecoder",
    "StepCommandEncoder",
    "StepCommandFields",
    "StepDoneDecoder",
    "StepDoneEncoder",
    "StepDoneFields",
    "decode_step_command",
    "decode_step_done",
    "encode_clock",
    "encode_step_command",
    "encode_step_done",
]

_COMMAND_TYPE = "tankcar_msgs/msg/StepCommand"
_DONE_TYPE = "tankcar_msgs/msg/StepDone"
_CLOCK_TYPE = "rosgraph_msgs/msg/Clock"
_COMMAND = codec(_COMMAND_TYPE)
_DONE = codec(_DONE_TYPE)
_CLOCK = codec(_CLOCK_TYPE)
# the whole Clock sample, header first: "<4s" then the layer's struct of builtin_interfaces/Time
_CLOCK_SAMPLE = struct.Struct("<4s" + _CLOCK.static_struct.format.lstrip("<"))

#: the decoded messages: named tuples of the .msg fields, in .msg order
StepCommandFields = _COMMAND.factories[_COMMAND.type_name]
StepDoneFields = _DONE.factories[_DONE.type_name]


def _largest_constant(type_name: str, prefix: str) -> int:
    constants = installed_layouts(type_name)[type_name].constants
    return max(c.value for c in constants if c.name.startswith(prefix))


#: the largest StepCommand.PHASE_* / StepDone.STATUS_* (a larger one is a malformed sample)
PHASE_MAX = _largest_constant(_COMMAND_TYPE, "PHASE_")
STATUS_MAX = _largest_constant(_DONE_TYPE, "STATUS_")
#: run ids / participants a decoder keeps fast paths for (a long-lived reader of many runs)
_LEARNED_MAX = 64


class ControlCdrError(CdrDecodingError):
    """A control message buffer does not fit its layout (names the type and the field)."""


def encode_step_command(
    run_id: str, phase: int, step: int, t_ns: int, dt_ns: int, reason: str, wall_time_ns: int
) -> bytes:
    """The CDR sample of a tankcar_msgs/StepCommand."""
    return _COMMAND.encode_fields(run_id, phase, step, t_ns, dt_ns, reason, wall_time_ns)


def encode_step_done(
    run_id: str,
    participant: str,
    step: int,
    phase: int,
    status: int,
    message: str,
    wall_time_ns: int,
    compute_time_ns: int,
) -> bytes:
    """The CDR sample of a tankcar_msgs/StepDone."""
    return _DONE.encode_fields(
        run_id, participant, step, phase, status, message, wall_time_ns, compute_time_ns
    )


def encode_clock(t_ns: int) -> bytes:
    """The CDR sample of a rosgraph_msgs/Clock at ``t_ns`` (>= 0) nanoseconds."""
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    return _CLOCK_SAMPLE.pack(HEADER, sec, nanosec)


class StepCommandEncoder:
    """:func:`encode_step_command` for one run id: ``encode(phase, step, t_ns, dt_ns, reason,
    wall_time_ns)`` (the fields after ``run_id``); a command with an empty ``reason`` (every
    STEP) is one ``struct.pack``."""

    def __init__(self, run_id: str):
        self.run_id = run_id
        self.encode = _COMMAND.specialize({"run_id": run_id}, {"reason": ""}).encode_fields


class StepDoneEncoder:
    """:func:`encode_step_done` for one (run id, participant): ``encode(step, phase, status,
    message, wall_time_ns, compute_time_ns)`` (the fields after ``participant``); a StepDone
    with an empty ``message`` (every OK answer) is one ``struct.pack``."""

    def __init__(self, run_id: str, participant: str):
        self.run_id = run_id
        self.participant = participant
        self.encode = _DONE.specialize(
            {"run_id": run_id, "participant": participant}, {"message": ""}
        ).encode_fields


def _checked_command(fields):
    if fields.phase > PHASE_MAX:
        raise ControlCdrError(f"StepCommand.phase: {fields.phase} is not a phase")
    return fields


def _checked_done(fields):
    if fields.phase > PHASE_MAX or fields.status > STATUS_MAX:
        raise ControlCdrError(
            f"StepDone: phase {fields.phase} / status {fields.status} out of range"
        )
    return fields


def _decoded(type_codec, data: bytes):
    try:
        return type_codec.decode(data)
    except CdrDecodingError as error:
        raise ControlCdrError(str(error)) from None


def decode_step_command(data: bytes) -> StepCommandFields:
    """The fields of a serialized tankcar_msgs/StepCommand."""
    return _checked_command(_decoded(_COMMAND, data))


def decode_step_done(data: bytes) -> StepDoneFields:
    """The fields of a serialized tankcar_msgs/StepDone."""
    return _checked_done(_decoded(_DONE, data))


class StepCommandDecoder:
    """:func:`decode_step_command` with a fast path for the commands of one run: once a
    command without ``reason`` has been read, a command of that run without reason is read
    with one ``struct.unpack`` (every STEP). ``decode`` is the generated function itself
    (the general decoder is its fallback)."""

    def __init__(self):
        self._run_id: str | None = None
        self.decode = self._general

    def _general(self, data: bytes) -> StepCommandFields:
        fields = decode_step_command(data)
        if not fields.reason and fields.run_id != self._run_id:
            self._run_id = fields.run_id
            special = _COMMAND.specialize(
                {"run_id": fields.run_id}, {"reason": ""}, {"phase": PHASE_MAX}
            )
            self.decode = special.decoder_with_fallback(self._general)
        return fields


class StepDoneDecoder:
    """:func:`decode_step_done` with a fast path for the answers of known participants:
    once a StepDone without ``message`` has been read from a (run id, participant), such an
    answer of theirs is read with one ``struct.unpack`` (every OK answer). Per sample size,
    a chain of generated functions, one per known (run id, participant) of that size, each
    falling back to the next and the last to the general decoder."""

    def __init__(self):
        # (run id, participant) -> (sample size, specialized codec), latest learned last
        self._known: dict[tuple[str, str], tuple[int, object]] = {}
        self._by_size: dict[int, object] = {}

    def decode(self, data: bytes) -> StepDoneFields:
        fast = self._by_size.get(len(data))
        return fast(data) if fast is not None else self._general(data)

    def _general(self, data: bytes) -> StepDoneFields:
        fields = decode_step_done(data)
        key = (fields.run_id, fields.participant)
        if not fields.message and key not in self._known:
            fixed = {"run_id": fields.run_id, "participant": fields.participant}
            bounds = {"phase": PHASE_MAX, "status": STATUS_MAX}
            special = _DONE.specialize(fixed, {"message": ""}, bounds)
            self._known[key] = (len(data), special)
            if len(self._known) > _LEARNED_MAX:
                del self._known[next(iter(self._known))]
            self._by_size = {}
            for size, known in self._known.values():  # the latest learned is tried first
                chained = self._by_size.get(size, self._general)
                self._by_size[size] = known.decoder_with_fallback(chained)
        return fields
