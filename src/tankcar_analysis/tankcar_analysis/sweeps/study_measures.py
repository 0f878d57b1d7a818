"""Measures of the study's hunting searches (SPEC 6), registered in the sweep measure registry.

All of them look at the LEADING wheelset's lateral displacement y(t) relative to the track
(``WheelRailContacts.wheelset_lateral_displacement[0]``) and its amplitude over a moving
window (SPEC 6: 0.5 s; the criteria set's ``hunting_window_s``)::

    A(t) = (max - min) / 2 of y over [t - W, t]          (windows.moving_amplitude)

A limit cycle of amplitude a and period <= W gives A = a. The kick of the study is a single
lateral disturbance of both rails (``track.irregularities`` entry of ``type: single``); the
"early" part of a run starts when the car's LAST wheelset has left the disturbance:

    t_0 = first t with s(t) >= position + length + (bogie_centre_distance + wheel_base) / 2

s the route distance of the car body reference point (midway between the bogie centres),
length = wavelength / 2 for a half-sine, the wavelength for a full sine.

Registered measures:

- ``hunting_early_amplitude_m``: max A over [t_0 + W, t_0 + EARLY_S] (the response to the
  kick, EARLY_S = 2 s);
- ``hunting_late_amplitude_m``: max A over the last LATE_S = 2 s of the run (the bifurcation
  diagram's amplitude at the run's speed);
- ``hunting_growth_ratio``: late / early. Decision (SPEC 6 says "grows to a limit cycle" and
  gives no measure): the disturbance counts as grown when the ratio is at least
  GROWTH_THRESHOLD = 0.5, as decayed below it. Not 1, because a car that reaches its
  (flange-bounded) cycle already within the early window gives late = early up to the cycle's
  own scatter (about 1 +- 0.05), while a decaying response over the study runs' 25-30 s
  falls to a small fraction (the empty wagon at 17 m/s: 0.30 mm 6 s after a 5 mm kick,
  docs/vehicle_on_track.md). Ratios between 0.5 and 1 are runs that linger near the unstable
  cycle of the subcritical Hopf bifurcation: the search brackets them within its tolerance;
- ``hunting_late_frequency_hz``: dominant frequency of y over the last LATE_S, from the mean
  spacing of the upward zero crossings of y - mean(y) (SPEC 7: 2.5 Hz near 18 m/s, 3.2 Hz at
  23 m/s for the empty wagon); undefined below MIN_OSCILLATION_M = 0.1 mm of amplitude;
- ``hunting_peak_amplitude_m``: max A over t >= t_0 + W (windows wholly after t_0);
- ``saddle_node_speed_m_per_s``: for a run whose speed decreases slowly (SPEC 5: 0.2 m/s^2)
  while the car hunts, the speed at which the limit cycle dies: the last time t* at which
  A falls below DEATH_FRACTION = 0.25 of the run's peak amplitude after t_0 (linear
  interpolation between samples), taken at the window's centre t* - W/2 (A lags the cycle by
  at most W: the error is at most W/2 times the deceleration, 0.05 m/s at 0.2 m/s^2).
  Undefined (empty cell) when the car never hunts (peak below MIN_CYCLE_AMPLITUDE_M = 1 mm),
  when the oscillation does not last MIN_CYCLE_DURATION_S = 5 s above that fraction (from the
  first time A reaches it to the death: the response to the kick decayed, no limit cycle was
  established at the start speed), or when the car still hunts at the end of the run (the
  critical speed is below the final speed).
  Decision (SPEC silent): a kick that does not start a limit cycle decays in the first
  second or two (the loaded car kicked at 40 m/s: A below a quarter of its 2.5-2.8 mm peak
  within about 1 s), while a cycle lives until the speed has fallen to the critical one; 5 s
  is 1 m/s of the study's 0.2 m/s^2 deceleration. A cycle that dies within 1 m/s of the start
  speed is therefore not told from a decaying kick (start the programme higher); a kick
  response damped so lightly that it takes more than 5 s to fall to a quarter would be read
  as a cycle.
  Decision (SPEC silent): a fraction of the peak rather than an absolute amplitude, because
  the flange-bounded amplitude depends on the car (empty: 6.3 mm, bounded by the flange
  clearance) while the death is a collapse from a few mm to the static offset (0.2 mm);
  any threshold between those gives the same speed within the window's lag.
"""

from __future__ import annotations

import numpy as np

from ..windows import moving_amplitude
from .measures import MeasureError, RunArtifacts, register_measure

EARLY_S = 2.0
LATE_S = 2.0
GROWTH_THRESHOLD = 0.5
DEATH_FRACTION = 0.25
MIN_CYCLE_AMPLITUDE_M = 1.0e-3
MIN_CYCLE_DURATION_S = 5.0
MIN_OSCILLATION_M = 1.0e-4
LEADING_WHEELSET = 0


def disturbance_clear_distance_m(scenario: dict) -> float:
    """Route distance of the car body reference point at which the car's last wheelset has
    left every single lateral disturbance of the scenario (see the module docstring)."""
    track = scenario.get("track") or {}
    car = track.get("car") or {}
    try:
        half_span = 0.5 * (float(car["bogie_centre_distance"]) + float(car["wheel_base"]))
    except (KeyError, TypeError, ValueError):
        raise MeasureError(
            "hunting measures need track.car.bogie_centre_distance and track.car.wheel_base "
            "in the run's scenario"
        ) from None
    ends = []
    for index, entry in enumerate(track.get("irregularities") or []):
        if not isinstance(entry, dict) or entry.get("type") != "single":
            continue
        shape = entry.get("shape", "half_sine")
        wavelength = float(entry["wavelength"])
        if shape == "half_sine":
            length = 0.5 * wavelength
        elif shape == "sine":
            length = wavelength
        else:
            raise MeasureError(
                f"track.irregularities[{index}].shape: hunting measures know half_sine and "
                f"sine, got {shape!r}"
            )
        ends.append(float(entry["position"]) + length)
    if not ends:
        raise MeasureError(
            "hunting measures need a single lateral disturbance (track.irregularities entry of "
            "type 'single') in the run's scenario"
        )
    return max(ends) + half_span


def _start_index(distance: np.ndarray, clear_m: float) -> int:
    beyond = np.flatnonzero(distance >= clear_m)
    if beyond.size == 0:
        raise MeasureError(
            f"the car never leaves the disturbance (car body point reaches "
            f"{float(np.max(distance)):.1f} m of the {clear_m:.1f} m needed)"
        )
    return int(beyond[0])


def growth_amplitudes(
    t_s: np.ndarray,
    lateral_m: np.ndarray,
    t0_s: float,
    window_s: float = 0.5,
    early_s: float = EARLY_S,
    late_s: float = LATE_S,
) -> tuple[float, float]:
    """(early, late) amplitudes of y: max of A(t) over [t0 + W, t0 + early_s] and over
    [t_end - late_s + W, t_end] (A the moving amplitude over W)."""
    t_end = float(t_s[-1])
    if t_end - late_s < t0_s + early_s - 1e-9:
        raise MeasureError(
            f"run too short for the growth ratio: it ends at {t_end:.2f} s, the early window "
            f"ends at {t0_s + early_s:.2f} s and the late window needs the last {late_s} s "
            f"(raise run.end_time_s)"
        )
    t_ns = np.round(np.asarray(t_s) * 1e9).astype(np.int64)
    amplitude = moving_amplitude(np.asarray(lateral_m, dtype=float), t_ns, window_s)
    tol = 1e-9
    early = (t_s >= t0_s + window_s - tol) & (t_s <= t0_s + early_s + tol)
    late = t_s >= t_end - late_s + window_s - tol
    return float(np.nanmax(amplitude[early])), float(np.nanmax(amplitude[late]))


def dominant_frequency_hz(t_s: np.ndarray, values: np.ndarray) -> float | None:
    """Frequency from the upward crossings of values - mean: (crossings - 1) / (t_last -
    t_first), crossing times interpolated linearly (upward ones only: an offset of the mean
    over a non-whole number of periods shifts up and down crossings oppositely, not the
    spacing of either); None with fewer than 2 upward crossings."""
    centred = np.asarray(values, dtype=float) - float(np.mean(values))
    index = np.flatnonzero((centred[:-1] < 0.0) & (centred[1:] >= 0.0))
    if index.size < 2:
        return None
    a, b = centred[index], centred[index + 1]
    times = t_s[index] + (t_s[index + 1] - t_s[index]) * a / (a - b)
    return float((index.size - 1) / (times[-1] - times[0]))


def limit_cycle_death_speed(
    t_s: np.ndarray,
    lateral_m: np.ndarray,
    speed_m_per_s: np.ndarray,
    t0_s: float,
    window_s: float = 0.5,
    fraction: float = DEATH_FRACTION,
    min_cycle_amplitude_m: float = MIN_CYCLE_AMPLITUDE_M,
    min_cycle_duration_s: float = MIN_CYCLE_DURATION_S,
) -> float | None:
    """Speed at which the hunting cycle dies in a slowly decelerating run (module docstring);
    None if there is no cycle after t0 (peak below ``min_cycle_amplitude_m``, or above the
    death threshold for less than ``min_cycle_duration_s``) or it is still alive at the end."""
    t_ns = np.round(np.asarray(t_s) * 1e9).astype(np.int64)
    amplitude = moving_amplitude(np.asarray(lateral_m, dtype=float), t_ns, window_s)
    after = (t_s >= t0_s + window_s) & np.isfinite(amplitude)
    if not np.any(after):
        return None
    indices = np.flatnonzero(after)
    peak = float(np.max(amplitude[indices]))
    if peak < min_cycle_amplitude_m:
        return None
    threshold = fraction * peak
    alive = indices[amplitude[indices] >= threshold]
    last = int(alive[-1])
    if last >= indices[-1]:
        return None
    a, b = amplitude[last], amplitude[last + 1]
    t_cross = t_s[last] + (t_s[last + 1] - t_s[last]) * (a - threshold) / (a - b)
    if t_cross - t_s[alive[0]] < min_cycle_duration_s:
        return None
    return float(np.interp(t_cross - 0.5 * window_s, t_s, speed_m_per_s))


# --- the registered measures ------------------------------------------------------------


def _leading_lateral(run: RunArtifacts) -> tuple[np.ndarray, np.ndarray, int, float]:
    """(t_s, y of the leading wheelset, index of t0, window W) of a run, cached."""
    if "hunting" not in run._cache:
        data = run.run_data()
        if data.wheelset_lateral_displacement is None:
            raise MeasureError(f"bag '{run.bag}' has no wheelset_lateral_displacement")
        if data.distance is None:
            raise MeasureError(f"bag '{run.bag}' has no route distance (vehicle_state)")
        t_s = data.time_s
        lateral = data.wheelset_lateral_displacement[:, LEADING_WHEELSET]
        start = _start_index(data.distance, disturbance_clear_distance_m(run.scenario))
        window = float(run.criteria_set().parameters.hunting_window_s)
        run._cache["hunting"] = (t_s, lateral, start, window)
    return run._cache["hunting"]


def _amplitudes(run: RunArtifacts) -> tuple[float, float]:
    if "hunting_amplitudes" not in run._cache:
        t_s, lateral, start, window = _leading_lateral(run)
        run._cache["hunting_amplitudes"] = growth_amplitudes(t_s, lateral, t_s[start], window)
    return run._cache["hunting_amplitudes"]


@register_measure("hunting_early_amplitude_m")
def hunting_early_amplitude(run: RunArtifacts) -> float:
    return _amplitudes(run)[0]


@register_measure("hunting_late_amplitude_m")
def hunting_late_amplitude(run: RunArtifacts) -> float:
    return _amplitudes(run)[1]


@register_measure("hunting_growth_ratio")
def hunting_growth_ratio(run: RunArtifacts) -> float | None:
    """Late over early amplitude of the leading wheelset (grown: >= GROWTH_THRESHOLD)."""
    early, late = _amplitudes(run)
    if early <= 0.0:  # no response to the kick at all: no ratio
        return None
    return late / early


@register_measure("hunting_late_frequency_hz")
def hunting_late_frequency(run: RunArtifacts) -> float | None:
    t_s, lateral, _, _ = _leading_lateral(run)
    if _amplitudes(run)[1] < MIN_OSCILLATION_M:
        return None
    late = t_s >= t_s[-1] - LATE_S
    return dominant_frequency_hz(t_s[late], lateral[late])


@register_measure("hunting_peak_amplitude_m")
def hunting_peak_amplitude(run: RunArtifacts) -> float:
    t_s, lateral, start, window = _leading_lateral(run)
    t_ns = np.round(t_s * 1e9).astype(np.int64)
    amplitude = moving_amplitude(lateral, t_ns, window)
    return float(np.nanmax(amplitude[t_s >= t_s[start] + window - 1e-9]))


@register_measure("saddle_node_speed_m_per_s")
def saddle_node_speed(run: RunArtifacts) -> float | None:
    t_s, lateral, start, window = _leading_lateral(run)
    speed = run.run_data().speed
    if speed is None:
        raise MeasureError(f"bag '{run.bag}' has no speed (vehicle_state)")
    return limit_cycle_death_speed(t_s, lateral, speed, t_s[start], window)
