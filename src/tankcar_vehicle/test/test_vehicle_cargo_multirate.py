"""The cargo coupled at a coarser step than the macro step (multi-rate, SPEC 4.3 and 4.4;
docs/cosim.md "Multi-rate coupling"): the default coupling step against 1 ms.

The run is the one of test_vehicle_track_running's SPEC 4.4 tests: the loaded car with water
at 74 % (multimodal_yaw, 12 sections) through the first turnout of the 300-1/11 crossover
(20 m approach), 4 s, in-process lockstep (track -> vehicle -> cargo).
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from scipy.signal import butter, sosfiltfilt

from tankcar_cosim.inprocess import InProcessRunner
from tankcar_cosim.participant import build_config
from tankcar_cosim.scenario import DEFAULT_CARGO_STEP_MS
from tankcar_vehicle.participant import VehicleParticipant

pytest.importorskip("tankcar_track")
pytest.importorskip("tankcar_slosh")
from tankcar_slosh.participant import SloshParticipant  # noqa: E402
from tankcar_track.participant import TrackParticipant  # noqa: E402
from tankcar_track.scenario import resolve_scenario_path  # noqa: E402


def crossover_peaks(macro_step_ms: float, cargo_step_ms: float, duration_s: float = 4.0):
    """(peak |car body roll| [rad], peak unloading (Q0 - Q)/Q0 of the wheel loads low-passed
    at 20 Hz (4th-order Butterworth, zero phase, as the SPEC 4.4 tests), peak |lateral slosh
    force at O| [N]) of the crossover run with the cargo coupled every ``cargo_step_ms``."""
    document = yaml.safe_load(resolve_scenario_path("switch_300_1_11").read_text())
    track_section = dict(document["track"])
    track_section["route"] = [dict(document["track"]["route"][0], length=20.0)] + list(
        document["track"]["route"][1:]
    )
    track = TrackParticipant()
    track.configure(build_config(TrackParticipant, track_section, {}))
    cargo = SloshParticipant()
    cargo.configure(build_config(SloshParticipant, document["cargo"], {}))
    vehicle = VehicleParticipant()
    vehicle.configure(build_config(VehicleParticipant, document["vehicle"], {}))
    macro_step_ns = round(macro_step_ms * 1e6)
    every = round(cargo_step_ms / macro_step_ms)
    steps = round(duration_s * 1e9 / macro_step_ns)
    run = InProcessRunner(
        [track, cargo, vehicle],
        macro_step_ns,
        steps * macro_step_ns,
        keep_history=True,
        coupling_steps={"cargo": every},
    ).run()
    roll = np.array([r.car_body_roll for r in run.history["/tankcar/vehicle_state"]])
    contacts = run.history["/tankcar/wheel_rail"]
    q0 = contacts[0].static_vertical_force
    loads = np.array([c.vertical_force for c in contacts])
    sos = butter(4, 20.0, fs=1e9 / macro_step_ns, output="sos")
    unloading = (q0 - sosfiltfilt(sos, loads, axis=0)) / q0  # [4.18], > 0 when unloaded
    wrenches = run.history["/tankcar/slosh_wrench"]
    assert [w.step for w in wrenches] == list(range(0, steps // every * every + 1, every))
    slosh_force = np.array([w.force_y for w in wrenches])
    return np.abs(roll).max(), unloading.max(), np.abs(slosh_force).max()


@pytest.mark.slow
def test_default_cargo_coupling_step_agrees_with_1_ms_within_1_percent():
    """SPEC 4.3/4.4: the default coupling (macro step 2 ms, the cargo every
    DEFAULT_CARGO_STEP_MS) against the reference coupling (macro step and cargo at 1 ms):
    peak car body roll, peak filtered unloading and peak lateral slosh force within 1 %."""
    reference = crossover_peaks(1.0, 1.0)
    default = crossover_peaks(2.0, DEFAULT_CARGO_STEP_MS)
    print("peaks (roll, unloading, slosh force) 1 ms:", reference, "default:", default)
    for name, got, expected in zip(
        ("roll", "unloading", "slosh force"), default, reference, strict=True
    ):
        assert got == pytest.approx(expected, rel=0.01), name
