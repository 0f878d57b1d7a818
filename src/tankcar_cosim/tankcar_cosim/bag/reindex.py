"""``tankcar bag reindex BAG``: make the bag of a killed writer a complete bag again. No ROS.

What rosbag2's ``ros2 bag reindex`` does (rebuild metadata.yaml from the storage files),
plus what a killed MCAP writer needs: its file ends after the last complete chunk (or in
the middle of the next one) and has no summary section nor footer, which some readers
(rosbags) refuse. The bag's files are found as the reader finds them
(:func:`tankcar_cosim.bag.reader.bag_files`): in the order of metadata.yaml when it lists
exactly the folder's ``.mcap`` files, else every ``.mcap`` file of the folder by name (a
metadata.yaml that is damaged or out of date is what reindex replaces). For each file:

- a complete file (it ends with a footer and the closing magic) is left as it is and only
  metadata.yaml is rebuilt from its messages;
- a file without footer is read record by record (CRCs of the chunks checked) up to the
  last complete chunk, and rewritten (:class:`tankcar_cosim.bag.writer.BagWriter`: the same
  schemas, channels with their QoS and type hash metadata, and messages with their log and
  publish times, in file order, hence with the same sequence numbers) into a temporary
  folder inside the bag folder; the new file then replaces the old one and metadata.yaml
  is written (both renames atomic; an interrupted reindex leaves the old file, and running
  it again finishes the job).

The messages of the partial last chunk, if any, cannot be recovered (a chunk is one
compressed block with a length and a CRC); how many bytes were dropped is reported. The
rebuilt metadata.yaml says in ``custom_data`` (``tankcar.reindex``) that the file was
recovered, when and what was lost, so that an analysis can say the run is incomplete.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass
from pathlib import Path

import yaml
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader

from tankcar_cosim.bag.reader import (
    BagReadError,
    bag_files,
    check_mcap_start,
    describe_read_error,
    read_metadata,
)
from tankcar_cosim.bag.writer import BagWriter, bag_information, write_metadata_yaml

#: custom_data key of a rebuilt metadata.yaml: what reindex found and did (the same key is
#: read by ``tankcar bag info`` and tankcar_analysis.run_end)
REINDEX_KEY = "tankcar.reindex"
_TEMPORARY = ".reindex"


class ReindexError(ValueError):
    """The folder is not a bag reindex can rebuild (names the file)."""


@dataclass(frozen=True)
class FileResult:
    """What reindex found in one MCAP file of the bag."""

    mcap_path: Path
    rewritten: bool  # the file had no footer and was rewritten from its complete chunks
    message_count: int
    dropped_bytes: int  # bytes after the last complete record (a partial chunk)
    problem: str  # why the file was incomplete ("" when it was complete)
    time_range: tuple[int, int] | None = None  # first and last log time

    def summary(self) -> str:
        span = ""
        if self.time_range is not None:
            first, last = self.time_range[0] * 1e-9, self.time_range[1] * 1e-9
            span = f", log time {first:.6f} .. {last:.6f} s"
        if not self.rewritten:
            return f"{self.mcap_path.name}: complete; {self.message_count} messages{span}"
        return (
            f"{self.mcap_path.name}: had no summary ({self.problem}); rewritten with its "
            f"{self.message_count} messages in complete chunks{span}; {self.dropped_bytes} "
            "byte(s) after the last complete chunk dropped"
        )


@dataclass(frozen=True)
class ReindexResult:
    """What reindex found and did, per file (in the bag's order) and for the whole bag."""

    files: tuple[FileResult, ...]
    counts: dict[str, int]  # messages per topic, every file

    @property
    def mcap_path(self) -> Path:
        """The bag's first (for a bag of one file: its only) MCAP file."""
        return self.files[0].mcap_path

    @property
    def rewritten(self) -> bool:
        return any(file.rewritten for file in self.files)

    @property
    def message_count(self) -> int:
        return sum(file.message_count for file in self.files)

    @property
    def dropped_bytes(self) -> int:
        return sum(file.dropped_bytes for file in self.files)

    @property
    def problem(self) -> str:
        return "; ".join(f"{f.mcap_path.name}: {f.problem}" for f in self.files if f.problem)

    @property
    def first_log_time_ns(self) -> int | None:
        times = [file.time_range[0] for file in self.files if file.time_range]
        return min(times) if times else None

    @property
    def last_log_time_ns(self) -> int | None:
        times = [file.time_range[1] for file in self.files if file.time_range]
        return max(times) if times else None

    def summary(self) -> str:
        return "\n".join(file.summary() for file in self.files)


class _CountingFile:
    """A read-only file that tracks how far the reader got (end of the last whole record)."""

    def __init__(self, path: Path):
        self._file = open(path, "rb")  # noqa: SIM115 - closed by close()
        self.position = 0

    def read(self, size: int = -1) -> bytes:
        data = self._file.read(size)
        self.position += len(data)
        return data

    def close(self) -> None:
        self._file.close()


def _bag_files(folder: Path) -> list[Path]:
    """The bag's MCAP files in reading order (module docstring), each checked to start as
    an MCAP file."""
    if not folder.is_dir():
        raise ReindexError(f"{folder}: not a bag folder (give the folder, not a file)")
    present = set(folder.glob("*.mcap"))
    try:
        info = read_metadata(folder)
        listed = bag_files(folder, info) if info is not None else []
    except BagReadError:
        listed = []  # a damaged metadata.yaml: rebuilt from the files
    try:
        files = listed if listed and set(listed) == present else bag_files(folder, None)
        for file in files:
            check_mcap_start(file)
    except BagReadError as error:
        raise ReindexError(str(error)) from None
    return files


def _scan(path: Path, on_record) -> tuple[bool, int, str]:
    """Feed every whole record of ``path`` to ``on_record``; (footer seen, end offset of the
    last whole record, the error that stopped the read or "")."""
    stream = _CountingFile(path)
    last_good = 0
    try:
        for record in StreamReader(stream, skip_magic=False, validate_crcs=True).records:
            on_record(record)
            if isinstance(record, Footer):
                return True, stream.position + 8, ""
            last_good = stream.position
    except Exception as error:  # noqa: BLE001 - mcap raises many kinds on a cut file
        return False, last_good, describe_read_error(error)
    finally:
        stream.close()
    return False, last_good, "no footer"


def reindex(folder: str | Path) -> ReindexResult:
    """Rebuild ``folder``'s metadata.yaml, rewriting first each MCAP file without footer."""
    folder = Path(folder)
    paths = _bag_files(folder)
    schemas: dict[int, Schema] = {}
    topics: dict[str, dict] = {}  # topic -> {"type", "qos", "hash", "definition"}, every file
    counts: dict[str, int] = {}
    results: list[FileResult] = []
    channels_of: dict[Path, dict[int, Channel]] = {}
    for path in paths:
        schemas.clear()  # schema and channel ids are those of one file
        channels: dict[int, Channel] = channels_of.setdefault(path, {})
        file_counts = [0]
        times: list[int] = []

        def note(record, path=path, channels=channels, file_counts=file_counts, times=times):
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
                schema = schemas.get(record.schema_id)
                if schema is None:
                    raise ReindexError(f"{path}: channel {record.topic} names an unknown schema")
                try:
                    qos = yaml.safe_load(record.metadata.get("offered_qos_profiles", "")) or []
                except yaml.YAMLError:
                    qos = []
                topics.setdefault(
                    record.topic,
                    {
                        "type": schema.name,
                        "qos": qos,
                        "hash": record.metadata.get("topic_type_hash", ""),
                        "definition": schema.data.decode(errors="replace"),
                    },
                )
            elif isinstance(record, Message):
                topic = channels[record.channel_id].topic
                counts[topic] = counts.get(topic, 0) + 1
                file_counts[0] += 1
                if not times:
                    times.extend((record.log_time, record.log_time))
                else:
                    times[0] = min(times[0], record.log_time)
                    times[1] = max(times[1], record.log_time)

        complete, end, problem = _scan(path, note)
        results.append(
            FileResult(
                mcap_path=path,
                rewritten=not complete,
                message_count=file_counts[0],
                dropped_bytes=0 if complete else path.stat().st_size - end,
                problem=problem,
                time_range=(times[0], times[1]) if times else None,
            )
        )
    result = ReindexResult(tuple(results), {topic: counts.get(topic, 0) for topic in topics})
    for file in results:
        if file.rewritten:
            _rewrite(folder, file, topics, channels_of[file.mcap_path])
    if result.rewritten:
        what = (
            f"recovered from MCAP file(s) without summary ({result.problem}): "
            f"{result.message_count} messages in complete chunks kept, {result.dropped_bytes} "
            "byte(s) of partial chunks dropped; the writer was killed and the run may be cut"
        )
    else:
        what = "metadata rebuilt from a complete MCAP file" + ("s" if len(results) > 1 else "")
    first, last = result.first_log_time_ns, result.last_log_time_ns
    information = bag_information(
        topics,
        counts,
        (first, last) if first is not None else None,
        paths[0].name,
        custom_data={REINDEX_KEY: what},
        files=[(f.mcap_path.name, f.message_count, f.time_range) for f in results],
    )
    write_metadata_yaml(folder, information)
    return result


def _rewrite(folder: Path, file: FileResult, topics, channels: dict[int, Channel]) -> None:
    """Rewrite one file from its complete chunks (through a temporary folder, renamed over
    the file: an interrupted reindex leaves the old file)."""
    path = file.mcap_path
    temporary = folder / _TEMPORARY
    if temporary.exists():
        shutil.rmtree(temporary)  # left by an interrupted reindex
    writer = BagWriter(temporary, file_name=path.name)
    for topic, info in topics.items():
        writer.add_topic(topic, info["type"], info["definition"], info["hash"], info["qos"])
    metadata_records: list[Metadata] = []

    def copy(record) -> None:
        if isinstance(record, Message):
            topic = channels[record.channel_id].topic
            writer.write(topic, record.data, record.log_time, record.publish_time)
        elif isinstance(record, Metadata) and record.name != "rosbag2":
            metadata_records.append(record)

    _scan(path, copy)
    for record in metadata_records:
        writer.add_metadata(record.name, record.metadata)
    writer.close()
    writer.path.replace(path)
    shutil.rmtree(temporary)
