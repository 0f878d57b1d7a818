"""The track input's route quantities come from Route.curvature_and_cant, which must give
Route.evaluate's curvature, cant and derivatives bit for bit (evaluate is the reference:
the general evaluation the track's other users call), on every shipped route, before its
start, after its end and exactly on every segment boundary; and a whole TrackInput from
the core equals one built from evaluate, field by field."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tankcar_track import TrackCore
from tankcar_track.irregularities.base import total_irregularity
from tankcar_track.track_input import record_as_dict

SCENARIOS = sorted((Path(__file__).resolve().parents[1] / "scenarios").glob("*.yaml"))


@pytest.mark.parametrize("path", SCENARIOS, ids=lambda p: p.stem)
def test_curvature_and_cant_equal_the_full_evaluation(path):
    route = TrackCore.from_scenario_file(path).route
    breaks = route.breakpoints()
    s = np.concatenate(
        [
            np.linspace(-30.0, route.length + 30.0, 4001),
            breaks,
            np.nextafter(breaks, -np.inf),
            np.nextafter(breaks, np.inf),
            [0.0, route.length, np.nextafter(route.length, np.inf)],
        ]
    )
    full = route.evaluate(s)
    curvature, curvature_derivative, cant, cant_derivative = route.curvature_and_cant(s)
    for fast, reference in (
        (curvature, full.curvature),
        (curvature_derivative, full.curvature_derivative),
        (cant, full.cant),
        (cant_derivative, full.cant_derivative),
    ):
        assert np.array_equal(fast, reference)


def _reference_record(core: TrackCore, k: int, t_ns: int) -> dict:
    """TrackCore.evaluate written with Route.evaluate (the form before the fast path)."""
    record = core.evaluate(k, t_ns)
    state = core.programme.state((t_ns - (core._t0_ns or 0)) / 1e9)
    s = core.config.start_distance + state.distance + core.point_offsets
    geometry = core.route.evaluate(s)
    rails = total_irregularity(core.config.irregularities, s)
    v = state.speed
    expected = record_as_dict(record)
    expected.update(
        curvature=geometry.curvature,
        curvature_rate=v * geometry.curvature_derivative,
        cant=geometry.cant,
        cant_rate=v * geometry.cant_derivative,
        lateral_irregularity_left=rails.values[0],
    )
    return expected


@pytest.mark.parametrize("name", ["switch_300_1_11", "curve_600_cant", "tangent_random_fra5"])
def test_track_input_equals_the_one_from_the_full_evaluation(name):
    path = Path(__file__).resolve().parents[1] / "scenarios" / f"{name}.yaml"
    core = TrackCore.from_scenario_file(path)
    core.initialize(0)
    for k in range(0, 20000, 97):
        t_ns = k * 2_000_000
        got = record_as_dict(core.evaluate(k, t_ns))
        expected = _reference_record(core, k, t_ns)
        assert got.keys() == expected.keys()
        for key, value in expected.items():
            assert np.array_equal(np.asarray(got[key]), np.asarray(value)), key
