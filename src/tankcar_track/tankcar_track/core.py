"""The track participant core: one TrackInput record per lockstep step (SPEC 4.1, 4.3).

The core is what the ROS node ``track_node`` wraps. It has no ROS dependency.
Everything follows from the time of the step: the programme gives the distance
travelled and the speed at t_k, the car geometry the five points, the route and
the irregularities what the rails do there. So a step's output depends only on
(k, t_k): deterministic, free of drift, and independent of the macro step.

    x_body(t) = start_distance + s_programme(t - t0),   s_i = x_body + offset_i
    rate of any track quantity q at point i:  dq/dt = v(t) dq/ds (s_i)

``end_of_route`` is true from the first step at which the car body reference point
has reached the end of the route, or the programme has ended.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from .irregularities.base import total_irregularity
from .scenario import TrackConfig, load_scenario, scenario_from_dict, track_config_from_dict
from .track_input import TrackInput

NS_PER_S = 1_000_000_000


class StepOrderError(ValueError):
    """do_step was called with a step index or time that does not follow the last one."""


class TrackCore:
    """Track participant: ``initialize(t0_ns)`` then ``do_step(k, t_ns, dt_ns, inputs)``."""

    #: The track node needs no inputs from the other participants.
    INPUTS: tuple[str, ...] = ()

    def __init__(self, config: TrackConfig):
        self.config = config
        self.route = config.route
        self.programme = config.programme
        self.point_offsets = config.car.point_offsets
        self._t0_ns: int | None = None
        self._last_step: int | None = None

    @classmethod
    def from_dict(
        cls,
        track: dict[str, Any],
        *,
        seed: int | None = None,
        base_dir: Path | None = None,
        source: str = "<dict>",
    ) -> TrackCore:
        """Build from the plain ``track:`` mapping of a scenario (as read from YAML)."""
        return cls(track_config_from_dict(track, seed=seed, base_dir=base_dir, source=source))

    @classmethod
    def from_scenario(
        cls, scenario: dict[str, Any], *, source: str = "<dict>", base_dir: Path | None = None
    ) -> TrackCore:
        """Build from a whole scenario mapping (format 1); takes ``track:`` and ``run.seed``."""
        return cls(scenario_from_dict(scenario, source=source, base_dir=base_dir).track)

    @classmethod
    def from_scenario_file(cls, path: str | Path) -> TrackCore:
        """Build from a scenario file (or the name of a shipped scenario)."""
        return cls(load_scenario(path).track)

    # -- participant interface ------------------------------------------------------
    def initialize(self, t0_ns: int) -> TrackInput:
        """Start the run at t0 (the programme's time zero); returns TrackInput(0)."""
        self._t0_ns = int(t0_ns)
        self._last_step = 0
        return self.evaluate(0, self._t0_ns)

    def do_step(self, k: int, t_ns: int, dt_ns: int, inputs: Any = None) -> TrackInput:
        """TrackInput(k) at t_k = t_ns. ``dt_ns`` and ``inputs`` are not needed by the track.

        Steps must come in order (k = last + 1, or a repeat of the last step).
        """
        if self._t0_ns is None:
            raise StepOrderError("do_step before initialize")
        if k not in (self._last_step, self._last_step + 1):
            raise StepOrderError(f"step {k} does not follow step {self._last_step}")
        if t_ns < self._t0_ns:
            raise StepOrderError(f"t_ns {t_ns} is before t0 {self._t0_ns}")
        self._last_step = k
        return self.evaluate(k, t_ns)

    # -- the physics ------------------------------------------------------------------
    def body_distance(self, t_ns: int) -> float:
        """Route distance of the car body reference point at t [m]."""
        t0 = self._t0_ns or 0
        return self.config.start_distance + self.programme.state((t_ns - t0) / NS_PER_S).distance

    def evaluate(self, k: int, t_ns: int) -> TrackInput:
        """TrackInput at step k, time t_ns (pure: no state changes)."""
        t0 = self._t0_ns or 0
        elapsed = (t_ns - t0) / NS_PER_S
        state = self.programme.state(elapsed)
        body = self.config.start_distance + state.distance
        s = body + self.point_offsets
        curvature, curvature_derivative, cant, cant_derivative = self.route.curvature_and_cant(s)
        rails = total_irregularity(self.config.irregularities, s)
        v = state.speed
        rates = v * rails.slopes  # the four rails' rates in one product (rows: components)
        end_time = self.programme.end_time
        # 1 ns of slack: t_ns / 1e9 of the last step may round just below end_time.
        programme_over = end_time is not None and elapsed >= end_time - 0.5 / NS_PER_S
        end_of_route = bool(body >= self.route.length or programme_over)
        return TrackInput(
            step=int(k),
            t_ns=int(t_ns),
            distance=float(body),
            speed=float(v),
            acceleration=float(state.acceleration),
            end_of_route=end_of_route,
            s=s,
            curvature=curvature,
            curvature_rate=v * curvature_derivative,
            cant=cant,
            cant_rate=v * cant_derivative,
            lateral_irregularity_left=rails.values[0],
            lateral_irregularity_right=rails.values[1],
            vertical_irregularity_left=rails.values[2],
            vertical_irregularity_right=rails.values[3],
            lateral_irregularity_rate_left=rates[0],
            lateral_irregularity_rate_right=rates[1],
            vertical_irregularity_rate_left=rates[2],
            vertical_irregularity_rate_right=rates[3],
        )

    def end_time_estimate(self) -> float | None:
        """Time [s] at which the body reaches the end of the route or the programme ends."""
        remaining = self.route.length - self.config.start_distance
        programme = self.programme
        end_time = programme.end_time
        # bisection on the monotone distance(t): the programme never runs backwards
        upper = end_time if end_time is not None else None
        if upper is None:
            final_speed = float(programme.speeds[-1])
            if final_speed <= 0.0:
                return None
            upper = float(programme.times[-1]) + remaining / final_speed + 1.0
        if programme.state(upper).distance < remaining:
            return end_time
        lower = 0.0
        for _ in range(80):
            middle = 0.5 * (lower + upper)
            if programme.state(middle).distance >= remaining:
                upper = middle
            else:
                lower = middle
        return upper


def scenario_track_core(path: str | Path) -> TrackCore:
    """Convenience: the core of a scenario file."""
    return TrackCore.from_scenario_file(path)


__all__ = ["StepOrderError", "TrackCore", "TrackInput", "scenario_track_core"]
