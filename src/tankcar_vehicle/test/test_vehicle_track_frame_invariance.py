"""The moving frame leaves no trace in the wheel forces (issue 15, docs/vehicle_on_track.md).

The car through the first curvature step (0 -> 1/300) of the 300-1/11 crossover at 17 m/s,
started on tangent with the front wheelset 1 m before the step (approach shortened to 12 m):
every wheelset passes the step within the first 0.75 s. F follows the moving average of the
route over a window of 9.13 m (the default, the bogie centre distance), 5 m or 2.5 m: three
different frames (heading differences up to 2.8 mrad, rotation rates and angular
accelerations different in time and size) for the same physical problem.

The runs use the sub-step 2.5e-5 s: there the model's own discretisation error of the
compared quantities is well below the 1 % bound (halving it to 1.25e-5 s moves the filtered Q
by 0.31 % and the filtered Y by 0.49 % of their peaks), while at the default 1e-4 s halving
the sub-step alone moves the filtered Y by 2.7 % (the wedges' stick-slip sequence shifts with
the sub-step): a comparison of frames there would compare discretisation errors, not frames.
The convergence table is in docs/vehicle_on_track.md ("Invariance").

Slow (four 0.9 s runs of the whole car, about 4 s CPU each): ``--run-slow``.
"""

from __future__ import annotations

import numpy as np
import pytest
import yaml
from scipy.signal import butter, sosfiltfilt

from tankcar_vehicle.drive import drive
from tankcar_vehicle.on_track import TankCarOnTrack

pytest.importorskip("tankcar_track")
from tankcar_track.core import TrackCore  # noqa: E402
from tankcar_track.scenario import resolve_scenario_path  # noqa: E402

APPROACH_M = 12.0  # route distance of the first curvature step
#: the compared interval: every wheelset has passed the step (the rear one at 0.71 s)
EVALUATED_S = 0.75
#: the record runs on past the compared interval, so that the zero-phase filter's values in
#: it come from the record and not from its end padding (the odd extension about the last
#: raw sample, which carries that single sample's scatter into the filtered end values:
#: 1.7 % of the peak of Q between two frames at the end of a 0.75 s record, 0.3 % inside)
DURATION_S = 0.9
MACRO_STEP_S = 2e-3
SUBSTEP_S = 2.5e-5
WINDOWS_M = (9.13, 5.0, 2.5)
#: the default side bearing gap (SPEC 2.4) and a smaller one that moves the rear bogie's
#: side bearing closure away from the moment the car body point crosses the step
SIDE_BEARING_GAPS_MM = (4.0, 3.0)


def _run(window_m: float, side_bearing_gap_mm: float = 4.0) -> dict:
    document = yaml.safe_load(resolve_scenario_path("switch_300_1_11").read_text())
    section = dict(document["track"])
    section["route"] = [dict(section["route"][0], length=APPROACH_M)] + section["route"][1:]
    car = TankCarOnTrack.from_dict(
        {
            "vehicle": "tankcar_loaded",
            "frame_window": window_m,
            "substep_s": SUBSTEP_S,
            "overrides": {"side_bearing": {"gap_mm": side_bearing_gap_mm}},
        }
    )
    rows = []

    def observe(k, c):
        wheel_rail = c.wheel_rail()
        contacts = c.vehicle.contact_forces()
        bearings = [i for i, g in enumerate(contacts["groups"]) if g.startswith("side_bearing/")]
        rows.append(
            (
                c.frame.values["s"].copy(),
                wheel_rail["vertical_force"],
                wheel_rail["lateral_force"],
                contacts["normal_force"][bearings].copy(),
            )
        )

    drive(car, TrackCore.from_dict(section), DURATION_S, MACRO_STEP_S, observe=observe)
    contacts = car.vehicle.contact_forces()
    bearing_bogie = [
        int(g.split("/bogie")[1]) - 1 for g in contacts["groups"] if g.startswith("side_bearing/")
    ]
    return dict(
        s=np.array([r[0] for r in rows]),
        vertical=np.array([r[1] for r in rows]),
        lateral=np.array([r[2] for r in rows]),
        side_bearing_normal_force=np.array([r[3] for r in rows]),
        side_bearing_bogie=np.array(bearing_bogie),
        static=np.asarray(car.static_wheel_load, float),
    )


@pytest.fixture(scope="module")
def runs():
    return {window: _run(window) for window in WINDOWS_M}


def _low_pass(values: np.ndarray) -> np.ndarray:
    """20 Hz, 4th-order Butterworth, zero phase: the filter of the running-safety measures
    (EN 14363 style, docs/analysis.md)."""
    sos = butter(4, 20.0, fs=1.0 / MACRO_STEP_S, output="sos")
    return sosfiltfilt(sos, values, axis=0)


@pytest.mark.slow
@pytest.mark.parametrize("window", WINDOWS_M[1:])
def test_wheel_forces_do_not_depend_on_the_frame(runs, window):
    """Issue 15: the same run with the frame defined differently gives the same wheel forces
    within 1 % of their peaks (the peak of Q, resp. |Y|, over the eight wheels): the filtered
    histories sample by sample and the raw histories in rms, over the first 0.75 s. Raw
    single samples are not held to 1 %: they carry the wheelsets' contact resonances
    (hundreds of Hz, aliased by the 2 ms sampling), whose sample values move by 4-7 % of the
    peak between two frames and as much when only the sub-step is halved (same frame): the
    model's own discretisation level, docs/vehicle_on_track.md. Every wheel's raw extremes
    (single samples, the peaks the raw running-safety measures read) are held to 2 %
    (measured 0.3-0.7 % at this sub-step)."""
    reference, other = runs[WINDOWS_M[0]], runs[window]
    assert np.allclose(reference["s"], other["s"])
    n = round(EVALUATED_S / MACRO_STEP_S)
    assert reference["s"].shape[0] > n + 50  # the filter's end transient lies beyond n
    for name in ("vertical", "lateral"):
        a, b = reference[name], other[name]
        peak = np.abs(a[:n]).max()
        filtered = np.abs(_low_pass(a)[:n] - _low_pass(b)[:n]).max()
        assert filtered < 0.01 * peak, (name, filtered / peak)
        a, b = a[:n], b[:n]
        rms = np.sqrt(np.mean((a - b) ** 2))
        assert rms < 0.01 * peak, (name, rms / peak)
        for extreme in (np.max, np.min):
            difference = np.abs(extreme(a, axis=0) - extreme(b, axis=0)).max()
            assert difference < 0.02 * peak, (name, extreme.__name__, difference / peak)


def _side_bearing_closures(run: dict, bogie: int) -> np.ndarray:
    """Sample indices at which a side bearing of ``bogie`` (0 front, 1 rear) closes: its
    normal force is zero at the sample before and positive at that one."""
    force = run["side_bearing_normal_force"][:, run["side_bearing_bogie"] == bogie]
    closed = force > 0.0
    return np.unique(np.nonzero(closed[1:] & ~closed[:-1])[0] + 1)


def _unexplained_jumps(run: dict, wheelset: int, steps: np.ndarray) -> np.ndarray:
    """The jumps (fractions of the static load, from sample k to k + 1 for k in steps) of the
    wheelset's two wheels, zeroed where one of its bogie's side bearings closes (between
    one sample before the closing sample and two after: the impact reaches the wheels
    through bolster, springs and side frame within that time)."""
    ratio = run["vertical"] / run["static"] - 1.0
    jump = np.abs(np.diff(ratio, axis=0))[:, 2 * wheelset : 2 * wheelset + 2]
    explained = np.zeros(jump.shape[0], bool)
    for closing in _side_bearing_closures(run, wheelset // 2):
        explained[max(closing - 1, 0) : closing + 3] = True
    return np.where(explained[steps, None], 0.0, jump[steps])


@pytest.mark.slow
@pytest.mark.parametrize("side_bearing_gap_mm", SIDE_BEARING_GAPS_MM)
def test_each_wheelset_responds_when_it_reaches_the_curvature_step(runs, side_bearing_gap_mm):
    """Issue 15: a curvature step acts on each wheelset when that wheelset reaches it, not when
    the car body point (or an end of the frame's averaging window) does. A response is a jump
    of the raw wheel load by more than 5 % of the static load within one macro step (the
    artefact made all eight wheels jump by 26-170 % when the car body point crossed the
    step). Before a wheelset's bogie reaches the step (its leading wheelset, less one macro
    step) none of its wheels responds, and no wheel responds while the car body point
    crosses the step, except through the car body, the only link between the bogies, when
    it lands on a side bearing: rolling into the curve, the car body closes the 4 mm gap of
    the rear bogie's outer (right) bearing just as its reference point crosses the step
    (bearing force 0 -> 9.8 kN within one macro step, the c dDelta/dt term of SPEC 2.3), and
    the rear right wheels jump by 5.8 % of Q0. That is the bearing's doing, not the
    frame's: with a 3 mm gap (the second case) the bearing closes 0.034 s earlier, the jump
    comes with it, and the crossing is quiet (largest jump there 1.7 % of Q0); the jumps
    come at the same samples in all three frames. The bogie frame couples its two axles
    stiffly, so the trailing one legitimately responds when the leading one flanges."""
    run = runs[WINDOWS_M[0]] if side_bearing_gap_mm == 4.0 else _run(9.13, side_bearing_gap_mm)
    s, ratio = run["s"], run["vertical"] / run["static"] - 1.0
    jump = np.abs(np.diff(ratio, axis=0))  # jump[k]: from sample k to k + 1
    tolerance = 0.05
    assert jump.max() > 2 * tolerance  # the flanging wheels do respond
    arrival = [int(np.argmax(s[:, w] >= APPROACH_M)) for w in range(4)]
    crossing = int(np.argmax(s[:, 4] >= APPROACH_M))
    leader = {0: 0, 1: 0, 2: 2, 3: 2}  # wheelsets 1, 2: front bogie; 3, 4: rear bogie
    for w in range(4):
        quiet_until = arrival[leader[w]] - 1  # one macro step early at most
        before = _unexplained_jumps(run, w, np.arange(quiet_until - 1))
        assert before.max(initial=0.0) < tolerance, (w + 1, before.max())
    at_crossing = np.arange(crossing - 2, crossing + 2)
    for w in range(4):
        assert _unexplained_jumps(run, w, at_crossing).max() < tolerance, w + 1
    rear_closures = _side_bearing_closures(run, 1)
    rear_closures = rear_closures[rear_closures < arrival[2]]
    assert rear_closures.size  # the car body lands on the rear bearing before ws 3 arrives
    near_crossing = np.any(np.abs(rear_closures - crossing) <= 2)
    if side_bearing_gap_mm == 4.0:
        assert near_crossing  # the coincidence this test has to tell from an artefact

        # ... and every frame sees the same jumps (> 5 % of Q0) of the rear bogie's wheels
        # before wheelset 3 gets there, at the same samples
        def rear_jumps(r):
            q = r["vertical"] / r["static"] - 1.0
            return np.argwhere(np.abs(np.diff(q, axis=0))[: arrival[2] - 2, 4:] > tolerance)

        reference = rear_jumps(run)
        assert reference.size
        for window in WINDOWS_M[1:]:
            assert np.array_equal(rear_jumps(runs[window]), reference), window
    else:
        assert not near_crossing
        assert jump[at_crossing].max() < tolerance  # the crossing itself: nothing
