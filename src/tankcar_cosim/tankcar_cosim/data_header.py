"""The header of every data message: whose run, which sender, which step. No ROS import.

Every data type of the contract (TrackInput, TankMotion, SloshWrench, VehicleState,
WheelRailContacts, CargoProperties, Signal) starts with ``string run_id`` (the run the
message belongs to: StepCommand.run_id) and ``string sender`` (the participant name of its
producer, as in the scenario); a stepped type continues with ``uint64 step`` and
``int64 t_ns`` (docs/protocol.md, "Data messages"). A producer stamps them
(:func:`stamp`); every consumer (a participant's inputs, the recorder) reads them from the
CDR bytes as received (:func:`read_data_header`, a few struct reads: no whole decode) and
drops a message whose run id or sender is not the expected one (:func:`foreign_reason`)
as *foreign* (:mod:`tankcar_cosim.dropped_messages`), one that does not parse as
*malformed*.

CDR (XCDR1, little endian, alignment relative to the body after the 4-byte header): a
string is a uint32 length (with the NUL, aligned to 4), its UTF-8 bytes and the NUL;
``step`` is aligned to 8. So the header ends at an 8-aligned body offset and the fields
after it lie at offsets independent of the two strings' lengths
(:func:`fixed_sample_size`).
"""

from __future__ import annotations

import struct
from collections.abc import Iterable
from typing import Any, NamedTuple

_U32 = struct.Struct("<I")
_STEP_T_NS = struct.Struct("<Qq")
HEADER_BYTES = 4  # CDR encapsulation header


class DataHeaderError(ValueError):
    """A sample whose data header cannot be read (not CDR, truncated, bad string)."""


class DataHeader(NamedTuple):
    run_id: str
    sender: str
    step: int  # -1 for a latched type (no index)
    t_ns: int  # 0 for a latched type
    end: int  # offset in the sample just after the header (step and t_ns included)


def read_data_header(data: bytes, stepped: bool = True) -> DataHeader:
    """The header of a data message's CDR sample; :class:`DataHeaderError` says what is
    wrong with the bytes (never another exception, whatever they are)."""
    size = len(data)
    if size < HEADER_BYTES or data[0] != 0 or data[1] != 1:
        raise DataHeaderError(f"{size} bytes, not a little-endian CDR sample")
    offset = HEADER_BYTES
    texts = []
    for name in ("run_id", "sender"):
        offset += -(offset - HEADER_BYTES) & 3
        if offset + 4 > size:
            raise DataHeaderError(f"{size} bytes: the sample ends before field {name}")
        (length,) = _U32.unpack_from(data, offset)
        offset += 4
        end = offset + length
        if length == 0 or end > size or data[end - 1] != 0:
            raise DataHeaderError(f"field {name}: not a CDR string (length {length})")
        try:
            texts.append(bytes(data[offset : end - 1]).decode())
        except UnicodeDecodeError as error:
            raise DataHeaderError(f"field {name}: not UTF-8 ({error})") from None
        offset = end
    if not stepped:
        return DataHeader(texts[0], texts[1], -1, 0, offset)
    offset += -(offset - HEADER_BYTES) & 7
    if offset + _STEP_T_NS.size > size:
        raise DataHeaderError(f"{size} bytes: the sample ends before field step")
    step, t_ns = _STEP_T_NS.unpack_from(data, offset)
    return DataHeader(texts[0], texts[1], step, t_ns, offset + _STEP_T_NS.size)


def header_end(data: bytes) -> int:
    """:func:`read_data_header` ``(data).end`` of a stepped sample whose header was read
    (checked) already: the two string lengths and the alignment only, no check and no
    decoding (the visual channel's path, for its own copies of accepted samples)."""
    (length,) = _U32.unpack_from(data, HEADER_BYTES)
    offset = HEADER_BYTES + 4 + length
    offset += -(offset - HEADER_BYTES) & 3
    (length,) = _U32.unpack_from(data, offset)
    offset += 4 + length
    offset += -(offset - HEADER_BYTES) & 7
    return offset + _STEP_T_NS.size


def foreign_reason(header: DataHeader, run_id: str, senders: str | Iterable[str] | None) -> str:
    """Why a message with ``header`` is not the run's data; empty if it is.

    ``run_id``: the run served ('' while unknown: not checked). ``senders``: the expected
    producer's participant name, or the names any of which may have sent it (a topic whose
    producer is not known), or None (not checked)."""
    if run_id and header.run_id != run_id:
        return f"message of run {header.run_id!r} from {header.sender!r} (this run: {run_id!r})"
    if senders is None:
        return ""
    if isinstance(senders, str):
        if header.sender != senders:
            return f"sender {header.sender!r} is not the topic's producer {senders!r}"
        return ""
    names = set(senders)
    if names and header.sender not in names:
        return f"sender {header.sender!r} is not a participant of this run ({sorted(names)})"
    return ""


def stamp(record: Any, run_id: str, sender: str) -> Any:
    """Put the run id and the producer's name into a data record (in place); the record."""
    record.run_id = run_id
    record.sender = sender
    return record


def fixed_sample_size(header_end: int, body_size_after_header: int | None) -> int | None:
    """Size of a sample whose header ends at ``header_end`` (an offset in the sample, from
    :func:`read_data_header`), for a type whose fields after the header have a fixed
    size; None when they do not. The sample is padded to a multiple of 4."""
    if body_size_after_header is None:
        return None
    size = header_end + body_size_after_header
    return size + (-size & 3)
