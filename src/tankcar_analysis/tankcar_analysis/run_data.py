"""The time series of one run that the running-safety measures need, aligned by step index.

`load_run` reads them from a bag (topics of SPEC 4.2); `RunData` can also be built from plain
arrays (a sweep that runs in-process, a unit test). Either way `RunData.validate` refuses NaN,
non-positive static wheel loads, non-increasing time and decreasing distance, naming the field.

Alignment: the wheel-rail topic is the base (one row per step k). Distance and speed of the
car body reference point (SPEC 4.2) come from ``/tankcar/track_input`` wherever it has the
step, else from ``/tankcar/vehicle_state`` (same point). Why the track first: TrackInput(k)
is the speed programme at t_k, exact, while VehicleState(0) is published at INITIALIZE,
before TrackInput(0) has placed the vehicle on the route: it carries distance 0 and speed 0
(the vehicle's track frame is at rest at 0 until its first TrackInput), which drew a false
segment from 0 m and made the speed range start at 0. VehicleState fills the steps the track
did not publish (the last step of a run). Steps that neither source has are dropped from the
base; ``notes`` says how many. Optional series (car body roll and lateral displacement,
lateral slosh force) are taken where their topic covers every base step, else left out with a
note. A cargo coupled every N macro steps (multirate, docs/cosim.md) publishes SloshWrench at
every N-th step only: its series are aligned by zero-order hold (each base step takes the
newest wrench at or before it: the cargo's own samples, never an interpolation; the vehicle
applied their linear extrapolation, tankcar_vehicle.participant.extrapolated_wrench).
``run_end`` says whether the run ended normally, was aborted or was cut short (run_end.py); a
run that did not end normally gets that as its first note.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tankcar_cosim.topics import (
    CARGO_PROPERTIES_TOPIC,
    RUN_INFO_TOPIC,
    SLOSH_WRENCH_TOPIC,
    STEP_TOPIC,
    TANK_MOTION_TOPIC,
    TRACK_INPUT_TOPIC,
    VEHICLE_STATE_TOPIC,
    WHEEL_RAIL_TOPIC,
)

from .bag_series import TopicSeries, read_series
from .errors import BagError, RunDataError
from .run_end import STEP_COMMAND_FIELDS, RunEnd, run_end_of_bag

#: TrackInput.POINT_COUNT: wheelsets 1..4 (front to rear), then the car body point.
ROUTE_POINT_COUNT = 5

WHEEL_NAMES = ("w1l", "w1r", "w2l", "w2r", "w3l", "w3r", "w4l", "w4r")
WHEEL_COUNT = 8
WHEELSET_COUNT = 4

_WHEEL_RAIL_FIELDS = (
    "lateral_force",
    "vertical_force",
    "static_vertical_force",
    "contact_angle",
    "flange_contact",
    "wheelset_lateral_displacement",
    "angle_of_attack",
)
_RUN_INFO_FIELDS = ("run_id", "scenario_name", "macro_step_ns", "seed", "end_time_ns")
_CARGO_FIELDS = (
    "model",
    "fill_ratio",
    "density",
    "total_mass",
    "rigid_mass",
    "rigid_center_of_mass",
    "rigid_inertia",
    "wrench_convention",
    "radius",
    "length",
)
TANK_MOTION_COLUMNS = 13  # liquid_force.TANK_MOTION_FIELDS
SLOSH_WRENCH_COLUMNS = 6  # liquid_force.SLOSH_WRENCH_FIELDS


@dataclass
class RunData:
    """Aligned series of one run; SI units, track frame (SPEC 1), wheel order w1l..w4r.

    Wheel arrays have shape (n, 8), wheelset arrays (n, 4), the rest (n,). Optional series are
    None when the run did not record them.
    """

    t_ns: np.ndarray  # int64 simulated time [ns]
    lateral_force: np.ndarray  # Y, rail on wheel, positive left [N]
    vertical_force: np.ndarray  # Q, positive up [N]
    static_vertical_force: np.ndarray  # Q0 [N]
    contact_angle: np.ndarray  # governing contact, positive on the flange side [rad]
    flange_contact: np.ndarray  # bool
    step: np.ndarray | None = None  # int64 step index k
    wheelset_lateral_displacement: np.ndarray | None = None  # [m]
    angle_of_attack: np.ndarray | None = None  # [rad]
    distance: np.ndarray | None = None  # route distance of the car body reference point [m]
    speed: np.ndarray | None = None  # [m/s]
    car_body_roll: np.ndarray | None = None  # relative to the track plane [rad]
    car_body_lateral_displacement: np.ndarray | None = None  # relative to the centre line [m]
    slosh_lateral_force: np.ndarray | None = None  # SloshWrench.force_y at O, tank frame [N]
    # The route under the car as TrackInput gave it, one row per TrackInput (not aligned to
    # the samples; for plots): the car body point's distance (m,) [m], and the curvature
    # [1/m] and cant [m] (right rail over left, SPEC 1) under the five TrackInput points
    # (m, 5): wheelsets 1..4, car body point.
    route_distance: np.ndarray | None = None
    route_curvature: np.ndarray | None = None
    route_cant: np.ndarray | None = None
    # SloshWrench force_x..moment_z (n, 6) and TankMotion (n, 13, liquid_force.TANK_MOTION_FIELDS)
    slosh_wrench: np.ndarray | None = None
    tank_motion: np.ndarray | None = None
    macro_step_ns: int | None = None
    run_info: dict = field(default_factory=dict)
    cargo: dict = field(default_factory=dict)
    source: str = ""
    notes: list[str] = field(default_factory=list)
    run_end: RunEnd | None = None  # how the recorded run ended (None: not from a bag)

    def __post_init__(self) -> None:
        self.t_ns = np.asarray(self.t_ns, dtype=np.int64)
        for name in ("lateral_force", "vertical_force", "static_vertical_force", "contact_angle"):
            setattr(self, name, np.asarray(getattr(self, name), dtype=float))
        self.flange_contact = np.asarray(self.flange_contact, dtype=bool)
        for name in _OPTIONAL_FLOAT_SERIES:
            value = getattr(self, name)
            if value is not None:
                setattr(self, name, np.asarray(value, dtype=float))
        if self.step is None:
            self.step = np.arange(self.t_ns.size, dtype=np.int64)
        self.step = np.asarray(self.step, dtype=np.int64)
        self.validate()

    @property
    def sample_count(self) -> int:
        return int(self.t_ns.size)

    @property
    def time_s(self) -> np.ndarray:
        return self.t_ns * 1e-9

    @property
    def sample_step_ns(self) -> int:
        """The time one sample stands for: the median spacing of the samples.

        That is the macro step (RunInfo.macro_step_ns) when every step was recorded, and the
        recording interval when a bag keeps only every n-th step; duration windows need the
        latter.
        """
        return int(np.median(np.diff(self.t_ns)))

    def validate(self) -> None:
        """Refuse inconsistent series with an error naming the field (no silent NaN)."""
        n = self.t_ns.size
        if n < 2:
            raise RunDataError(f"{self._where()}: needs at least 2 steps, got {n}")
        if np.any(np.diff(self.t_ns) <= 0):
            index = int(np.flatnonzero(np.diff(self.t_ns) <= 0)[0]) + 1
            raise RunDataError(f"{self._where()}: t_ns does not increase at sample {index}")
        for name, columns in (
            ("lateral_force", WHEEL_COUNT),
            ("vertical_force", WHEEL_COUNT),
            ("static_vertical_force", WHEEL_COUNT),
            ("contact_angle", WHEEL_COUNT),
            ("flange_contact", WHEEL_COUNT),
            ("wheelset_lateral_displacement", WHEELSET_COUNT),
            ("angle_of_attack", WHEELSET_COUNT),
            ("slosh_wrench", SLOSH_WRENCH_COLUMNS),
            ("tank_motion", TANK_MOTION_COLUMNS),
        ):
            value = getattr(self, name)
            if value is None:
                continue
            if value.shape != (n, columns):
                raise RunDataError(
                    f"{self._where()}: field '{name}' has shape {value.shape}, want ({n}, "
                    f"{columns})"
                )
            self._check_finite(name, value)
        for name in _OPTIONAL_SCALAR_SERIES:
            value = getattr(self, name)
            if value is None:
                continue
            if value.shape != (n,):
                raise RunDataError(
                    f"{self._where()}: field '{name}' has shape {value.shape}, want ({n},)"
                )
            self._check_finite(name, value)
        bad = self.static_vertical_force <= 0.0
        if np.any(bad):
            row, wheel = (int(i) for i in np.argwhere(bad)[0])
            raise RunDataError(
                f"{self._where()}: static_vertical_force (Q0) of wheel {WHEEL_NAMES[wheel]} is "
                f"{self.static_vertical_force[row, wheel]!r} N at sample {row}; it must be > 0"
            )
        route = [getattr(self, name) for name in _ROUTE_SERIES]
        if any(value is not None for value in route):
            if any(value is None for value in route):
                raise RunDataError(
                    f"{self._where()}: {', '.join(_ROUTE_SERIES)} must be given together"
                )
            m = route[0].shape[0] if route[0].ndim == 1 else -1
            if any(value.shape != (m, ROUTE_POINT_COUNT) for value in route[1:]) or m < 0:
                raise RunDataError(
                    f"{self._where()}: route_distance must have shape (m,) and route_curvature, "
                    f"route_cant (m, {ROUTE_POINT_COUNT}); got "
                    f"{[value.shape for value in route]}"
                )
            for name, value in zip(_ROUTE_SERIES, route, strict=True):
                self._check_finite(name, value)
        if self.distance is not None and np.any(np.diff(self.distance) < 0):
            index = int(np.flatnonzero(np.diff(self.distance) < 0)[0]) + 1
            raise RunDataError(
                f"{self._where()}: distance decreases at sample {index} (the distance windows "
                "need a vehicle that does not reverse)"
            )

    def _check_finite(self, name: str, value: np.ndarray) -> None:
        if value.dtype == bool:
            return
        bad = ~np.isfinite(value)
        if np.any(bad):
            index = np.argwhere(bad)[0]
            raise RunDataError(
                f"{self._where()}: field '{name}' is not finite ({value[tuple(index)]!r}) at "
                f"sample {int(index[0])}"
            )

    def _where(self) -> str:
        return f"run '{self.source}'" if self.source else "run data"


_OPTIONAL_SCALAR_SERIES = (
    "distance",
    "speed",
    "car_body_roll",
    "car_body_lateral_displacement",
    "slosh_lateral_force",
)
_ROUTE_SERIES = ("route_distance", "route_curvature", "route_cant")
_OPTIONAL_FLOAT_SERIES = (
    *_ROUTE_SERIES,
    "wheelset_lateral_displacement",
    "angle_of_attack",
    "slosh_wrench",
    "tank_motion",
    *_OPTIONAL_SCALAR_SERIES,
)


def _slosh_wrench_fields() -> tuple[str, ...]:
    from .liquid_force import SLOSH_WRENCH_FIELDS

    return SLOSH_WRENCH_FIELDS


def _tank_motion_fields() -> tuple[str, ...]:
    from .liquid_force import TANK_MOTION_FIELDS

    return TANK_MOTION_FIELDS


def _rows_for_steps(series: TopicSeries, steps: np.ndarray) -> np.ndarray | None:
    """Row of ``series`` for each step, or None if some step is missing."""
    rows = np.searchsorted(series.step, steps)
    rows_clipped = np.minimum(rows, len(series) - 1)
    if np.all(series.step[rows_clipped] == steps):
        return rows_clipped
    return None


def _hold_spacing(series: TopicSeries, steps: np.ndarray) -> int:
    """N when ``series`` holds every N-th of the base ``steps`` (a participant coupled every
    N macro steps, from index 0), else 1."""
    if len(series) < 2 or steps.size < 2:
        return 1
    spacing = np.diff(series.step)
    base = int(np.min(np.diff(steps)))
    if base <= 0 or spacing[0] <= base or np.any(spacing != spacing[0]):
        return 1
    if spacing[0] % base or series.step[0] != steps[0]:
        return 1
    return int(spacing[0])


def _held_rows(series: TopicSeries, steps: np.ndarray, spacing: int) -> np.ndarray | None:
    """Row of ``series`` held at each step (the newest at or before it), or None when a step
    is before the first row or further than ``spacing`` - 1 past the newest."""
    rows = np.searchsorted(series.step, steps, side="right") - 1
    if np.any(rows < 0) or np.any(steps - series.step[np.maximum(rows, 0)] >= spacing):
        return None
    return rows


def load_run(bag_path: str | Path) -> RunData:
    """Read and align the series of one run from a bag (folder or .mcap file)."""
    source = str(bag_path)
    contents = read_series(
        bag_path,
        {
            WHEEL_RAIL_TOPIC: _WHEEL_RAIL_FIELDS,
            VEHICLE_STATE_TOPIC: (
                "distance",
                "speed",
                "car_body_roll",
                "car_body_lateral_displacement",
            ),
            TRACK_INPUT_TOPIC: ("distance", "speed", "curvature", "cant"),
            SLOSH_WRENCH_TOPIC: _slosh_wrench_fields(),
            TANK_MOTION_TOPIC: _tank_motion_fields(),
        },
        latched={RUN_INFO_TOPIC: _RUN_INFO_FIELDS, CARGO_PROPERTIES_TOPIC: _CARGO_FIELDS},
        last={STEP_TOPIC: STEP_COMMAND_FIELDS},
    )
    series = contents.series
    if WHEEL_RAIL_TOPIC not in series:
        cut = f"; truncated: {contents.truncated}" if contents.truncated else ""
        raise BagError(
            f"bag '{source}' has no {WHEEL_RAIL_TOPIC} messages "
            f"(topics: {sorted(contents.topics)}){cut}"
        )
    wheel_rail = series[WHEEL_RAIL_TOPIC]
    notes = [
        f"truncated bag file, read up to its last complete chunk: {t}" for t in contents.truncated
    ]

    steps = wheel_rail.step
    distance_source = next(
        (series[t] for t in (VEHICLE_STATE_TOPIC, TRACK_INPUT_TOPIC) if t in series), None
    )
    if distance_source is not None:
        common = np.isin(steps, distance_source.step)
        if not np.all(common):
            notes.append(
                f"{int(np.count_nonzero(~common))} step(s) of {WHEEL_RAIL_TOPIC} have no "
                f"{distance_source.topic} message and are left out"
            )
            steps = steps[common]
    slosh_spacing = 1
    if SLOSH_WRENCH_TOPIC in series:
        slosh_spacing = _hold_spacing(series[SLOSH_WRENCH_TOPIC], steps)
    if slosh_spacing > 1:
        # a cargo coupled coarser: held; steps after the last hold (a run cut) are left out
        last_held = int(series[SLOSH_WRENCH_TOPIC].step[-1]) + slosh_spacing - 1
        if steps[-1] > last_held:
            notes.append(
                f"the last {int(np.count_nonzero(steps > last_held))} step(s) are past the "
                f"last held {SLOSH_WRENCH_TOPIC} message and are left out"
            )
            steps = steps[steps <= last_held]
    elif SLOSH_WRENCH_TOPIC in series:
        # The cargo node's last wrench may be missing (run cut, or ended after the vehicle's
        # outputs): drop trailing steps rather than the whole slosh series.
        common = np.isin(steps, series[SLOSH_WRENCH_TOPIC].step)
        first_missing = int(np.argmin(common)) if not np.all(common) else steps.size
        if not np.all(common) and not np.any(common[first_missing:]) and first_missing >= 2:
            notes.append(
                f"the last {steps.size - first_missing} step(s) have no {SLOSH_WRENCH_TOPIC} "
                "message and are left out"
            )
            steps = steps[:first_missing]
    if distance_source is None:
        notes.append(
            f"no {VEHICLE_STATE_TOPIC} or {TRACK_INPUT_TOPIC}: no distance, distance windows "
            "are not evaluated"
        )
    base_rows = _rows_for_steps(wheel_rail, steps)

    def rows_of(topic: str) -> np.ndarray | None:
        if topic == SLOSH_WRENCH_TOPIC and slosh_spacing > 1:
            return _held_rows(series[topic], steps, slosh_spacing)
        return _rows_for_steps(series[topic], steps)

    def aligned(topic: str, name: str) -> np.ndarray | None:
        if topic not in series:
            return None
        rows = rows_of(topic)
        if rows is None:
            notes.append(f"{topic} does not cover every step: '{name}' left out")
            return None
        return series[topic].field(name)[rows].astype(float)

    def aligned_columns(topic: str, names: tuple[str, ...], label: str) -> np.ndarray | None:
        if topic not in series:
            return None
        rows = rows_of(topic)
        if rows is None:
            notes.append(f"{topic} does not cover every step: '{label}' left out")
            return None
        return np.column_stack([series[topic].field(n)[rows].astype(float) for n in names])

    distance = speed = None
    if distance_source is not None:
        distance = aligned(distance_source.topic, "distance")
        speed = aligned(distance_source.topic, "speed")
    route_distance = route_curvature = route_cant = None
    if TRACK_INPUT_TOPIC in series:
        track = series[TRACK_INPUT_TOPIC]
        if distance is not None and distance_source.topic != TRACK_INPUT_TOPIC:
            # The track's position wherever it has the step (module docstring: VehicleState(0)
            # is published before the vehicle is placed on the route).
            rows = np.minimum(np.searchsorted(track.step, steps), len(track) - 1)
            covered = track.step[rows] == steps
            distance[covered] = track.field("distance")[rows[covered]]
            speed[covered] = track.field("speed")[rows[covered]]
        route_distance = track.field("distance").astype(float)
        route_curvature = track.field("curvature").astype(float)
        route_cant = track.field("cant").astype(float)

    run_info = contents.latched.get(RUN_INFO_TOPIC, {})
    cargo = contents.latched.get(CARGO_PROPERTIES_TOPIC, {})
    macro_step_ns = int(run_info.get("macro_step_ns") or 0) or None
    spacing_ns = int(np.median(np.diff(wheel_rail.t_ns))) if len(wheel_rail) > 1 else 0
    if macro_step_ns and spacing_ns and spacing_ns != macro_step_ns:
        notes.append(
            f"samples are {spacing_ns} ns apart but the macro step is {macro_step_ns} ns: the "
            "bag does not hold every step; durations use the sample spacing"
        )

    def wheel_field(name: str) -> np.ndarray:
        return wheel_rail.field(name)[base_rows]

    run_end = run_end_of_bag(
        has_step_topic=STEP_TOPIC in contents.topics,
        last_command=contents.last.get(STEP_TOPIC),
        truncated=contents.truncated,
        custom_data=contents.custom_data,
        end_time_ns=int(run_info.get("end_time_ns") or 0) or None,
        last_step=int(steps[-1]) if steps.size else None,
        last_t_ns=int(wheel_rail.t_ns[base_rows][-1]) if steps.size else None,
    )
    if run_end.incomplete:
        notes.insert(0, run_end.describe())

    return RunData(
        t_ns=wheel_rail.t_ns[base_rows],
        step=steps,
        lateral_force=wheel_field("lateral_force"),
        vertical_force=wheel_field("vertical_force"),
        static_vertical_force=wheel_field("static_vertical_force"),
        contact_angle=wheel_field("contact_angle"),
        flange_contact=wheel_field("flange_contact"),
        wheelset_lateral_displacement=wheel_field("wheelset_lateral_displacement"),
        angle_of_attack=wheel_field("angle_of_attack"),
        distance=distance,
        speed=speed,
        car_body_roll=aligned(VEHICLE_STATE_TOPIC, "car_body_roll"),
        car_body_lateral_displacement=aligned(VEHICLE_STATE_TOPIC, "car_body_lateral_displacement"),
        slosh_lateral_force=aligned(SLOSH_WRENCH_TOPIC, "force_y"),
        route_distance=route_distance,
        route_curvature=route_curvature,
        route_cant=route_cant,
        slosh_wrench=aligned_columns(SLOSH_WRENCH_TOPIC, _slosh_wrench_fields(), "slosh_wrench"),
        tank_motion=aligned_columns(TANK_MOTION_TOPIC, _tank_motion_fields(), "tank_motion"),
        macro_step_ns=macro_step_ns,
        run_info=run_info,
        cargo=cargo,
        source=source,
        notes=notes,
        run_end=run_end,
    )
