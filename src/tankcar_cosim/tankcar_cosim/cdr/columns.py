"""Many CDR samples of one type at once as numpy columns: the fixed-offset prefix of a
layout (:mod:`tankcar_cosim.cdr.layout`) viewed as one structured array. No ROS import.

Why: decoding message by message costs microseconds per sample (mcap_ros2 about 0.1 ms per
WheelRailContacts), while most of the contract's step messages are fixed-size records: all
payloads of a topic can be one ``numpy.frombuffer`` (the analysis's bag columns,
``tankcar_analysis.bag_series``).

Wire format as :mod:`tankcar_cosim.cdr.codec` writes it. Everything up to the first field of
variable size (a string, a sequence, a nested message) sits at offsets that do not depend on
the values: that *fixed prefix* is what is read here; fields after it are left to the
per-message decoder (as is big-endian data).

Leading strings: the contract's data types start with ``string run_id, string sender``
(docs/protocol.md, "Data messages"), then ``uint64 step``. A string is a uint32 length
(aligned to 4), its bytes and a NUL, so the fields after leading strings start where the
strings end, aligned to the first one's size; when that is 8 (the largest alignment) their
offsets relative to that start do not depend on the strings. Such a prefix is read after
locating its start in each payload (two uint32 reads per message).
"""

from __future__ import annotations

import struct

import numpy as np

from tankcar_cosim.cdr.codec import NUMPY_DTYPES
from tankcar_cosim.cdr.layout import PRIMITIVE_SIZES, MessageLayout

_HEADER_BYTES = 4
_LITTLE_ENDIAN_CDR = b"\x00\x01"
_U32 = struct.Struct("<I")


def fixed_prefix_dtype(layout: MessageLayout) -> np.dtype | None:
    """numpy dtype of the fixed-offset fields at the start of a message (offsets relative to
    the end of the CDR header, or of the leading strings: ``metadata["leading_strings"]``),
    or None if there are none."""
    names, formats, offsets = [], [], []
    offset = 0
    leading_strings = 0
    for field in layout.fields:
        if not names and field.type == "string" and not field.array:
            leading_strings += 1  # run_id, sender: skipped per payload (module docstring)
            continue
        if field.type not in PRIMITIVE_SIZES or field.array == "sequence":
            break  # string, nested message, sequence: variable from here on
        size = PRIMITIVE_SIZES[field.type]
        if leading_strings and not names and size != 8:
            return None  # the layout after the strings would depend on their lengths
        offset += -offset & (size - 1)  # CDR alignment
        code = np.dtype(np.bool_) if field.type == "bool" else NUMPY_DTYPES[field.type]
        names.append(field.name)
        formats.append((code, (field.count,)) if field.array else code)
        offsets.append(offset)
        offset += size * (field.count if field.array else 1)
    if not names:
        return None
    return np.dtype(
        {"names": names, "formats": formats, "offsets": offsets, "itemsize": offset},
        metadata={"leading_strings": leading_strings},
    )


def _prefix_start(payload: bytes, dtype: np.dtype) -> int | None:
    """Offset in ``payload`` where the fixed prefix starts (after the leading strings,
    aligned to 8), or None if the strings do not fit the payload."""
    offset = _HEADER_BYTES
    count = (dtype.metadata or {}).get("leading_strings", 0)
    if not count:
        return offset
    size = len(payload)
    for _ in range(count):
        offset += -(offset - _HEADER_BYTES) & 3
        if offset + 4 > size:
            return None
        offset += 4 + _U32.unpack_from(payload, offset)[0]
    return offset + (-(offset - _HEADER_BYTES) & 7)


def can_decode(payload: bytes, dtype: np.dtype) -> bool:
    """Little-endian CDR long enough to hold the fixed prefix."""
    if payload[:2] != _LITTLE_ENDIAN_CDR:
        return False
    start = _prefix_start(payload, dtype)
    return start is not None and len(payload) >= start + dtype.itemsize


def decode_fixed_prefix(payloads: list[bytes], dtype: np.dtype) -> np.ndarray:
    """Structured array (one row per payload) of the fixed-prefix fields of ``dtype``."""
    size = dtype.itemsize
    if not (dtype.metadata or {}).get("leading_strings", 0):
        end = _HEADER_BYTES + size
        joined = b"".join(payload[_HEADER_BYTES:end] for payload in payloads)
    else:
        parts = []
        for payload in payloads:
            start = _prefix_start(payload, dtype)
            parts.append(payload[start : start + size])
        joined = b"".join(parts)
    return np.frombuffer(joined, dtype=dtype, count=len(payloads))
