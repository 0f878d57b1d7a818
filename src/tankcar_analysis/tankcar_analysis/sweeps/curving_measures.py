"""Measures of the study's curving runs (SPEC 6, 7), registered in the sweep measure registry.

A curving run passes a curve of radius Rc at constant speed (study_curve_600: 600 m, without
or with cant). The measures look at the stretch where the whole car is on the constant-radius
arc, found from the route the bag recorded (``TrackInput`` curvature under the four wheelsets
and the car body point; RunData.route_curvature):

    arc = { s : |k_i(s)| >= (1 - ARC_TOLERANCE) k_max for all five TrackInput points i }

s the route distance of the car body reference point, k_max the largest |curvature| of the
run. The outer rail is the right one in a left-hand curve (curvature > 0) and the left one in
a right-hand curve (SPEC 1). The "steady" window is the second half of the arc stretch
[s_a + (s_e - s_a) / 2, s_e]: the entry transient (the roll oscillation SPEC 7 reports at the
entry of the 600 m curve, 0.90-1.04 Hz for rigid cargo, 0.5-0.66 Hz for liquid) has had the
first half to decay.

Registered measures:

- ``steady_car_body_roll_outward_deg``: mean car body roll relative to the track plane over
  the steady window, positive when the body leans towards the outer rail (roll phi is
  positive lifting the left side, SPEC 1, so outward = -sign(k) phi). Decision (SPEC 7 names
  "steady car body roll" without a window): a mean over a window that may not hold a whole
  number of slosh periods; its error is at most the residual oscillation amplitude times
  period / (pi window), stated by ``car_body_roll_oscillation_deg`` beside it;
- ``car_body_roll_oscillation_deg``: half the peak-to-peak of the roll over the steady window
  (what is left of the entry oscillation; the bound on the mean's error above);
- ``car_body_roll_frequency_hz``: dominant frequency of the roll over the whole arc stretch,
  from the upward crossings of phi - mean(phi) (study_measures.dominant_frequency_hz);
  undefined (empty cell) with fewer than two upward crossings or an oscillation below
  MIN_ROLL_OSCILLATION_RAD;
- ``steady_outer_wheel_unloading_ratio``: mean over the steady window and over the four
  outer wheels of (Q - Q0)/Q0 [4.18] (positive: the outer wheels carry more than their static
  load, as in a curve run above its balance speed);
- ``min_outer_wheel_unloading_ratio`` / ``min_inner_wheel_unloading_ratio``: the most negative
  (Q - Q0)/Q0 of the outer / inner wheels over the run, from the wheel loads low-passed by the
  sweep's criteria set (the summary of tankcar metrics, as ``min_unloading_ratio``).
"""

from __future__ import annotations

import math

import numpy as np

from ..measures import unloading_ratio
from ..run_data import WHEEL_NAMES
from . import study_measures  # the module, not its name: measures.py imports both
from .measures import MeasureError, RunArtifacts, register_measure

ARC_TOLERANCE = 1.0e-6
MIN_ROLL_OSCILLATION_RAD = 1.0e-5
LEFT_WHEELS = tuple(i for i, name in enumerate(WHEEL_NAMES) if name.endswith("l"))
RIGHT_WHEELS = tuple(i for i, name in enumerate(WHEEL_NAMES) if name.endswith("r"))


def arc_stretch(
    route_distance_m: np.ndarray, route_curvature: np.ndarray
) -> tuple[float, float, float]:
    """(s_a, s_e, signed k_max): the car body point distances between which all five
    TrackInput points are on the constant-radius arc, and the arc's curvature."""
    curvature = np.asarray(route_curvature, dtype=float)
    if curvature.ndim != 2 or curvature.shape[0] != np.asarray(route_distance_m).shape[0]:
        raise MeasureError("curving measures: route curvature must be (m, 5) beside distance")
    magnitude = np.abs(curvature)
    k_max = float(np.max(magnitude)) if magnitude.size else 0.0
    if not k_max > 0.0:
        raise MeasureError("curving measures: the run's route has no curve (curvature 0)")
    on_arc = np.all(magnitude >= (1.0 - ARC_TOLERANCE) * k_max, axis=1)
    if not np.any(on_arc):
        raise MeasureError(
            "curving measures: the whole car is never on the constant-radius arc at once "
            "(arc shorter than the car, or the run ends before it)"
        )
    index = np.flatnonzero(on_arc)
    # the first contiguous stretch (a route with one curve; later curves are not this measure's)
    breaks = np.flatnonzero(np.diff(index) > 1)
    last = index[breaks[0]] if breaks.size else index[-1]
    sign = float(np.sign(curvature[index[0], -1]))
    distance = np.asarray(route_distance_m, dtype=float)
    return float(distance[index[0]]), float(distance[last]), sign * k_max


def _curving(run: RunArtifacts) -> dict:
    """Masks of the arc stretch and of the steady window over the samples, cached."""
    if "curving" not in run._cache:
        data = run.run_data()
        missing = [
            name
            for name in ("route_distance", "route_curvature", "distance", "car_body_roll")
            if getattr(data, name) is None
        ]
        if missing:
            raise MeasureError(f"bag '{run.bag}': curving measures need {', '.join(missing)}")
        start, end, curvature = arc_stretch(data.route_distance, data.route_curvature)
        distance = data.distance
        arc = (distance >= start) & (distance <= end)
        steady = (distance >= start + 0.5 * (end - start)) & (distance <= end)
        if np.count_nonzero(steady) < 2:
            raise MeasureError(f"bag '{run.bag}': fewer than 2 samples on the arc")
        outer = RIGHT_WHEELS if curvature > 0.0 else LEFT_WHEELS
        inner = LEFT_WHEELS if curvature > 0.0 else RIGHT_WHEELS
        run._cache["curving"] = {
            "arc": arc,
            "steady": steady,
            "sign": math.copysign(1.0, curvature),
            "outer": outer,
            "inner": inner,
        }
    return run._cache["curving"]


@register_measure("steady_car_body_roll_outward_deg")
def steady_car_body_roll_outward_deg(run: RunArtifacts) -> float:
    curving = _curving(run)
    roll = run.run_data().car_body_roll[curving["steady"]]
    return math.degrees(curving["sign"] * float(np.mean(roll)))


@register_measure("car_body_roll_oscillation_deg")
def car_body_roll_oscillation_deg(run: RunArtifacts) -> float:
    roll = run.run_data().car_body_roll[_curving(run)["steady"]]
    return math.degrees(0.5 * float(np.max(roll) - np.min(roll)))


@register_measure("car_body_roll_frequency_hz")
def car_body_roll_frequency_hz(run: RunArtifacts) -> float | None:
    data = run.run_data()
    arc = _curving(run)["arc"]
    roll = data.car_body_roll[arc]
    if roll.size < 3 or 0.5 * float(np.max(roll) - np.min(roll)) < MIN_ROLL_OSCILLATION_RAD:
        return None
    return study_measures.dominant_frequency_hz(data.time_s[arc], roll)


@register_measure("steady_outer_wheel_unloading_ratio")
def steady_outer_wheel_unloading_ratio(run: RunArtifacts) -> float:
    data = run.run_data()
    curving = _curving(run)
    columns = list(curving["outer"])
    ratio = unloading_ratio(data.vertical_force, data.static_vertical_force)[:, columns]
    return float(np.mean(ratio[curving["steady"]]))


def _side_minimum(run: RunArtifacts, side: str) -> float | None:
    wheels = run.summary().get("wheels") or {}
    names = [WHEEL_NAMES[i] for i in _curving(run)[side]]
    values = [(wheels.get(n) or {}).get("min_unloading_ratio") for n in names]
    values = [v for v in values if v is not None]
    return min(values) if values else None


@register_measure("min_outer_wheel_unloading_ratio")
def min_outer_wheel_unloading_ratio(run: RunArtifacts) -> float | None:
    return _side_minimum(run, "outer")


@register_measure("min_inner_wheel_unloading_ratio")
def min_inner_wheel_unloading_ratio(run: RunArtifacts) -> float | None:
    return _side_minimum(run, "inner")
