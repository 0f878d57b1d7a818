"""The data header (run_id, sender, step, t_ns) of every data message: reading it from CDR,
the foreign-message rule, who is expected to send a topic (tankcar_cosim.data_header,
topics.data_senders, run_cli.producers_of). No ROS needed."""

from __future__ import annotations

import random
from types import SimpleNamespace

import numpy as np
import pytest

from tankcar_cosim.data_header import (
    DataHeader,
    DataHeaderError,
    fixed_sample_size,
    foreign_reason,
    read_data_header,
    stamp,
)
from tankcar_cosim.messages import (
    RECORD_TYPES,
    CargoProperties,
    Signal,
    TankMotion,
    TrackInput,
    is_stepped_record,
)
from tankcar_cosim.record_cdr import fixed_size_after_header, record_encoder

STEPPED = sorted(name for name, cls in RECORD_TYPES.items() if is_stepped_record(cls))
# lengths 0..9 cover every remainder of the two strings modulo the 4- and 8-byte alignments
NAMES = ["", "a", "ab", "abc", "abcd", "abcde", "x" * 6, "y" * 7, "z" * 8, "run-ünï"]


def test_the_stepped_types():
    short = sorted(name.rsplit("/", 1)[1] for name in STEPPED)
    assert short == [
        "Signal",
        "SloshWrench",
        "TankMotion",
        "TrackInput",
        "VehicleState",
        "WheelRailContacts",
    ]


@pytest.mark.parametrize("type_name", STEPPED)
def test_header_read_from_cdr_and_the_rest_independent_of_its_length(type_name):
    """read_data_header gives the record's run_id, sender, step, t_ns for every string
    length; the bytes after the header are the same whatever the strings (the header ends
    8-aligned: the invariance run_payloads and cdr.columns rely on); a fixed-size type's
    sample has the size fixed_sample_size predicts."""
    cls = RECORD_TYPES[type_name]
    encoder = record_encoder(type_name)
    rests = set()
    for run_id in NAMES:
        for sender in NAMES[::3]:
            record = cls(run_id=run_id, sender=sender, step=123456789012, t_ns=-5)
            data = encoder.encode(record)
            header = read_data_header(data)
            assert header[:4] == (run_id, sender, 123456789012, -5)
            assert (header.end - 4) % 8 == 0
            rests.add(data[header.end :])
            size = fixed_sample_size(header.end, fixed_size_after_header(type_name))
            assert size is None or size == len(data)
    assert len(rests) == 1
    fixed = type_name.rsplit("/", 1)[1] in ("TankMotion", "TrackInput", "VehicleState")
    assert (fixed_size_after_header(type_name) is not None) == (
        fixed or type_name.endswith("WheelRailContacts")
    )


def test_latched_header_and_the_unstepped_types():
    data = record_encoder(CargoProperties.ROS_TYPE).encode(
        CargoProperties(run_id="r1", sender="cargo", model="pendulum")
    )
    header = read_data_header(data, stepped=False)
    assert header == DataHeader("r1", "cargo", -1, 0, header.end)
    assert fixed_size_after_header(CargoProperties.ROS_TYPE) is None


def test_any_bytes_give_a_header_or_data_header_error():
    """20 000 random samples (half behind a little-endian CDR header, some truncated
    valid ones): DataHeaderError or a header, never another exception."""
    generator = random.Random(14)
    valid = record_encoder(Signal.ROS_TYPE).encode(
        Signal(run_id="run", sender="mass", step=3, names=["x"], values=np.ones(1))
    )
    for n in range(20_000):
        if n % 4 == 0:
            data = valid[: generator.randrange(len(valid) + 1)]
        else:
            size = generator.randrange(0, 64)
            data = bytes(generator.getrandbits(8) for _ in range(size))
            if n % 2:
                data = b"\x00\x01\x00\x00" + data
        try:
            header = read_data_header(data)
        except DataHeaderError:
            continue
        assert header.end <= len(data)
    with pytest.raises(DataHeaderError, match="not a little-endian"):
        read_data_header(b"\x00\x00" + valid[2:])
    with pytest.raises(DataHeaderError, match="field sender"):
        broken = bytearray(valid)
        broken[12:16] = (10_000).to_bytes(4, "little")  # sender length beyond the sample
        read_data_header(bytes(broken))


def test_foreign_reason_names_run_and_sender():
    header = DataHeader("run-b", "vehicle", 4, 0, 40)
    assert "run 'run-b'" in foreign_reason(header, "run-a", "vehicle")
    assert foreign_reason(header, "run-b", "vehicle") == ""
    assert "producer 'cargo'" in foreign_reason(header, "run-b", "cargo")
    assert "not a participant" in foreign_reason(header, "run-b", {"track", "cargo"})
    assert foreign_reason(header, "run-b", {"vehicle", "cargo"}) == ""
    assert foreign_reason(header, "", None) == ""  # nothing known: not checked
    assert "run ''" in foreign_reason(DataHeader("", "vehicle", 0, 0, 0), "run-b", None)
    record = stamp(TankMotion(step=2), "run-b", "vehicle")
    assert (record.run_id, record.sender) == ("run-b", "vehicle")
    assert foreign_reason(record, "run-b", "vehicle") == ""  # a record serves as header


def test_data_senders_from_the_registry_roles_and_the_scenario():
    from tankcar_cosim.topics import (
        CARGO_PROPERTIES_TOPIC,
        SLOSH_WRENCH_TOPIC,
        TANK_MOTION_TOPIC,
        TRACK_INPUT_TOPIC,
        data_senders,
        default_producer,
    )

    def entry(name, section):
        return SimpleNamespace(name=name, config_section=section)

    standard = data_senders([entry("track", "track"), entry("vehicle", "vehicle")])
    assert standard[TRACK_INPUT_TOPIC] == "track" and standard[TANK_MOTION_TOPIC] == "vehicle"
    assert SLOSH_WRENCH_TOPIC not in standard  # nobody plays cargo
    renamed = data_senders([entry("liquid", "cargo"), entry("vehicle", "vehicle")])
    assert renamed[SLOSH_WRENCH_TOPIC] == renamed[CARGO_PROPERTIES_TOPIC] == "liquid"
    assert default_producer(TANK_MOTION_TOPIC) == "vehicle"
    assert default_producer("/tankcar/step") is None
    assert default_producer("/tankcar/example/mass_state") is None


def test_producers_of_the_oscillator_come_from_its_classes():
    from tankcar_cosim import run_cli
    from tankcar_cosim.examples.oscillator import MASS_STATE, SPRING_FORCE
    from tankcar_cosim.resources import package_file
    from tankcar_cosim.scenario import load_scenario

    scenario = load_scenario(package_file("tankcar_cosim", "examples/oscillator.yaml"))
    assert run_cli.producers_of(scenario) == {MASS_STATE: "mass", SPRING_FORCE: "spring"}


def test_expected_senders_of_a_nodes_inputs():
    """LockstepNode: data_senders entry, else the run's names, else (a node started by
    hand) the registry role, else anyone."""
    from tankcar_cosim.examples.oscillator import MASS_STATE, SpringDamper
    from tankcar_cosim.participant import ConfigurationError
    from tankcar_cosim.ros.lockstep_node import LockstepNode

    senders = LockstepNode._senders_of_inputs
    assert senders(SpringDamper, [f"{MASS_STATE}=mass"], []) == {MASS_STATE: "mass"}
    assert senders(SpringDamper, [], ["mass", "spring"]) == {MASS_STATE: {"mass", "spring"}}
    assert senders(SpringDamper, [], []) == {MASS_STATE: None}
    with pytest.raises(ConfigurationError, match="data_senders.*TOPIC=PARTICIPANT"):
        senders(SpringDamper, ["mass"], [])
    motion = "/tankcar/tank_motion"
    cargo = SimpleNamespace(inputs=[SimpleNamespace(topic=motion)])
    assert senders(cargo, [], []) == {motion: "vehicle"}  # by hand: the registry's role
    assert senders(cargo, [], ["replay", "cargo"]) == {motion: {"replay", "cargo"}}
    assert senders(cargo, [f"{motion}=car"], ["car", "cargo"]) == {motion: "car"}


def test_a_bag_without_the_header_fields_reads_them_empty():
    """Bags recorded before the data header: their records read with run_id = sender = ""."""
    from tankcar_cosim.bag.reader import to_record

    old = SimpleNamespace(step=3, t_ns=6, names=["x"], values=[1.5])
    record = to_record(Signal.ROS_TYPE, old)
    assert (record.run_id, record.sender, record.step, list(record.values)) == ("", "", 3, [1.5])
    fields = {k: v for k, v in vars(TrackInput()).items() if k not in ("run_id", "sender")}
    track = to_record(TrackInput.ROS_TYPE, SimpleNamespace(**fields))
    assert track.run_id == ""
