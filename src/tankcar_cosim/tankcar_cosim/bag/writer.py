"""Write a rosbag2-compatible MCAP bag folder from serialized (CDR) messages. No ROS import.

Layout and records as rosbag2 (Jazzy, bag format version 9) writes them:

- folder ``NAME/`` with ``NAME_0.mcap`` and ``metadata.yaml`` (see below);
- MCAP profile ``ros2``; one schema per type, named ``pkg/msg/Type``, encoding ``ros2msg``,
  data = the full definition (:func:`tankcar_cosim.bag.schema.message_definition`);
- one channel per topic, message encoding ``cdr``, metadata ``offered_qos_profiles`` (YAML
  list, version-9 layout) and ``topic_type_hash`` (RIHS01);
- a metadata record ``rosbag2`` with ``serialized_metadata`` (the YAML of
  ``rosbag2_bagfile_information``) and ``ROS_DISTRO``;
- log time = simulated time of the message's step (:func:`log_time_from_cdr`).

Chunks are small (64 KiB) and the file unbuffered, so a writer killed mid-run leaves a file
readable up to its last complete chunk (:mod:`tankcar_cosim.bag.reader` reads such files).

metadata.yaml exists from the start and is always a valid rosbag2 metadata file: written
when the writer is created, rewritten (atomically: a temporary file renamed over it) after a
completed chunk or a new topic, at most every ``METADATA_PERIOD_S`` of wall time, with the
counts and times of the chunks already in the file (``custom_data`` then says
``tankcar.bag_state: recording``), and once more at ``close`` with the final figures. A
killed writer thus leaves a folder that ``ros2 bag info`` opens and whose metadata describes
a prefix of the file; the MCAP file itself has no summary then, which
:mod:`tankcar_cosim.bag.reindex` (``tankcar bag reindex``) adds.

The MCAP records are written by :class:`tankcar_cosim.bag.mcap_writer.ChunkedMcapWriter`,
which produces the same bytes as ``mcap.writer.Writer`` (tested) at a fraction of its cost
per message.
"""

from __future__ import annotations

import os
import struct
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from tankcar_cosim.bag import schema
from tankcar_cosim.bag.mcap_writer import ChunkedMcapWriter
from tankcar_cosim.data_header import read_data_header
from tankcar_cosim.messages import RECORD_TYPES, is_stepped_record

BAG_FORMAT_VERSION = 9
DEFAULT_CHUNK_SIZE = 64 * 1024
ROS_DISTRO = "jazzy"

#: at most one metadata.yaml rewrite per this many seconds of wall time while recording (a
#: dump costs ~7 ms with libyaml for a dozen topics, ~40 ms without)
METADATA_PERIOD_S = 1.0
#: custom_data key of metadata.yaml: "recording" while the writer runs (absent once closed)
BAG_STATE_KEY = "tankcar.bag_state"
_YAML_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)

# rosbag2 writes "infinite" QoS durations as the largest rmw_time_t.
_INFINITE = {"sec": 9223372036, "nsec": 854775807}
_ZERO = {"sec": 0, "nsec": 0}


class BagWriteError(ValueError):
    """The bag cannot be written as asked (folder exists, unknown topic, ...)."""


def qos_profile(
    reliability: str = "reliable",
    durability: str = "volatile",
    history: str = "keep_last",
    depth: int = 100,
) -> dict[str, Any]:
    """One offered QoS profile in the layout of rosbag2 version 9 metadata."""
    return {
        "history": history,
        "depth": depth,
        "reliability": reliability,
        "durability": durability,
        "deadline": dict(_INFINITE),
        "lifespan": dict(_INFINITE),
        "liveliness": "automatic",
        "liveliness_lease_duration": dict(_INFINITE),
        "avoid_ros_namespace_conventions": False,
    }


def _stepped_types() -> frozenset[str]:
    """Data types with a step index: ``run_id``, ``sender``, ``uint64 step``, ``int64 t_ns``
    first (:func:`tankcar_cosim.messages.is_stepped_record`)."""
    return frozenset(name for name, cls in RECORD_TYPES.items() if is_stepped_record(cls))


STEPPED_TYPES = _stepped_types()
_INT64 = struct.Struct("<q")
_CLOCK = struct.Struct("<iI")


def _cdr_string_end(body: memoryview, offset: int) -> int:
    """Offset just after a CDR string starting at ``offset`` (aligned to 4)."""
    offset = (offset + 3) & ~3
    (length,) = struct.unpack_from("<I", body, offset)
    return offset + 4 + length


def log_time_from_cdr(type_name: str, data: bytes, macro_step_ns: int) -> int:
    """Simulated time a serialized message belongs to [ns]: its log time in the bag.

    CDR (little endian, 4-byte encapsulation header, alignment relative to the body):
    a stepped type has ``string run_id``, ``string sender``, ``uint64 step`` and
    ``int64 t_ns`` (:func:`tankcar_cosim.data_header.read_data_header`): t_ns;
    rosgraph_msgs/Clock (``int32 sec``, ``uint32 nanosec``): its time; StepCommand
    (``string run_id``, ``uint8 phase``, ``uint64 step``, ``int64 t_ns``): t_ns; StepDone
    (``string run_id``, ``string participant``, ``uint64 step``): step * macro step (the
    time of the command it answers). Every other type (RunInfo, CargoProperties: published
    before or at INITIALIZE) gets 0. Both runners use this, so their bags agree.
    """
    if len(data) < 4 or data[1] != 0x01:  # not CDR little endian: do not guess
        return 0
    body = memoryview(data)[4:]
    if type_name in STEPPED_TYPES:
        return read_data_header(data).t_ns
    if type_name == "rosgraph_msgs/msg/Clock":
        sec, nanosec = _CLOCK.unpack_from(body, 0)
        return sec * 1_000_000_000 + nanosec
    if type_name == "tankcar_msgs/msg/StepCommand":
        offset = _cdr_string_end(body, 0) + 1  # run_id, then phase (uint8)
        offset = (offset + 7) & ~7  # step (uint64) aligned to 8
        return _INT64.unpack_from(body, offset + 8)[0]
    if type_name == "tankcar_msgs/msg/StepDone":
        offset = _cdr_string_end(body, _cdr_string_end(body, 0))
        offset = (offset + 7) & ~7
        return _INT64.unpack_from(body, offset)[0] * macro_step_ns
    return 0


def log_time_from_record(record: Any, macro_step_ns: int) -> int:
    """:func:`log_time_from_cdr` of the record's CDR payload, from the record itself (the
    in-process sink's path: no parse of the bytes it has just encoded; tested equal for
    every type)."""
    kind = _LOG_TIME_KIND.get(type(record))
    if kind is None:
        kind = _LOG_TIME_KIND[type(record)] = _log_time_kind(record.ROS_TYPE)
    if kind == "t_ns":
        return int(record.t_ns)
    if kind == "step":
        return int(record.step) * macro_step_ns
    return 0


_LOG_TIME_KIND: dict[type, str] = {}


def _log_time_kind(type_name: str) -> str:
    if type_name in STEPPED_TYPES or type_name in (
        "rosgraph_msgs/msg/Clock",
        "tankcar_msgs/msg/StepCommand",
    ):
        return "t_ns"
    if type_name == "tankcar_msgs/msg/StepDone":
        return "step"
    return "none"


def index_from_cdr(data: bytes) -> int:
    """The ``uint64 step`` of a stepped type's CDR payload (little endian)."""
    return read_data_header(data).step


def bag_information(
    topics: Mapping[str, Mapping[str, Any]],
    counts: Mapping[str, int],
    time_range: tuple[int, int] | None,
    file_name: str,
    ros_distro: str = ROS_DISTRO,
    custom_data: Mapping[str, str] | None = None,
    files: Sequence[tuple[str, int, tuple[int, int] | None]] | None = None,
) -> dict[str, Any]:
    """``rosbag2_bagfile_information`` as rosbag2 writes it into metadata.yaml.

    ``topics``: {topic: {"type", "qos" (list of profiles), "hash"}} in channel order;
    ``counts``: messages per topic; ``time_range``: (first, last) log time or None.
    ``files``: for a bag of several files, (name, message count, time range) of each in
    order (``file_name`` is then not used); default: one file ``file_name`` holding all.
    """
    start = time_range[0] if time_range else 0
    duration = time_range[1] - time_range[0] if time_range else 0
    count = sum(counts.get(topic, 0) for topic in topics)
    if files is None:
        files = [(file_name, count, time_range)]
    return {
        "version": BAG_FORMAT_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": duration},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": count,
        "topics_with_message_count": [
            {
                "topic_metadata": {
                    "name": topic,
                    "type": info["type"],
                    "serialization_format": "cdr",
                    "offered_qos_profiles": info["qos"],
                    "type_description_hash": info["hash"],
                },
                "message_count": counts.get(topic, 0),
            }
            for topic, info in topics.items()
        ],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [name for name, _, _ in files],
        "files": [
            {
                "path": name,
                "starting_time": {"nanoseconds_since_epoch": span[0] if span else 0},
                "duration": {"nanoseconds": span[1] - span[0] if span else 0},
                "message_count": file_count,
            }
            for name, file_count, span in files
        ],
        "custom_data": dict(custom_data) if custom_data else None,
        "ros_distro": ros_distro,
    }


def write_metadata_yaml(folder: Path, information: Mapping[str, Any]) -> None:
    """Write ``folder/metadata.yaml`` atomically (a temporary file renamed over it)."""
    text = yaml.dump(
        {"rosbag2_bagfile_information": dict(information)}, Dumper=_YAML_DUMPER, sort_keys=False
    )
    temporary = folder / "metadata.yaml.tmp"
    temporary.write_text(text)
    temporary.replace(folder / "metadata.yaml")


class _DirectFile:
    """A write-only file whose every ``write`` reaches the kernel at once.

    The mcap writer wraps a raw file in a BufferedWriter it never flushes; it writes a
    whole chunk per call, so without a user-space buffer a killed writer loses at most
    the chunk being built.
    """

    def __init__(self, path: Path):
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        self._position = 0

    def write(self, data) -> int:
        view = memoryview(data)
        while view:
            written = os.write(self._fd, view)
            view = view[written:]
            self._position += written
        return len(data)

    def tell(self) -> int:
        return self._position

    def flush(self) -> None:
        pass

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1


class BagWriter:
    """Write one bag folder. ``add_topic`` every topic first, then ``write``; ``close``."""

    def __init__(
        self,
        folder: str | Path,
        *,
        chunk_size: int = DEFAULT_CHUNK_SIZE,
        compression: str = "zstd",
        ros_distro: str = ROS_DISTRO,
        file_name: str | None = None,
    ):
        self.folder = Path(folder)
        if self.folder.exists() and any(self.folder.iterdir()):
            # keep foreign files only if they are not a bag (the runner puts the scenario here)
            if list(self.folder.glob("*.mcap")) or (self.folder / "metadata.yaml").exists():
                raise BagWriteError(f"bag folder {self.folder} already holds a bag")
        self.folder.mkdir(parents=True, exist_ok=True)
        self.file_name = file_name or f"{self.folder.name}_0.mcap"
        self.path = self.folder / self.file_name
        self.ros_distro = ros_distro
        if compression not in ("zstd", "lz4", "none", ""):
            raise BagWriteError(f"compression must be 'zstd', 'lz4' or 'none', got {compression!r}")
        # Unbuffered: each completed chunk reaches the file at once (killed writer).
        self._stream = _DirectFile(self.path)
        self._writer = ChunkedMcapWriter(
            self._stream,
            chunk_size=chunk_size,
            compression="" if compression == "none" else compression,
        )
        self._writer.start(profile="ros2", library="tankcar_cosim")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._topics: dict[str, dict[str, Any]] = {}
        self._sequence = 0
        self.closed = False
        self._metadata_written_at = -float("inf")
        self._writer.on_chunk_written = self._refresh_metadata
        self._write_live_metadata()

    def add_topic(
        self,
        topic: str,
        type_name: str,
        definition: str,
        type_hash: str,
        qos_profiles: list[dict[str, Any]] | None = None,
    ) -> None:
        if topic in self._channels:
            if self._topics[topic]["type"] != type_name:
                raise BagWriteError(
                    f"topic {topic} added twice with types {self._topics[topic]['type']} "
                    f"and {type_name}"
                )
            return
        if type_name not in self._schemas:
            self._schemas[type_name] = self._writer.register_schema(
                name=type_name, encoding="ros2msg", data=definition.encode()
            )
        profiles = qos_profiles if qos_profiles is not None else [qos_profile()]
        profiles_yaml = yaml.safe_dump(profiles, sort_keys=False).strip()
        self._channels[topic] = self._writer.register_channel(
            topic=topic,
            message_encoding="cdr",
            schema_id=self._schemas[type_name],
            metadata={"offered_qos_profiles": profiles_yaml, "topic_type_hash": type_hash},
        )
        self._topics[topic] = {
            "type": type_name,
            "qos": profiles,
            "hash": type_hash,
        }
        self._refresh_metadata()

    def add_installed_topic(
        self, topic: str, type_name: str, qos_profiles: list[dict[str, Any]] | None = None
    ) -> None:
        """:meth:`add_topic` with the definition and type hash of the installed type
        (:mod:`tankcar_cosim.bag.schema`): what the recorder, the in-process bag sink and
        the visual channel write."""
        self.add_topic(
            topic,
            type_name,
            schema.message_definition(type_name),
            schema.type_hash(type_name),
            qos_profiles,
        )

    def has_topic(self, topic: str) -> bool:
        return topic in self._channels

    def channel_id(self, topic: str) -> int:
        """The MCAP channel id of an added topic (for :meth:`write_channel`)."""
        channel = self._channels.get(topic)
        if channel is None:
            raise BagWriteError(f"topic {topic} was not added to bag {self.folder}")
        return channel

    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int | None = None):
        channel = self._channels.get(topic)
        if channel is None:
            raise BagWriteError(f"topic {topic} was not added to bag {self.folder}")
        sequence = self._sequence
        self._sequence = sequence + 1
        self._writer.add_message(
            channel,
            log_time_ns,
            data,
            log_time_ns if publish_time_ns is None else publish_time_ns,
            sequence,
        )

    def write_channel(self, channel_id: int, data: bytes, log_time_ns: int) -> None:
        """:meth:`write` by channel id (:meth:`channel_id`), publish time = log time: the
        recorder's per-message path (no topic look-up, no check of the id)."""
        sequence = self._sequence
        self._sequence = sequence + 1
        self._writer.add_message(channel_id, log_time_ns, data, log_time_ns, sequence)

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """An MCAP metadata record (``close`` writes the one named ``rosbag2``)."""
        self._writer.add_metadata(name, data)

    @property
    def message_counts(self) -> dict[str, int]:
        by_id = self._writer.channel_message_counts()
        return {topic: by_id.get(channel, 0) for topic, channel in self._channels.items()}

    def bag_information(
        self, custom_data: Mapping[str, str] | None = None, written_only: bool = False
    ) -> dict[str, Any]:
        """``rosbag2_bagfile_information`` of this bag: of every message written so far, or
        (``written_only``) of those in the chunks already in the file."""
        if written_only:
            by_id = self._writer.written_message_counts()
            counts = {topic: by_id.get(channel, 0) for topic, channel in self._channels.items()}
            time_range = self._writer.written_time_range()
        else:
            counts, time_range = self.message_counts, self._writer.time_range()
        return bag_information(
            self._topics, counts, time_range, self.file_name, self.ros_distro, custom_data
        )

    def _refresh_metadata(self) -> None:
        """A chunk reached the file or a topic was added: rewrite metadata.yaml, unless it
        was rewritten less than METADATA_PERIOD_S ago (it then describes a shorter prefix
        until the next refresh, still a valid one)."""
        if time.monotonic() - self._metadata_written_at >= METADATA_PERIOD_S:
            self._write_live_metadata()

    def _write_live_metadata(self) -> None:
        information = self.bag_information({BAG_STATE_KEY: "recording"}, written_only=True)
        write_metadata_yaml(self.folder, information)
        self._metadata_written_at = time.monotonic()

    def close(self, custom_data: Mapping[str, str] | None = None) -> None:
        """Finish the MCAP file (metadata record, summary) and write metadata.yaml."""
        if self.closed:
            return
        self.closed = True
        information = self.bag_information(custom_data)
        self._writer.add_metadata(
            "rosbag2",
            {
                "serialized_metadata": yaml.safe_dump(information, sort_keys=False),
                "ROS_DISTRO": self.ros_distro,
            },
        )
        self._writer.on_chunk_written = None
        self._writer.finish()
        self._stream.close()
        write_metadata_yaml(self.folder, information)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc_info) -> None:
        self.close()
