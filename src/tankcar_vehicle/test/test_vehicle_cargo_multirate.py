"""The cargo coupled at a coarser step than the macro step (multi-rate, SPEC 4.3 and 4.4;
docs/cosim.md "Multi-rate coupling"): the opt-in 10 ms cargo coupling step against 1 ms.

The run is the one of test_vehicle_track_running's SPEC 4.4 tests: the loaded car with water
at 74 % (multimodal_yaw, 12 sections) through the first turnout of the 300-1/11 crossover
(20 m approach), 4 s, in-process lockstep (track -> vehicle -> cargo).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from tankcar_cosim.inprocess import InProcessRunner
from tankcar_cosim.participant import scenario_participants
from tankcar_cosim.scenario import load_scenario
from tankcar_vehicle.participant import VehicleParticipant, extrapolated_wrench

pytest.importorskip("tankcar_track")
pytest.importorskip("tankcar_slosh")
from tankcar_track.scenario import resolve_scenario_path  # noqa: E402

#: The crossover's first turnout with a 20 m approach (the car starts on tangent).
APPROACH_20_M = "track.route.0.length=20.0"


def test_extrapolated_wrench_is_the_line_through_the_two_newest_wrenches():
    """W(k) = W_j + (k - j)/N (W_j - W_j-N): a wrench linear in time is reproduced exactly
    at every step of the window; at k = j, or without a previous wrench, W_j itself."""
    rate_force, rate_moment = np.array([1.0, -2.0, 0.5]), np.array([0.1, 0.0, -3.0])
    line = lambda k: (10.0 + rate_force * k, -4.0 + rate_moment * k)  # noqa: E731
    for k in range(10, 15):
        force, moment = extrapolated_wrench(line(10), 10, line(5), 5, k)
        np.testing.assert_allclose(force, line(k)[0], rtol=0, atol=1e-12)
        np.testing.assert_allclose(moment, line(k)[1], rtol=0, atol=1e-12)
    held = line(0)
    assert extrapolated_wrench(held, 0, None, None, 3) is held
    assert extrapolated_wrench(held, 7, line(2), 2, 7) is held


def test_vehicle_applies_a_single_rate_wrench_unchanged_and_extrapolates_a_held_one():
    """The participant's choice of wrench: SloshWrench(k) as it is at a single rate; with the
    runtime handing over SloshWrench(j), j < k (a coarser cargo), the extrapolation through
    the two newest distinct wrenches (none before the second one: hold)."""
    from tankcar_cosim.messages import SloshWrench

    vehicle = VehicleParticipant()
    record = lambda j, fy: SloshWrench(step=j, t_ns=0, force_y=fy, moment_z=2 * fy)  # noqa: E731
    single = [vehicle._cargo_wrench(k, record(k, 100.0 + k)) for k in range(4)]
    assert [f[1] for f, _ in single] == [100.0, 101.0, 102.0, 103.0]
    vehicle = VehicleParticipant()
    applied = []
    for k in range(12):
        j = k // 4 * 4
        force, moment = vehicle._cargo_wrench(k, record(j, 1000.0 + 10.0 * j))
        applied.append(force[1])
        assert moment[2] == 2 * force[1]
    # window 0 held (no previous); from j = 4 on the line 1000 + 10 k
    assert applied[:4] == [1000.0] * 4
    np.testing.assert_allclose(applied[4:], 1000.0 + 10.0 * np.arange(4, 12), rtol=1e-15)


def crossover_peaks(macro_step_ms: float, cargo_step_ms: float, duration_s: float = 4.0):
    """(peak |car body roll| [rad], peak unloading (Q0 - Q)/Q0 of the wheel loads low-passed
    at 20 Hz (4th-order Butterworth, zero phase, as the SPEC 4.4 tests), peak |lateral slosh
    force at O| [N]) of the crossover run with the cargo coupled every ``cargo_step_ms``."""
    first_turnout = load_scenario(resolve_scenario_path("switch_300_1_11"), [APPROACH_20_M])
    participants = scenario_participants(first_turnout)
    macro_step_ns = round(macro_step_ms * 1e6)
    every = round(cargo_step_ms / macro_step_ms)
    steps = round(duration_s * 1e9 / macro_step_ns)
    run = InProcessRunner(
        participants,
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
def test_10_ms_cargo_coupling_step_agrees_with_1_ms_within_1_percent():
    """SPEC 4.3/4.4: the multimodal cargo coupled every 10 ms (macro step 2 ms; the opt-in
    ``run.coupling_step_ms.cargo=10``) against the reference coupling (macro step and cargo
    at 1 ms): peak car body roll, peak filtered unloading and peak lateral slosh force within
    1 %."""
    reference = crossover_peaks(1.0, 1.0)
    coarse = crossover_peaks(2.0, 10.0)
    print("peaks (roll, unloading, slosh force) 1 ms:", reference, "10 ms:", coarse)
    for name, got, expected in zip(
        ("roll", "unloading", "slosh force"), coarse, reference, strict=True
    ):
        assert got == pytest.approx(expected, rel=0.01), name
