"""Measures from synthetic bags with known answers (issue 9 tests), end to end:
MCAP written with the contract's schemas -> load_run -> measures -> criteria -> summary JSON."""

import json
import math

import numpy as np
import pytest
from mcap_ros2.writer import Writer

from tankcar_analysis.criteria import CriteriaSet, load_criteria_set
from tankcar_analysis.errors import BagError, RunDataError
from tankcar_analysis.filtering import SignalFilter
from tankcar_analysis.metrics import analyse_bag
from tankcar_analysis.run_data import WHEEL_NAMES, load_run
from tankcar_analysis.synthetic import uniform_run, write_run_bag

STEP_S = 0.002


def _criteria(criteria: list[dict], parameters: dict | None = None) -> CriteriaSet:
    return CriteriaSet.from_dict(
        {"name": "test", "source": "test", "parameters": parameters or {}, "criteria": criteria}
    )


def _result(summary: dict, criterion_id: str) -> dict:
    return next(r for r in summary["criteria"] if r["id"] == criterion_id)


@pytest.mark.parametrize("layout", ["folder", "file"])
def test_constant_y_and_q(tmp_path, layout):
    """Constant Y = 30 kN, Q = 90 kN on every wheel, Q0 = 98.6 kN: Y/Q = 1/3 exactly at every
    wheel, unloading (90 - 98.6)/98.6; both bag layouts (rosbag2 folder, single .mcap)."""
    run = uniform_run(200)
    run.lateral_force[:] = 30e3
    run.vertical_force[:] = 90e3
    bag = write_run_bag(tmp_path / "constant", run, layout=layout)
    loaded = load_run(bag)
    np.testing.assert_array_equal(loaded.lateral_force, run.lateral_force)
    np.testing.assert_array_equal(loaded.t_ns, run.t_ns)
    summary = analyse_bag(bag, "study").summary
    for name in WHEEL_NAMES:
        assert summary["wheels"][name]["max_abs_y_over_q"] == pytest.approx(1 / 3, rel=1e-12)
        assert summary["wheels"][name]["min_unloading_ratio"] == pytest.approx(
            (90e3 - 98.6e3) / 98.6e3, rel=1e-12
        )
    assert set(summary["wheelsets"]) == {"ws1", "ws2", "ws3", "ws4"}
    assert all("max_weinstock_ratio" in w for w in summary["wheelsets"].values())
    # axle force 60 kN on each wheelset
    assert summary["wheelsets"]["ws2"]["max_abs_lateral_force_N"] == pytest.approx(60e3)
    json.dumps(summary, allow_nan=False)  # standard JSON, no NaN


def _pulse_bag(tmp_path, samples: int, value=1.2, speed=17.0, name="pulse"):
    """|Y/Q| = value on w2r for ``samples`` steps starting at step 200, 0.1 elsewhere."""
    run = uniform_run(400, speed=speed)
    q = run.static_vertical_force[:, 3]
    run.lateral_force[:, 3] = 0.1 * q
    run.lateral_force[200 : 200 + samples, 3] = value * q[200 : 200 + samples]
    return write_run_bag(tmp_path / f"{name}_{samples}", run, with_slosh=False)


DURATION_50MS = [
    {
        "id": "l_over_v_50ms",
        "measure": "wheel_abs_y_over_q",
        "bound": "max",
        "limit": 1.0,
        "window": {"type": "duration", "time_s": 0.05},
    }
]


def test_y_over_q_pulse_shorter_than_duration_window_passes(tmp_path):
    """A 48 ms pulse (24 steps) of Y/Q 1.2 does not trip a 50 ms / 1.0 criterion, though its
    peak exceeds the limit; the result says how long the exceedance lasted."""
    summary = analyse_bag(_pulse_bag(tmp_path, 24), _criteria(DURATION_50MS)).summary
    result = _result(summary, "l_over_v_50ms")
    assert result["status"] == "pass"
    assert result["value"] == pytest.approx(1.2)
    assert result["channel"] == "w2r"
    assert result["window"]["longest_exceedance_s"] == pytest.approx(0.048)
    assert summary["wheels"]["w2r"]["max_abs_y_over_q"] == pytest.approx(1.2)


def test_y_over_q_pulse_longer_than_duration_window_fails(tmp_path):
    """A 50 ms pulse (25 steps) trips it, decided by that episode: start 0.4 s, 50 ms long."""
    summary = analyse_bag(_pulse_bag(tmp_path, 25), _criteria(DURATION_50MS)).summary
    result = _result(summary, "l_over_v_50ms")
    assert result["status"] == "fail" and result["passed"] is False
    assert result["value"] == pytest.approx(1.2)
    assert result["window"]["start_time_s"] == pytest.approx(200 * STEP_S)
    assert result["window"]["qualifying_exceedance_s"] == pytest.approx(0.05)
    assert summary["verdict"] == "fail"


def test_bag_holding_every_fifth_step_uses_the_sample_spacing(tmp_path):
    """A bag that keeps every 5th step of a 2 ms run: samples 10 ms apart. A duration window
    counts 10 ms per sample (5 samples = 50 ms fail, 4 pass), and the summary notes it."""
    for samples, expected in ((4, "pass"), (5, "fail")):
        run = uniform_run(100, step_ns=10_000_000)
        run.macro_step_ns = 2_000_000
        q = run.static_vertical_force[:, 0]
        run.lateral_force[40 : 40 + samples, 0] = 1.2 * q[40 : 40 + samples]
        bag = write_run_bag(tmp_path / f"decimated_{samples}", run, with_slosh=False)
        summary = analyse_bag(bag, _criteria(DURATION_50MS)).summary
        assert _result(summary, "l_over_v_50ms")["status"] == expected
        assert summary["run"]["sample_step_ns"] == 10_000_000
        assert any("does not hold every step" in note for note in summary["notes"])


@pytest.mark.parametrize("speed", [8.0, 25.0])
def test_y_over_q_pulse_against_2m_sliding_mean(tmp_path, speed):
    """EN 14363 style 2 m mean, limit 0.8. A pulse of Y/Q 1.5 over 0.5 m on a 0.1 base gives a
    2 m mean of 0.1 + 1.4 * 0.5/2 = 0.45 (pass); over 2.5 m it gives 1.5 (fail), at any speed.
    Tolerance: one sample spacing (the pulse edges)."""
    en = load_criteria_set("en14363_style")
    spacing = speed * STEP_S
    short = round(0.5 / spacing)
    long = round(2.5 / spacing)
    raw = SignalFilter.none()  # the window on the signal as given; filtered: the test below
    short_summary = analyse_bag(_pulse_bag(tmp_path, short, 1.5, speed, "s"), en, None, False, raw)
    short_summary = short_summary.summary
    long_summary = analyse_bag(_pulse_bag(tmp_path, long, 1.5, speed, "l"), en, None, False, raw)
    long_summary = long_summary.summary
    short_result = _result(short_summary, "wheel_y_over_q_2m")
    long_result = _result(long_summary, "wheel_y_over_q_2m")
    assert short_result["status"] == "pass"
    assert short_result["value"] == pytest.approx(0.45, abs=1.4 * spacing / 2.0 + 1e-9)
    assert long_result["status"] == "fail"
    assert long_result["value"] == pytest.approx(1.5, rel=1e-9)
    window = long_result["window"]
    assert window["end_distance_m"] - window["start_distance_m"] == pytest.approx(2.0)


def test_unloading_to_lift_off(tmp_path):
    """Q of w3l ramps from Q0 to 0 in steps of 2 % (lift-off), stays off, and comes back.

    Known answers: min unloading ratio -1 [4.18]; Y/Q never inf/NaN in the JSON, its maximum
    is the one just before the lift (Y = 5 kN, Q = 2 % Q0); lift-off reported with its
    duration (42 steps at Q = 0); Y/Q criteria fail, decided by the lift-off."""
    run = uniform_run(400)
    q0 = run.static_vertical_force[0, 4]
    ramp = np.linspace(1.0, 0.0, 51)
    run.vertical_force[100:151, 4] = q0 * ramp
    run.vertical_force[151:191, 4] = 0.0
    run.vertical_force[191:242, 4] = q0 * ramp[::-1]
    run.lateral_force[:, 4] = 5e3
    bag = write_run_bag(tmp_path / "lift", run)
    summary = analyse_bag(bag, "study", signal_filter=SignalFilter.none()).summary
    wheel = summary["wheels"]["w3l"]
    assert wheel["min_unloading_ratio"] == pytest.approx(-1.0)
    lifted_samples = 40 + 2  # the two ramp ends at Q = 0 belong to the lift too
    assert wheel["lift_off"]["samples"] == lifted_samples
    assert wheel["lift_off"]["duration_s"] == pytest.approx(lifted_samples * STEP_S)
    assert wheel["lift_off"]["first_time_s"] == pytest.approx(150 * STEP_S)
    assert wheel["max_abs_y_over_q"] == pytest.approx(5e3 / (0.02 * q0), rel=1e-9)
    nadal = _result(summary, "wheel_y_over_q_nadal")
    assert nadal["status"] == "fail" and nadal["decided_by"] == "lift_off"
    assert nadal["value"] is None and nadal["channel"] == "w3l"
    assert _result(summary, "wheel_lift_off")["status"] == "fail"
    unloading = _result(summary, "wheel_unloading_ratio")
    assert unloading["status"] == "fail" and unloading["value"] == pytest.approx(-1.0)
    text = json.dumps(summary, allow_nan=False)
    assert "Infinity" not in text and "NaN" not in text


def test_aar_minimum_wheel_load_duration_edges(tmp_path):
    """AAR style minimum vertical load 10 % for 50 ms or 3 ft: at 10 m/s 3 ft takes 91 ms, so
    50 ms decides (any): a dip to 5 % for 24 steps passes, for 25 steps fails."""
    aar = load_criteria_set("aar_chapter_xi_style")
    for steps, expected in ((24, "pass"), (25, "fail")):
        run = uniform_run(300, speed=10.0)
        run.vertical_force[150 : 150 + steps, 6] *= 0.05
        bag = write_run_bag(tmp_path / f"dip_{steps}", run, with_slosh=False)
        summary = analyse_bag(bag, aar, signal_filter=SignalFilter.none()).summary
        result = _result(summary, "minimum_vertical_wheel_load")
        assert result["status"] == expected, steps
        assert result["value"] == pytest.approx(0.05)
        assert result["channel"] == "w4l"


@pytest.mark.parametrize("side", ["left", "right"])
def test_weinstock_from_bag_flanging_on_either_side(tmp_path, side):
    """Wheelset 4 flanging at 70 deg with |Y/Q| 0.8 + 0.3: W = 1.1 / (Nadal(70, 0.25) + 0.25)
    [5.16] = 1.1 / 1.836 = 0.599, the same with the flange on the left or the right wheel."""
    run = uniform_run(100)
    flange, other = (6, 7) if side == "left" else (7, 6)
    q = run.static_vertical_force[:, 6]
    direction = -1.0 if side == "left" else 1.0
    run.lateral_force[:, flange] = direction * 0.8 * q
    run.lateral_force[:, other] = direction * 0.3 * q
    run.contact_angle[:, flange] = math.radians(70.0)
    run.flange_contact[:, flange] = True
    summary = analyse_bag(write_run_bag(tmp_path / side, run), "study").summary
    b = math.radians(70.0)
    expected = 1.1 / ((math.tan(b) - 0.25) / (1 + 0.25 * math.tan(b)) + 0.25)
    assert summary["wheelsets"]["ws4"]["max_weinstock_ratio"] == pytest.approx(expected)
    assert summary["wheelsets"]["ws4"]["flange_contact_fraction"] == 1.0
    assert summary["wheelsets"]["ws1"]["max_weinstock_ratio"] is None  # never flanging
    assert _result(summary, "wheelset_weinstock")["value"] == pytest.approx(expected)


def test_hunting_amplitude_of_leading_wheelset_from_bag(tmp_path):
    """Wheelset 1 oscillates laterally with 4 mm at 3 Hz: max amplitude over the 0.5 s window
    4 mm (to 2e-4, sampling); the other wheelsets stay at 0."""
    run = uniform_run(400)
    run.wheelset_lateral_displacement[:, 0] = 4e-3 * np.sin(2 * np.pi * 3.0 * run.time_s)
    summary = analyse_bag(write_run_bag(tmp_path / "hunt", run), "study").summary
    assert summary["wheelsets"]["ws1"]["max_lateral_amplitude_m"] == pytest.approx(4e-3, rel=2e-4)
    assert summary["wheelsets"]["ws3"]["max_lateral_amplitude_m"] == 0.0


def test_track_input_gives_distance_when_vehicle_state_is_absent(tmp_path):
    """Without /tankcar/vehicle_state the distance comes from /tankcar/track_input; without
    both, distance windows are not evaluated (and say why) while peak criteria still are."""
    run = uniform_run(300, speed=12.0)
    bag = write_run_bag(tmp_path / "track", run, with_vehicle_state=False, with_track_input=True)
    loaded = load_run(bag)
    np.testing.assert_allclose(loaded.distance, run.distance)
    assert loaded.car_body_roll is None
    bare = write_run_bag(tmp_path / "bare", run, with_vehicle_state=False)
    summary = analyse_bag(bare, "en14363_style").summary
    assert _result(summary, "wheel_y_over_q_2m")["status"] == "not_evaluated"
    assert summary["verdict"] == "incomplete"
    assert summary["car_body"] is None
    assert any("no /tankcar/vehicle_state" in note for note in summary["notes"])


def test_missing_steps_of_distance_source_are_left_out(tmp_path):
    """The track publishes inputs for k < K only: the last wheel-rail step has no distance and
    is left out, with a note; the slosh force still aligns on the remaining steps."""
    run = uniform_run(50)
    bag = write_run_bag(
        tmp_path / "short_track",
        run,
        with_vehicle_state=False,
        with_track_input=True,
        skip_last_steps={"/tankcar/track_input": 1},
    )
    loaded = load_run(bag)
    assert loaded.sample_count == 49
    assert loaded.slosh_lateral_force is not None
    assert any("1 step(s)" in note for note in loaded.notes)


def test_slosh_wrench_of_a_cargo_coupled_every_5_steps_is_held(tmp_path):
    """Multi-rate coupling (docs/cosim.md): SloshWrench at every 5th index only. Each step
    takes the newest wrench at or before it (the one the vehicle held), nothing is left
    out; the single-rate reading of the same run takes every step's own value."""
    run = uniform_run(53)
    run.slosh_lateral_force = 100.0 * np.arange(53, dtype=float)
    bag = write_run_bag(tmp_path / "coarse", run, every_steps={"/tankcar/slosh_wrench": 5})
    loaded = load_run(bag)
    assert loaded.sample_count == 53
    held = 100.0 * (np.arange(53) // 5 * 5)
    np.testing.assert_array_equal(loaded.slosh_lateral_force, held)
    np.testing.assert_array_equal(loaded.slosh_wrench[:, 1], held)
    assert not any("slosh" in note for note in loaded.notes)
    single = load_run(write_run_bag(tmp_path / "single", run))
    np.testing.assert_array_equal(single.slosh_lateral_force, run.slosh_lateral_force)
    # a run cut after the last held wrench: the steps past it are left out, with a note
    cut = write_run_bag(
        tmp_path / "cut",
        run,
        every_steps={"/tankcar/slosh_wrench": 5},
        skip_last_steps={"/tankcar/slosh_wrench": 9},
    )
    loaded = load_run(cut)
    assert loaded.sample_count == 45  # wrench indices 0..40: steps 0..44 held
    assert any("past the last held /tankcar/slosh_wrench" in note for note in loaded.notes)


def test_bad_bags_are_refused_with_a_clear_error(tmp_path):
    with pytest.raises(BagError, match="does not exist"):
        load_run(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match="no .mcap"):
        load_run(tmp_path / "empty")
    # what the runtime's reader refuses reaches the analysis as a BagError naming the file
    noise = tmp_path / "noise.mcap"
    noise.write_bytes(np.random.default_rng(1).bytes(4096))
    with pytest.raises(BagError, match=r"noise\.mcap: not an MCAP file"):
        load_run(noise)
    # a bag without the wheel-rail topic
    run = uniform_run(10)
    path = tmp_path / "no_wheels.mcap"
    with open(path, "wb") as stream:
        from tankcar_analysis.synthetic import message_definition

        writer = Writer(stream)
        schema = writer.register_msgdef(
            "tankcar_msgs/msg/Signal", message_definition("tankcar_msgs/msg/Signal")
        )
        writer.write_message(
            "/other", schema, {"step": 0, "t_ns": 0, "names": [], "values": []}, log_time=0
        )
        writer.finish()
    with pytest.raises(BagError, match="/tankcar/wheel_rail"):
        load_run(path)
    # NaN in a recorded force: refused when the run is built from the bag
    bag = write_run_bag(tmp_path / "nan", run, skip_last_steps={})
    loaded = load_run(bag)
    loaded.vertical_force[5, 2] = float("nan")
    with pytest.raises(RunDataError, match="vertical_force.*sample 5"):
        loaded.validate()


def test_message_that_does_not_fit_its_stored_schema_is_a_bag_error(tmp_path):
    """Bytes that do not decode with the definition the bag stores (a damaged file, or a
    message written under another version of the type) give a BagError naming the bag,
    topic, type and message, not a traceback (standards: bad input gets a clear error)."""
    import struct

    from mcap.writer import Writer as McapWriter

    from tankcar_analysis.synthetic import message_definition

    path = tmp_path / "misfit.mcap"
    type_name = "tankcar_msgs/msg/CargoProperties"
    # CDR header, then a 5-byte string (run_id) that is not UTF-8
    payload = b"\x00\x01\x00\x00" + struct.pack("<I", 5) + b"\xff\xfe\xe3\x80\x00" + bytes(64)
    with open(path, "wb") as stream:
        writer = McapWriter(stream)
        writer.start()
        schema = writer.register_schema(
            type_name, "ros2msg", message_definition(type_name).encode()
        )
        channel = writer.register_channel("/tankcar/cargo_properties", "cdr", schema)
        writer.add_message(channel, log_time=0, data=payload, publish_time=0)
        writer.finish()
    with pytest.raises(
        BagError, match=r"misfit\.mcap.*/tankcar/cargo_properties.*message 0.*CargoProperties"
    ):
        load_run(path)


def test_non_positive_static_load_and_reversing_distance_are_refused():
    run = uniform_run(10)
    run.static_vertical_force[3, 1] = 0.0
    with pytest.raises(RunDataError, match="Q0.*w1r"):
        run.validate()
    run = uniform_run(10)
    run.distance[6] = run.distance[5] - 0.1
    with pytest.raises(RunDataError, match="distance decreases"):
        run.validate()


def test_truncated_bag_is_read_up_to_its_last_complete_chunk(tmp_path):
    """A recorder killed mid-run leaves a file without summary and with a cut last chunk: the
    complete chunks are analysed, the summary notes the truncation, and what is left is the
    run's first steps unchanged."""
    run = uniform_run(300)
    run.lateral_force[:, 0] = np.linspace(0.0, 30e3, 300)
    bag = write_run_bag(tmp_path / "whole", run, layout="file", chunk_size=32 * 1024)
    data = bag.read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: int(0.6 * len(data))])
    loaded = load_run(cut)
    assert 2 <= loaded.sample_count < 300
    np.testing.assert_array_equal(loaded.lateral_force, run.lateral_force[: loaded.sample_count])
    assert loaded.slosh_lateral_force is not None
    assert any("truncated" in note for note in loaded.notes)
    summary = analyse_bag(cut, "study").summary
    assert any("truncated" in note for note in summary["notes"])
    cut.write_bytes(data[:40])  # nothing complete
    with pytest.raises(BagError, match="no /tankcar/wheel_rail messages.*truncated"):
        load_run(cut)


def test_split_bag_of_several_files_in_metadata_order(tmp_path):
    """rosbag2 splits a long recording into NAME_0.mcap, NAME_1.mcap, ... listed in
    metadata.yaml: the files are read in that order and the run is continuous."""
    import shutil

    import yaml

    run = uniform_run(120)
    run.lateral_force[:, 1] = np.arange(120) * 10.0
    first = write_run_bag(tmp_path / "part0", _slice(run, 0, 70))
    second = write_run_bag(tmp_path / "part1", _slice(run, 70, 120))
    bag = tmp_path / "split"
    bag.mkdir()
    shutil.copy(first / "part0_0.mcap", bag / "split_0.mcap")
    shutil.copy(second / "part1_0.mcap", bag / "split_1.mcap")
    (bag / "metadata.yaml").write_text(
        yaml.safe_dump(
            {
                "rosbag2_bagfile_information": {
                    "relative_file_paths": ["split_0.mcap", "split_1.mcap"]
                }
            }
        )
    )
    loaded = load_run(bag)
    np.testing.assert_array_equal(loaded.step, np.arange(120))
    np.testing.assert_array_equal(loaded.lateral_force[:, 1], run.lateral_force[:, 1])
    (bag / "metadata.yaml").write_text(
        yaml.safe_dump({"rosbag2_bagfile_information": {"relative_file_paths": ["split_9.mcap"]}})
    )
    with pytest.raises(BagError, match="missing files"):
        load_run(bag)


def _slice(run, start, stop):
    """The steps start..stop-1 of a run, keeping their step indices and times."""
    from dataclasses import fields

    from tankcar_analysis.run_data import RunData

    values = {}
    for f in fields(RunData):
        value = getattr(run, f.name)
        values[f.name] = value[start:stop] if isinstance(value, np.ndarray) else value
    return RunData(**values)
