"""Bags of the in-process runner: rosbag2 layout, readers, metadata, truncation, log times."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from tankcar_cosim.bag import schema
from tankcar_cosim.bag.reader import BagReader
from tankcar_cosim.bag.writer import BagWriteError, BagWriter
from tankcar_cosim.examples.oscillator import MASS_STATE, SPRING_FORCE, Mass, SpringDamper
from tankcar_cosim.inprocess import InProcessRunner
from tankcar_cosim.inprocess_bag import BagSink
from tankcar_cosim.messages import RunInfo
from tankcar_cosim.participant import create_participant
from tankcar_cosim.pytest_plugin import needs_workspace  # noqa: E402

pytestmark = needs_workspace

DT_NS = 2_000_000
STEPS = 150


def write_bag(folder: Path, chunk_size: int = 64 * 1024) -> Path:
    participants = [create_participant(SpringDamper, "spring"), create_participant(Mass, "mass")]
    info = RunInfo(run_id="test", scenario_name="oscillator", macro_step_ns=DT_NS, seed=3)
    with BagWriter(folder, chunk_size=chunk_size) as writer:
        InProcessRunner(
            participants, DT_NS, STEPS * DT_NS, sink=BagSink(writer), run_info=info
        ).run()
    return folder


@pytest.fixture(scope="module")
def bag(tmp_path_factory) -> Path:
    return write_bag(tmp_path_factory.mktemp("bags") / "oscillator")


def test_folder_layout_and_mcap_records(bag):
    """rosbag2 layout: NAME/NAME_0.mcap + metadata.yaml; profile ros2; schemas ros2msg named
    pkg/msg/Type with the full definition; channels cdr with QoS and type hash metadata;
    the rosbag2 metadata record (issue 3, "Recorder")."""
    assert sorted(p.name for p in bag.iterdir()) == ["metadata.yaml", "oscillator_0.mcap"]
    with open(bag / "oscillator_0.mcap", "rb") as stream:
        reader = make_reader(stream)
        header = reader.get_header()
        summary = reader.get_summary()
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
    assert header.profile == "ros2"
    for mcap_schema in summary.schemas.values():
        assert mcap_schema.encoding == "ros2msg"
        assert mcap_schema.data.decode() == schema.message_definition(mcap_schema.name)
    for channel in summary.channels.values():
        type_name = summary.schemas[channel.schema_id].name
        assert channel.message_encoding == "cdr"
        assert channel.metadata["topic_type_hash"] == schema.type_hash(type_name)
        profiles = yaml.safe_load(channel.metadata["offered_qos_profiles"])
        assert profiles[0]["reliability"] == "reliable"
    serialized = yaml.safe_load(metadata["rosbag2"]["serialized_metadata"])
    assert serialized["version"] == 9 and serialized["storage_identifier"] == "mcap"


def test_metadata_yaml_agrees_with_the_file(bag):
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    reader = BagReader(bag)
    counts = reader.message_counts()
    listed = {t["topic_metadata"]["name"]: t for t in info["topics_with_message_count"]}
    assert set(listed) == set(counts)
    for topic, entry in listed.items():
        assert entry["message_count"] == counts[topic]
        assert entry["topic_metadata"]["type"] == reader.topics()[topic]
        assert entry["topic_metadata"]["type_description_hash"] == schema.type_hash(
            entry["topic_metadata"]["type"]
        )
    assert info["message_count"] == sum(counts.values())
    assert info["duration"]["nanoseconds"] == STEPS * DT_NS == reader.duration_ns
    assert info["relative_file_paths"] == ["oscillator_0.mcap"]
    assert info["files"][0]["message_count"] == sum(counts.values())


def test_counts_equal_the_number_of_steps(bag):
    counts = BagReader(bag).message_counts()
    assert counts[MASS_STATE] == counts[SPRING_FORCE] == STEPS + 1  # INITIALIZE + N steps
    assert counts["/clock"] == STEPS
    assert counts["/tankcar/step"] == STEPS + 2  # INITIALIZE, N steps, END
    assert counts["/tankcar/run_info"] == 1


def test_rosbags_reads_every_message_with_the_bag_typestore(bag):
    """rosbags builds its typestore from the definitions stored in the bag."""
    from rosbags.highlevel import AnyReader

    with AnyReader([bag]) as reader:
        decoded = 0
        for connection, timestamp, raw in reader.messages():
            message = reader.deserialize(raw, connection.msgtype)
            if connection.topic == MASS_STATE:
                assert timestamp == message.t_ns
            decoded += 1
        assert decoded == sum(c.msgcount for c in reader.connections)
        assert {c.topic: c.msgcount for c in reader.connections} == BagReader(bag).message_counts()


def test_mcap_ros2_decodes_every_message_and_log_time_is_simulated_time(bag):
    factory = DecoderFactory()
    with open(next(bag.glob("*.mcap")), "rb") as stream:
        reader = make_reader(stream, decoder_factories=[factory])
        count = 0
        for _schema, channel, message, decoded in reader.iter_decoded_messages():
            count += 1
            if channel.topic == "/clock":
                t_ns = decoded.clock.sec * 1_000_000_000 + decoded.clock.nanosec
                assert message.log_time == t_ns
            elif channel.topic == "/tankcar/step_done":
                assert message.log_time == decoded.step * DT_NS
            elif hasattr(decoded, "t_ns"):
                assert message.log_time == decoded.t_ns
    assert count == sum(BagReader(bag).message_counts().values())


def test_records_round_trip_through_the_bag(bag):
    """BagReader.records gives the records the participants produced, bit for bit."""
    mass = create_participant(Mass, "mass")
    spring = create_participant(SpringDamper, "spring")
    result = InProcessRunner([spring, mass], DT_NS, STEPS * DT_NS, keep_history=True).run()
    recorded = BagReader(bag).records(MASS_STATE)
    assert len(recorded) == len(result.history[MASS_STATE])
    for a, b in zip(recorded, result.history[MASS_STATE], strict=True):
        assert a.step == b.step and a.names == b.names
        assert np.array_equal(a.values.view(np.uint64), b.values.view(np.uint64))
    info = BagReader(bag).run_info()
    assert info.run_id == "test" and info.seed == 3


def test_truncated_bag_is_readable_up_to_its_last_complete_chunk(tmp_path):
    """A writer killed mid-run (simulated by cutting the file) leaves whole chunks readable."""
    folder = write_bag(tmp_path / "full", chunk_size=4096)
    full = list(BagReader(folder).raw_messages())
    cut = tmp_path / "cut"
    cut.mkdir()
    data = (folder / "full_0.mcap").read_bytes()
    (cut / "cut_0.mcap").write_bytes(data[: len(data) // 2])
    reader = BagReader(cut)
    partial = list(reader.raw_messages())
    assert reader.truncated
    assert 0 < len(partial) < len(full)
    assert [m.data for m in partial] == [m.data for m in full[: len(partial)]]


def test_writer_refuses_an_existing_bag_and_unknown_topics(bag, tmp_path):
    with pytest.raises(BagWriteError, match=r"already holds a bag"):
        BagWriter(bag)
    writer = BagWriter(tmp_path / "new")
    with pytest.raises(BagWriteError, match=r"topic /nope was not added"):
        writer.write("/nope", b"\x00\x01\x00\x00", 0)
    writer.close()
    shutil.rmtree(tmp_path / "new")


def _write_both(messages, chunk_size: int, compression: str, late_channel_at: int):
    """The same records through mcap.writer.Writer (the reference) and ChunkedMcapWriter."""
    import io

    from mcap.writer import CompressionType, Writer

    from tankcar_cosim.bag.mcap_writer import ChunkedMcapWriter

    kind = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "": CompressionType.NONE}
    streams = [io.BytesIO(), io.BytesIO()]
    writers = [
        Writer(streams[0], chunk_size=chunk_size, compression=kind[compression]),
        ChunkedMcapWriter(streams[1], chunk_size=chunk_size, compression=compression),
    ]
    for writer in writers:
        writer.start(profile="ros2", library="tankcar_cosim")
        first = writer.register_schema(name="pkg/msg/A", encoding="ros2msg", data=b"int64 a")
        for topic in ("/a", "/b"):
            writer.register_channel(
                topic=topic, message_encoding="cdr", schema_id=first, metadata={"k": topic}
            )
        for number, (channel, log_time, data) in enumerate(messages):
            if number == late_channel_at:  # a topic the recorder discovers mid-run
                late = writer.register_schema(name="pkg/msg/B", encoding="ros2msg", data=b"x")
                writer.register_channel(topic="/late", message_encoding="cdr", schema_id=late)
            writer.add_message(
                channel_id=channel,
                log_time=log_time,
                data=data,
                publish_time=log_time + 1,
                sequence=number,
            )
        writer.add_metadata("rosbag2", {"serialized_metadata": "x: 1", "ROS_DISTRO": "jazzy"})
        writer.finish()
    return streams[0].getvalue(), streams[1].getvalue()


@pytest.mark.parametrize("compression", ["zstd", "lz4", ""])
@pytest.mark.parametrize("chunk_size", [1, 700, 64 * 1024])
def test_chunked_writer_writes_the_bytes_of_the_mcap_library(compression, chunk_size):
    """bag.mcap_writer.ChunkedMcapWriter against mcap.writer.Writer (the reference
    implementation of the MCAP spec): identical files, byte for byte, for chunks of one
    message, of a few, and one chunk; payloads of varying length, log times out of order,
    three channels, a schema and channel registered after messages, the metadata record."""
    if compression == "lz4":
        pytest.importorskip("lz4")
    rng = np.random.default_rng(7)
    messages = []
    for number in range(400):
        channel = [1, 2, 3][number % 3] if number >= 150 else [1, 2][number % 2]
        log_time = int(number * 1000 + rng.integers(-3000, 3000)) + 10_000
        messages.append((channel, log_time, rng.bytes(int(rng.integers(0, 90)))))
    reference, ours = _write_both(messages, chunk_size, compression, late_channel_at=150)
    assert ours == reference


def test_chunked_writer_without_messages_equals_the_mcap_library():
    """No message at all (a run aborted before INITIALIZE): still the reference bytes."""
    reference, ours = _write_both([], 64 * 1024, "zstd", late_channel_at=0)
    assert ours == reference


def test_bag_writer_counts_times_and_bad_compression(tmp_path):
    """BagWriter's counts and time range (metadata.yaml) from the chunked writer, before and
    after chunks close; an unknown compression is refused naming the parameter."""
    with BagWriter(tmp_path / "b", chunk_size=100) as writer:
        writer.add_topic("/x", "tankcar_msgs/msg/Signal", "float64 value", "RIHS01_0")
        writer.add_topic("/y", "tankcar_msgs/msg/Signal", "float64 value", "RIHS01_0")
        for k in range(10):
            writer.write("/x", b"\x00\x01\x00\x00" + bytes(8), 5_000 + k)
        writer.write_channel(writer.channel_id("/y"), b"\x00\x01\x00\x00", 4_000)
        assert writer.message_counts == {"/x": 10, "/y": 1}
        info = writer.bag_information()
        assert info["starting_time"]["nanoseconds_since_epoch"] == 4_000
        assert info["duration"]["nanoseconds"] == 5_009 - 4_000
    reader = BagReader(tmp_path / "b")
    assert reader.message_counts() == {"/x": 10, "/y": 1}
    assert [m.log_time_ns for m in reader.raw_messages(["/x"])] == list(range(5_000, 5_010))
    with pytest.raises(BagWriteError, match="compression"):
        BagWriter(tmp_path / "c", compression="gzip")
    with pytest.raises(BagWriteError, match="/z"):
        BagWriter(tmp_path / "d").channel_id("/z")
