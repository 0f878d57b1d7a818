"""Bags that survive their writer: live metadata.yaml, ``tankcar bag reindex``, refusal of
what is not a bag (no ROS; the SIGKILLed recorder of a real run is in test_cosim_ros.py)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
import yaml
from rosbags.highlevel import AnyReader

from tankcar_cosim import bag_cli
from tankcar_cosim.bag import writer as bag_writer
from tankcar_cosim.bag.reader import BagReader, BagReadError
from tankcar_cosim.bag.reindex import REINDEX_KEY, ReindexError, reindex
from tankcar_cosim.bag.writer import BAG_STATE_KEY, BagWriter
from tankcar_cosim.examples.oscillator import MASS_STATE, Mass, SpringDamper
from tankcar_cosim.inprocess import InProcessRunner
from tankcar_cosim.inprocess_bag import BagSink
from tankcar_cosim.messages import RunInfo
from tankcar_cosim.participant import create_participant
from tankcar_cosim.pytest_plugin import needs_workspace

pytestmark = needs_workspace

DT_NS = 2_000_000
STEPS = 300


def write_bag(folder: Path, chunk_size: int = 4096) -> Path:
    participants = [create_participant(SpringDamper, "spring"), create_participant(Mass, "mass")]
    info = RunInfo(run_id="test", scenario_name="oscillator", macro_step_ns=DT_NS, seed=3)
    with BagWriter(folder, chunk_size=chunk_size) as writer:
        InProcessRunner(
            participants, DT_NS, STEPS * DT_NS, sink=BagSink(writer), run_info=info
        ).run()
    return folder


def metadata(folder: Path) -> dict:
    return yaml.safe_load((folder / "metadata.yaml").read_text())["rosbag2_bagfile_information"]


def rosbags_messages(folder: Path) -> list[tuple[str, int, bytes]]:
    """(topic, log time, payload) of every message, read by rosbags (independent reader)."""
    with AnyReader([folder]) as reader:
        return [(c.topic, t, bytes(data)) for c, t, data in reader.messages()]


def ours(folder: Path) -> list[tuple[str, int, bytes]]:
    return [(m.topic, m.log_time_ns, m.data) for m in BagReader(folder).raw_messages()]


@pytest.fixture(scope="module")
def full_bag(tmp_path_factory) -> Path:
    return write_bag(tmp_path_factory.mktemp("reindex") / "full")


def test_metadata_exists_from_the_start_and_follows_the_chunks(tmp_path, monkeypatch):
    """metadata.yaml is there before the first message and, after each chunk, counts what
    the file holds in complete chunks (rate limit off here)."""
    monkeypatch.setattr(bag_writer, "METADATA_PERIOD_S", 0.0)
    writer = BagWriter(tmp_path / "live", chunk_size=1000)  # not a whole number of steps per chunk
    info = metadata(tmp_path / "live")
    assert info["message_count"] == 0 and info["relative_file_paths"] == ["live_0.mcap"]
    assert info["custom_data"] == {BAG_STATE_KEY: "recording"}
    participants = [create_participant(SpringDamper, "spring"), create_participant(Mass, "mass")]
    InProcessRunner(participants, DT_NS, 100 * DT_NS, sink=BagSink(writer)).run()
    live = metadata(tmp_path / "live")
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in live["topics_with_message_count"]
    }
    on_disk = writer._writer.written_message_counts()
    assert counts == {topic: on_disk.get(writer.channel_id(topic), 0) for topic in counts}
    assert 0 < live["message_count"] < sum(writer.message_counts.values())
    writer.close()
    final = metadata(tmp_path / "live")
    assert final["custom_data"] is None
    assert final["message_count"] == sum(BagReader(tmp_path / "live").message_counts().values())


def test_metadata_rewrites_are_rate_limited(tmp_path, monkeypatch):
    """While recording, metadata.yaml is rewritten at most every METADATA_PERIOD_S: with a
    period longer than the run, only at creation and at close, however many chunks."""
    writes = []
    original = bag_writer.write_metadata_yaml
    monkeypatch.setattr(
        bag_writer, "write_metadata_yaml", lambda *a: (writes.append(1), original(*a))
    )
    monkeypatch.setattr(bag_writer, "METADATA_PERIOD_S", 1.0e9)
    chunks = []
    folder = tmp_path / "limited"
    writer = BagWriter(folder, chunk_size=256)
    inner = writer._writer.on_chunk_written
    writer._writer.on_chunk_written = lambda: (chunks.append(1), inner())
    participants = [create_participant(SpringDamper, "spring"), create_participant(Mass, "mass")]
    InProcessRunner(participants, DT_NS, STEPS * DT_NS, sink=BagSink(writer)).run()
    writer.close()
    assert len(chunks) > 50
    assert len(writes) == 2  # at creation and at close


def test_reindex_of_a_cut_file_gives_a_bag_rosbags_reads(full_bag, tmp_path):
    """A file cut in the middle of a chunk, metadata removed: reindex rewrites the complete
    chunks; rosbags (which refuses a file without footer) and our reader then read the same
    prefix of the original messages, and metadata.yaml says what happened."""
    cut = tmp_path / "cut"
    cut.mkdir()
    data = (full_bag / "full_0.mcap").read_bytes()
    (cut / "cut_0.mcap").write_bytes(data[: len(data) // 2])
    with pytest.raises(Exception, match="metadata"):  # rosbags needs metadata.yaml
        rosbags_messages(cut)
    prefix = ours(cut)
    assert BagReader(cut).truncated and 0 < len(prefix) < len(ours(full_bag))
    result = reindex(cut)
    assert result.rewritten and result.message_count == len(prefix)
    assert result.dropped_bytes > 0
    reader = BagReader(cut)
    assert not reader.truncated
    assert ours(cut) == prefix
    assert sorted(rosbags_messages(cut)) == sorted(prefix)  # rosbags: log-time order
    info = metadata(cut)
    assert "recovered" in info["custom_data"][REINDEX_KEY]
    assert info["message_count"] == len(prefix)
    assert info["relative_file_paths"] == ["cut_0.mcap"]
    assert not (cut / ".reindex").exists()
    # sequence numbers as written: 0, 1, 2, ... in file order
    from mcap.reader import make_reader

    with open(cut / "cut_0.mcap", "rb") as stream:
        sequences = [
            m.sequence for _, _, m in make_reader(stream).iter_messages(log_time_order=False)
        ]
    assert sequences == list(range(len(prefix)))


def test_reindex_of_a_complete_bag_only_rebuilds_metadata(full_bag, tmp_path):
    copy = tmp_path / "full"
    copy.mkdir()
    original = (full_bag / "full_0.mcap").read_bytes()
    (copy / "full_0.mcap").write_bytes(original)
    result = reindex(copy)
    assert not result.rewritten and result.dropped_bytes == 0
    assert (copy / "full_0.mcap").read_bytes() == original
    rebuilt, recorded = metadata(copy), metadata(full_bag)
    assert rebuilt.pop("custom_data") == {REINDEX_KEY: "metadata rebuilt from a complete MCAP file"}
    recorded.pop("custom_data")
    assert rebuilt == recorded


def test_writer_killed_by_sigkill_leaves_valid_metadata_and_reindex_repairs(tmp_path, capsys):
    """A process writing a bag is SIGKILLed mid-run: metadata.yaml is valid rosbag2 metadata
    of a prefix, the file reads up to its last chunk, reindex makes it complete."""
    folder = tmp_path / "killed"
    script = textwrap.dedent(
        f"""
        import os, signal
        from tankcar_cosim.bag.writer import BagWriter
        from tankcar_cosim.examples.oscillator import Mass, SpringDamper
        from tankcar_cosim.inprocess import InProcessRunner
        from tankcar_cosim.inprocess_bag import BagSink
        from tankcar_cosim.participant import create_participant

        class KillingSink(BagSink):
            def write(self, topic, record, *args, **kwargs):
                super().write(topic, record, *args, **kwargs)
                if getattr(record, "step", 0) == 250:
                    os.kill(os.getpid(), signal.SIGKILL)

        writer = BagWriter({str(folder)!r}, chunk_size=2048)
        parts = [create_participant(SpringDamper, "spring"), create_participant(Mass, "mass")]
        InProcessRunner(parts, {DT_NS}, {STEPS * DT_NS}, sink=KillingSink(writer)).run()
        """
    )
    process = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert process.returncode == -signal.SIGKILL, process.stderr
    info = metadata(folder)
    assert info["custom_data"] == {BAG_STATE_KEY: "recording"}
    prefix = ours(folder)
    assert BagReader(folder).truncated
    assert info["message_count"] <= len(prefix)
    with pytest.raises(Exception, match="(?i)magic"):  # rosbags needs the footer too
        rosbags_messages(folder)
    steps = [r.step for r in BagReader(folder).records(MASS_STATE)]
    assert 50 < len(steps) <= 251 and steps == list(range(len(steps)))
    assert bag_cli.main(["info", str(folder)]) == 0
    assert "written while recording" in capsys.readouterr().out
    reindex(folder)
    assert sorted(rosbags_messages(folder)) == sorted(prefix)
    assert metadata(folder)["message_count"] == len(prefix)


def test_random_bytes_and_missing_files_are_refused_naming_the_file(tmp_path, capsys):
    noise = tmp_path / "noise.mcap"
    noise.write_bytes(os.urandom(4096))
    with pytest.raises(BagReadError, match=r"noise\.mcap: not an MCAP file"):
        BagReader(noise)
    assert bag_cli.main(["info", str(noise)]) == bag_cli.EXIT_BAD_INPUT
    assert "noise.mcap: not an MCAP file" in capsys.readouterr().err
    folder = tmp_path / "noise_bag"
    folder.mkdir()
    (folder / "noise_bag_0.mcap").write_bytes(os.urandom(4096))
    assert bag_cli.main(["info", str(folder)]) == bag_cli.EXIT_BAD_INPUT
    assert bag_cli.main(["reindex", str(folder)]) == bag_cli.EXIT_BAD_INPUT
    assert "noise_bag_0.mcap: not an MCAP file" in capsys.readouterr().err
    missing = tmp_path / "missing"
    missing.mkdir()
    (missing / "metadata.yaml").write_text(
        "rosbag2_bagfile_information:\n  relative_file_paths: [gone_0.mcap]\n"
    )
    assert bag_cli.main(["info", str(missing)]) == bag_cli.EXIT_BAD_INPUT
    err = capsys.readouterr().err
    assert "gone_0.mcap" in err and "Traceback" not in err
    (missing / "metadata.yaml").write_text("[not, rosbag2")
    with pytest.raises(BagReadError, match=r"metadata\.yaml: not readable as YAML"):
        BagReader(missing)
    with pytest.raises(ReindexError, match=r"holds no \.mcap file"):
        reindex(missing)
    with pytest.raises(ReindexError, match=r"not a bag folder"):
        reindex(noise)


def test_bag_info_says_truncated_and_names_reindex(full_bag, tmp_path, capsys):
    cut = tmp_path / "cut"
    cut.mkdir()
    data = (full_bag / "full_0.mcap").read_bytes()
    (cut / "cut_0.mcap").write_bytes(data[: len(data) // 3])
    assert bag_cli.main(["info", str(cut)]) == 0
    out = capsys.readouterr().out
    assert "TRUNCATED" in out and f"tankcar bag reindex {cut}" in out
    assert "the file ends inside a record" in out
    assert bag_cli.main(["reindex", str(cut)]) == 0
    assert "rewritten" in capsys.readouterr().out
    assert bag_cli.main(["info", str(cut)]) == 0
    out = capsys.readouterr().out
    assert "TRUNCATED" not in out and "rebuilt by tankcar bag reindex: recovered" in out


def test_reindex_of_a_split_bag_rewrites_the_cut_file_and_lists_every_file(full_bag, tmp_path):
    """A bag of two files (as rosbag2 splits them: NAME_0.mcap, NAME_1.mcap), the second cut
    in a chunk, no metadata.yaml: both are found as the reader finds them, the cut one is
    rewritten, the complete one left as it is, and metadata.yaml lists both with their
    counts; rosbags and our reader read the messages of both."""
    split = tmp_path / "split"
    split.mkdir()
    data = (full_bag / "full_0.mcap").read_bytes()
    (split / "split_0.mcap").write_bytes(data)
    (split / "split_1.mcap").write_bytes(data[: len(data) // 2])
    whole = ours(full_bag)
    first_only = tmp_path / "first"
    first_only.mkdir()
    (first_only / "first_0.mcap").write_bytes(data[: len(data) // 2])
    prefix = ours(first_only)
    result = reindex(split)
    assert [f.mcap_path.name for f in result.files] == ["split_0.mcap", "split_1.mcap"]
    assert [f.rewritten for f in result.files] == [False, True]
    assert [f.message_count for f in result.files] == [len(whole), len(prefix)]
    assert (split / "split_0.mcap").read_bytes() == data
    info = metadata(split)
    assert info["relative_file_paths"] == ["split_0.mcap", "split_1.mcap"]
    assert [f["message_count"] for f in info["files"]] == [len(whole), len(prefix)]
    assert info["message_count"] == len(whole) + len(prefix)
    assert "split_1.mcap" in info["custom_data"][REINDEX_KEY]
    assert ours(split) == whole + prefix
    assert sorted(rosbags_messages(split)) == sorted(whole + prefix)
    assert not BagReader(split).truncated
