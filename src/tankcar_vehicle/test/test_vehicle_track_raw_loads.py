"""Raw (unfiltered) wheel loads of the loaded car are converged and free of contact ringing.

Reproducer of issue 15's last item (docs/vehicle_on_track.md, "Raw wheel loads"): the loaded
car (rigid cargo) at 17 m/s from tangent into a 300 m right-hand curve without transition
(the reverse curve of the 300-1/11 crossover; 12 m approach, 1.3 s, the rear bogie 3 m into the
curve). Wheelset 3's right wheel, moved 6 mm to the left, runs with its contact point on the
rail's R300/R80 arc joint. With the pointwise profile curvature in Hertz, each crossing of the
joint changed the wheel's Hertz constant by up to 35 % within 0.02 mm (test_wheelrail_patch_
curvature.py) and set the wheelset ringing at its contact resonance (about 200 Hz): the raw
minimum fell 0.21 below the filtered one (-0.566 against -0.355), in the whole crossover 0.27
(-0.629 against -0.363). With the curvature averaged across the patch (the default) the raw
extremes follow the filtered ones and are converged in the sub-step.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.signal import butter, sosfiltfilt

from tankcar_vehicle.drive import drive
from tankcar_vehicle.on_track import TankCarOnTrack

pytest.importorskip("tankcar_track")
from tankcar_track.core import TrackCore  # noqa: E402

MACRO_STEP_S = 2e-3
DURATION_S = 1.3
ROUTE = {
    "gauge": 1.435,
    "car": {"bogie_centre_distance": 9.13, "wheel_base": 1.85},
    "route": [
        {"type": "tangent", "length": 12.0},
        {"type": "arc", "length": 27.27, "radius": 300.0, "direction": "right"},
        {"type": "tangent", "length": 60.0},
    ],
    "speed": {"type": "constant", "speed": 17.0},
}
#: (sub-step s, curvature_smoothing m or None for the default)
CASES = ((1e-4, None), (5e-5, None), (1e-4, 0.0))


def _run(substep_s: float, curvature_smoothing: float | None) -> dict:
    config = {"vehicle": "tankcar_loaded", "substep_s": substep_s}
    if curvature_smoothing is not None:
        config["wheelrail"] = {"curvature_smoothing": curvature_smoothing}
    car = TankCarOnTrack.from_dict(config)
    loads = []
    drive(
        car,
        TrackCore.from_dict(ROUTE),
        DURATION_S,
        MACRO_STEP_S,
        observe=lambda k, c: loads.append(c.wheel_rail()["vertical_force"]),
    )
    static = np.asarray(car.static_wheel_load, float)
    unloading = (np.array(loads) - static) / static  # (Q - Q0) / Q0, steps x 8 wheels
    # 20 Hz, 4th-order Butterworth, zero phase: the running-safety filter (docs/analysis.md).
    sos = butter(4, 20.0, fs=1.0 / MACRO_STEP_S, output="sos")
    return dict(raw=unloading, filtered=sosfiltfilt(sos, unloading, axis=0))


@pytest.fixture(scope="module")
def runs():
    return {case: _run(*case) for case in CASES}


def test_raw_extremes_converge_in_the_substep_at_the_default(runs):
    """Every wheel's raw minimum and maximum of (Q - Q0) / Q0 (single 2 ms samples) move by
    less than 0.015 when the sub-step is halved from the default 1e-4 s (measured 0.006, the
    maximum of w3l; the minima 0.004)."""
    default, halved = runs[(1e-4, None)]["raw"], runs[(5e-5, None)]["raw"]
    np.testing.assert_allclose(default.min(axis=0), halved.min(axis=0), atol=0.015)
    np.testing.assert_allclose(default.max(axis=0), halved.max(axis=0), atol=0.015)


def test_raw_minimum_follows_the_filtered_one(runs):
    """At the default every wheel's raw minimum lies within 0.08 of its filtered minimum
    (measured 0.051, w2l; the overall minima -0.366 raw, -0.353 filtered, both w3r). With the
    pointwise curvature wheel 3 right rings after crossing the rail's arc joint: its raw
    minimum lies more than 0.15 below the filtered one (measured 0.21), which is the artefact
    the patch-mean curvature removes (the filtered minimum moves by 0.002)."""
    default = runs[(1e-4, None)]
    gap = default["filtered"].min(axis=0) - default["raw"].min(axis=0)
    assert np.all(gap < 0.08), gap
    pointwise = runs[(1e-4, 0.0)]
    w3r = 5
    assert pointwise["filtered"][:, w3r].min() - pointwise["raw"][:, w3r].min() > 0.15
    assert pointwise["filtered"].min() == pytest.approx(default["filtered"].min(), abs=0.01)
