"""The step-indexed topics of a bag as numpy columns, read with the runtime's bag reader.

The bag is opened and read by :class:`tankcar_cosim.bag.reader.BagReader` (rosbag2 folder or
single ``.mcap`` file, split files in metadata order, a killed writer's file up to its last
complete chunk, no ROS runtime); this module only turns the payloads of the wanted topics
into columns, in the one linear pass that reader makes. All payloads of a topic are decoded
at once with numpy where the wanted fields lie in the message's fixed-size prefix
(:mod:`tankcar_cosim.cdr.columns`, on the layout parsed from the definition stored in the
bag), else message by message with the reader's mcap_ros2
decoder.

The result is columnar: per topic the step indices, the times and one numpy array per field
(shape ``(n,)`` or ``(n, k)`` for fixed-size array fields), sorted by step index. A bag the
reader refuses is a :class:`tankcar_analysis.errors.BagError` with the reader's message.
"""

from __future__ import annotations

import struct
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tankcar_cosim.bag.reader import BagReader, BagReadError
from tankcar_cosim.cdr.columns import can_decode, decode_fixed_prefix, fixed_prefix_dtype
from tankcar_cosim.cdr.layout import (
    UnknownMessageTypeError,
    canonical_type_name,
    schema_layouts,
)

from .errors import BagError


@dataclass
class TopicSeries:
    """The messages of one topic, one row per step, sorted by step index."""

    topic: str
    step: np.ndarray  # int64 step index k
    t_ns: np.ndarray  # int64 simulated time t_k [ns]
    fields: dict[str, np.ndarray] = field(default_factory=dict)

    def __len__(self) -> int:
        return int(self.step.size)

    def field(self, name: str) -> np.ndarray:
        try:
            return self.fields[name]
        except KeyError as error:
            raise BagError(f"topic '{self.topic}' was read without field '{name}'") from error


@dataclass
class BagContents:
    """What one linear pass over a bag found."""

    series: dict[str, TopicSeries]
    latched: dict[str, dict]
    topics: dict[str, str]  # topic -> message type, every channel of the bag
    truncated: list[str]  # "FILE: what cut it" for files read up to a cut (writer killed)
    last: dict[str, dict] = field(default_factory=dict)  # topic -> fields of its last message
    custom_data: dict[str, str] = field(default_factory=dict)  # of metadata.yaml


@dataclass
class _Payloads:
    """The kept payloads of one topic (all of its type and encoding)."""

    topic: str
    type_name: str
    encoding: str
    data: list[bytes] = field(default_factory=list)


def _columns_fast(
    reader: BagReader, payloads: _Payloads, names: list[str]
) -> dict[str, np.ndarray] | None:
    """All wanted fields of all messages of a topic via the fixed-prefix numpy layout, or None
    if the type's layout does not cover them (or a payload is not little-endian CDR)."""
    if payloads.encoding != "cdr":
        return None
    try:
        definition = reader.schema_text(payloads.type_name)
        layouts = schema_layouts(payloads.type_name, definition)
    except (BagReadError, UnknownMessageTypeError, ValueError):
        return None  # the per-message decoder says what is wrong with the schema
    dtype = fixed_prefix_dtype(layouts[canonical_type_name(payloads.type_name)])
    if dtype is None or not set(names) <= set(dtype.names):
        return None
    if not all(can_decode(data, dtype) for data in payloads.data):
        return None
    table = decode_fixed_prefix(payloads.data, dtype)
    return {name: np.array(table[name]) for name in names}


def _decode(reader: BagReader, payloads: _Payloads, data: bytes, index: int):
    """One message decoded with the bag's stored definition, or a BagError naming the bag,
    topic, type and message: a payload that does not fit its schema (a damaged file, or
    bytes written under another version of the message) is bad input, not a traceback."""
    try:
        return reader.decoder(payloads.type_name, payloads.encoding)(data)
    except (UnicodeDecodeError, struct.error, IndexError, ValueError, EOFError) as error:
        raise BagError(
            f"bag '{reader.path}': topic '{payloads.topic}' message {index} does not decode as "
            f"{payloads.type_name} with the definition stored in the bag ({error})"
        ) from None


def _columns_slow(
    reader: BagReader, payloads: _Payloads, names: list[str]
) -> dict[str, np.ndarray]:
    columns: dict[str, list] = {name: [] for name in names}
    for index, data in enumerate(payloads.data):
        message = _decode(reader, payloads, data, index)
        for name in names:
            try:
                columns[name].append(getattr(message, name))
            except AttributeError as error:
                raise BagError(
                    f"bag '{reader.path}': topic '{payloads.topic}' messages have no field '{name}'"
                ) from error
    return {name: np.asarray(values) for name, values in columns.items()}


def read_series(
    bag_path: str | Path,
    wanted: Mapping[str, Iterable[str]],
    latched: Mapping[str, Iterable[str]] = {},  # noqa: B006 (read only)
    last: Mapping[str, Iterable[str]] = {},  # noqa: B006 (read only)
) -> BagContents:
    """Read step-indexed topics and latched topics of a bag in one pass.

    ``wanted`` maps topic -> field names to keep, one row per message; every message must
    carry ``step`` and ``t_ns`` (all data messages of the contract do, SPEC 4.2). ``latched``
    maps topic -> field names of the first message to keep as a dict (RunInfo,
    CargoProperties); ``last`` likewise for the last message of a topic (the StepCommand
    that ended the run). Topics absent from the bag are absent from the result (the caller
    decides which are required). A step index that occurs twice on one topic is an error: the
    lockstep contract publishes each step once, so a duplicate means a corrupt or merged bag.
    """
    try:
        return _read_series(bag_path, wanted, latched, last)
    except BagReadError as error:
        raise BagError(str(error)) from None


def _read_series(bag_path, wanted, latched, last) -> BagContents:
    reader = BagReader(bag_path)
    field_names = {topic: ["step", "t_ns", *names] for topic, names in wanted.items()}
    latched_names = {topic: list(names) for topic, names in latched.items()}
    last_names = {topic: list(names) for topic, names in last.items()}
    collected: dict[str, _Payloads] = {}
    for raw in reader.raw_messages(set(field_names) | set(latched_names) | set(last_names)):
        entry = collected.get(raw.topic)
        if entry is None:
            entry = collected[raw.topic] = _Payloads(raw.topic, raw.type_name, raw.encoding)
        if raw.topic in latched_names and entry.data:
            continue  # the first latched message is the one
        if raw.topic in last_names:
            entry.data[:] = [raw.data]  # only the last one is kept
            continue
        entry.data.append(raw.data)
    found_latched, found_last = {}, {}
    for found, names_of in ((found_latched, latched_names), (found_last, last_names)):
        for topic, names in names_of.items():
            if topic in collected:
                payloads = collected[topic]
                message = _decode(reader, payloads, payloads.data[-1], len(payloads.data) - 1)
                found[topic] = {n: getattr(message, n, None) for n in names}
    result: dict[str, TopicSeries] = {}
    for topic, names in field_names.items():
        if topic not in collected:
            continue
        payloads = collected[topic]
        columns = _columns_fast(reader, payloads, names) or _columns_slow(reader, payloads, names)
        step = columns["step"].astype(np.int64)
        order = np.argsort(step, kind="stable")
        step = step[order]
        duplicate = np.flatnonzero(np.diff(step) == 0)
        if duplicate.size:
            raise BagError(
                f"bag '{bag_path}': topic '{topic}' has step {int(step[duplicate[0]])} twice"
            )
        series = TopicSeries(topic=topic, step=step, t_ns=columns["t_ns"].astype(np.int64)[order])
        for name in names[2:]:
            series.fields[name] = columns[name][order]
        result[topic] = series
    return BagContents(
        result,
        found_latched,
        reader.topics(),
        reader.truncations,
        found_last,
        reader.custom_data,
    )
