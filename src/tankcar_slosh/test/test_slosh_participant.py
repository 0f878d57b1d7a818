"""SloshParticipant: the cargo core behind the lockstep participant interface (SPEC 4.2-4.3)."""

import dataclasses

import numpy as np
import pytest

from tankcar_cosim.messages import TankMotion as MotionRecord
from tankcar_cosim.participant import (
    ConfigurationError,
    check_outputs,
    create_participant,
    expected_outputs,
)
from tankcar_slosh.drivers import motion_series
from tankcar_slosh.participant import (
    SLOSH_WRENCH_TOPIC,
    TANK_MOTION_TOPIC,
    SloshParticipant,
    cargo_values,
)


def _records(motions):
    return [
        MotionRecord(**{f.name: getattr(m, f.name) for f in dataclasses.fields(m)}) for m in motions
    ]


def test_participant_gives_exactly_the_library_wrench_sequence():
    """For a recorded motion the participant's wrench records equal the library's wrenches
    bit for bit, with the index of each step (the in-process half of the issue's DDS test).
    Protocol: initialize at rest; at step 0 equilibrium for TankMotion(1), then step."""
    from dataclasses import replace

    from tankcar_slosh.models import create_cargo

    dt_ns = 2_000_000
    dt = dt_ns * 1e-9
    count = 400
    t = np.arange(count) * dt
    motions = motion_series(
        dt,
        count,
        lateral_acceleration=0.2 + np.sin(2 * t),
        roll=0.01 * np.cos(t),
        yaw_acceleration=0.05 * np.cos(3 * t),
    )
    cargo = create_cargo({"model": "multimodal_yaw", "fill_ratio": 0.6})
    from tankcar_slosh.interface import TankMotion

    reference = [cargo.initialize(TankMotion())]
    start = replace(motions[1], step=0, t_ns=0)
    cargo.initialize(start)
    previous = start
    for motion in motions[1:]:
        reference.append(cargo.step(dt, previous, motion))
        previous = motion

    participant = create_participant(SloshParticipant, "cargo", {}, {"fill_ratio": 0.6})
    records = _records(motions)
    out = participant.initialize(0, {})
    check_outputs("cargo", expected_outputs(participant, True), out, {SLOSH_WRENCH_TOPIC: 0})
    got = [out[SLOSH_WRENCH_TOPIC]]
    for k in range(count - 1):
        out = participant.do_step(k, k * dt_ns, dt_ns, {TANK_MOTION_TOPIC: records[k + 1]})
        check_outputs(
            "cargo", expected_outputs(participant, False), out, {SLOSH_WRENCH_TOPIC: k + 1}
        )
        got.append(out[SLOSH_WRENCH_TOPIC])
    for mine, theirs in zip(reference, got, strict=True):
        assert theirs.step == mine.step
        assert (theirs.force_y, theirs.moment_z, theirs.force_x) == (
            mine.force_y,
            mine.moment_z,
            mine.force_x,
        )
        assert np.array_equal(theirs.section_lateral_force, mine.section_lateral_force)
        assert np.array_equal(theirs.modal_amplitude, mine.modal_amplitude)
    # no start transient: a constant motion from step 0 keeps the steady wrench (zero)
    assert got[1].force_y == pytest.approx(0.0, abs=1e-6 * 58550)


def test_initialize_needs_no_motion_so_the_vehicle_can_need_cargo_properties():
    """INITIALIZE order: the cargo's ports need nothing at INITIALIZE (no cycle with a vehicle
    that needs the latched CargoProperties to find its equilibrium)."""
    assert not any(port.needed_at_initialize for port in SloshParticipant.inputs)


def test_participant_parameters_not_given_and_given():
    """A parameter nobody gave is None and falls back to the shipped default or the fluid
    preset; a given value, even 0, is passed on (and refused when out of range, SPEC 3.6)."""
    assert "density" not in cargo_values({})
    assert cargo_values({"density": 900.0})["density"] == 900.0
    assert cargo_values({"density": 0.0})["density"] == 0.0
    assert "basis_degree" not in cargo_values({})
    acid = cargo_values({"fluid": "sulphuric_acid"})
    assert acid["fluid"] == "sulphuric_acid" and "fill_ratio" not in acid
    p = create_participant(SloshParticipant, "cargo", {}, {})
    assert p.cargo.parameters.section_count == 12
    assert p.cargo.total_mass == pytest.approx(58550.0)
    p = create_participant(SloshParticipant, "cargo", {}, {"fluid": "water", "model": "pendulum"})
    assert p.cargo.parameters.fill_ratio == 0.74
    for name in ("fill_ratio", "density"):
        with pytest.raises(ConfigurationError, match=name):
            create_participant(SloshParticipant, "cargo", {}, {name: 0.0})


@pytest.mark.parametrize(
    "parameters, name",
    [
        ({"fill_ratio": 1.5}, "fill_ratio"),
        ({"radius": -1.0}, "radius"),
        ({"model": "cfd"}, "model"),
    ],
)
def test_bad_participant_parameters_are_configuration_errors_naming_them(parameters, name):
    with pytest.raises(ConfigurationError, match=name):
        create_participant(SloshParticipant, "cargo", {}, parameters)


def test_nan_motion_aborts_the_step_naming_the_field():
    participant = create_participant(SloshParticipant, "cargo", {}, {})
    participant.initialize(0, {})
    with pytest.raises(ValueError, match="lateral_acceleration"):
        participant.do_step(
            0,
            0,
            2_000_000,
            {TANK_MOTION_TOPIC: MotionRecord(step=1, lateral_acceleration=float("nan"))},
        )


def test_unknown_scenario_section_keys_are_refused():
    with pytest.raises(ConfigurationError, match="fill_percent"):
        create_participant(SloshParticipant, "cargo", {"fill_percent": 60}, {})


def test_window_of_motions_gives_the_single_rate_wrench_bit_for_bit():
    """Multi-rate coupling (docs/cosim.md): a cargo stepped every N = 5 macro steps with the
    window's 5 motions ends each window in the state of the cargo stepped every macro step
    (the first-order-hold transition is exact for input linear between samples, and the
    window is advanced sample by sample): its wrench at index 5j is the same, bit for bit."""
    dt_ns = 2_000_000
    count = 201
    t = np.arange(count) * dt_ns * 1e-9
    records = _records(
        motion_series(
            dt_ns * 1e-9,
            count,
            lateral_acceleration=0.3 * np.sin(5 * t),
            roll=0.02 * np.sin(3 * t),
            yaw_acceleration=0.1 * np.cos(4 * t),
        )
    )
    single = create_participant(SloshParticipant, "cargo", {}, {"fill_ratio": 0.6})
    coarse = create_participant(SloshParticipant, "cargo", {}, {"fill_ratio": 0.6})
    single.initialize(0, {})
    coarse.initialize(0, {})
    every = 5
    reference = {}
    for k in range(count - 1):
        out = single.do_step(k, k * dt_ns, dt_ns, {TANK_MOTION_TOPIC: (records[k + 1],)})
        reference[k + 1] = out[SLOSH_WRENCH_TOPIC]
    compared = 0
    for k in range(every - 1, count - 1, every):
        window = tuple(records[k + 2 - every : k + 2])
        out = coarse.do_step(k, (k + 1 - every) * dt_ns, every * dt_ns, {TANK_MOTION_TOPIC: window})
        wrench, expected = out[SLOSH_WRENCH_TOPIC], reference[k + 1]
        assert wrench.step == k + 1
        assert wrench.force_y == expected.force_y and wrench.moment_x == expected.moment_x
        assert np.array_equal(wrench.modal_amplitude, expected.modal_amplitude)
        compared += 1
    assert compared == 40
    assert np.abs(reference[count - 1].force_y) > 0  # the motion moved the liquid
