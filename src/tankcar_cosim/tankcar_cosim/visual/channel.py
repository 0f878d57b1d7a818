"""The visual channel of a bag, fed with the run's data messages as CDR. No ROS import.

One object per bag, used in the same way by the recorder (bytes as received) and by the
in-process runner's bag sink (bytes as encoded), so the two bags carry the same visual
payloads (tested):

- :meth:`VisualChannel.take` every message of the input topics (TrackInput, VehicleState,
  WheelRailContacts, SloshWrench: kept by step index until used; CargoProperties, whose
  free-surface table it reads once, and RunInfo, whose scenario gives the route: latched);
- :meth:`VisualChannel.complete` when every message of the steps up to k is in (the
  recorder's complete step; in-process: the next StepCommand): the car body's world pose is
  integrated over every step up to k (TrackInput of each), and for each step index j <= k on
  the frame grid (j a multiple of ``every_steps``) one frame is built
  (:func:`tankcar_cosim.visual.scene.build_frame`) from the records of index j.

Route: with the first frame the channel writes the rails of the whole route once on
``/tankcar/visual/route`` (transient local in the bag's QoS metadata, so that a player
hands it to a late subscriber; Foxglove keeps the markers, lifetime 0, for the whole
run). The centre line comes from the ``tankcar_cosim.route_centre_line`` entry points
(tankcar_track's: ``tankcar_track.route_centre_line.centre_line``) applied to
RunInfo.scenario_yaml, in the world frame whose origin is the car body point's first
route distance; then the frames carry no rails of their own. Without a provider, or for
a scenario without ``track.route``, each frame draws the rails around the car instead.

Frame grid: ``every_steps = max(1, round(1 / (rate_hz * dt)))`` macro steps, so 25 Hz at
the 2 ms default step is every 20th step (40 ms); 0 Hz turns the channel off (nothing is
added to the bag). Stamps and log times: ``t_j + epoch_offset_ns``
(:mod:`tankcar_cosim.log_epoch`): the caller adds the epoch to the log time it writes;
frames wait while the epoch is unknown. A frame needs the TrackInput of its step; parts whose
topic the run lacks are left out (no vehicle: only the rails).
"""

from __future__ import annotations

import functools
import struct
from collections.abc import Callable
from importlib.metadata import entry_points

from tankcar_cosim.bag.writer import BagWriter, qos_profile
from tankcar_cosim.data_header import header_end, read_data_header
from tankcar_cosim.record_cdr import record_decoder
from tankcar_cosim.topics import (
    CARGO_PROPERTIES_TOPIC,
    RUN_INFO_TOPIC,
    SLOSH_WRENCH_TOPIC,
    TRACK_INPUT_TOPIC,
    VEHICLE_STATE_TOPIC,
    WHEEL_RAIL_TOPIC,
)
from tankcar_cosim.visual.free_surface import FreeSurfaceError, surface_table
from tankcar_cosim.visual.geometry import CAR_BODY_POINT, RouteTracker
from tankcar_cosim.visual.scene import (
    LATCHED_VISUAL_TOPICS,
    ROUTE_TOPIC,
    VISUAL_TOPICS,
    StepRecords,
    build_frame,
    route_markers,
)

DEFAULT_RATE_HZ = 25.0
STEPPED_INPUTS = {
    TRACK_INPUT_TOPIC: "tankcar_msgs/msg/TrackInput",
    VEHICLE_STATE_TOPIC: "tankcar_msgs/msg/VehicleState",
    WHEEL_RAIL_TOPIC: "tankcar_msgs/msg/WheelRailContacts",
    SLOSH_WRENCH_TOPIC: "tankcar_msgs/msg/SloshWrench",
}
INPUT_TOPICS = frozenset(STEPPED_INPUTS) | {CARGO_PROPERTIES_TOPIC, RUN_INFO_TOPIC}
ROUTE_ENTRY_POINTS = "tankcar_cosim.route_centre_line"

# TrackInput after its data header (run_id, sender, step, t_ns; data_header): distance,
# speed, acceleration (8 bytes each), end_of_route (bool, padded to 32), s[5] at 32,
# curvature[5] at 72: the car body point's at 72 + 32 (the header ends 8-aligned)
_TRACK_DISTANCE = struct.Struct("<d")
_TRACK_DISTANCE_AFTER_HEADER = 0
_TRACK_CURVATURE_AFTER_HEADER = 72 + 8 * CAR_BODY_POINT


class VisualConfigurationError(ValueError):
    """A visual-channel option is out of range (the message names it)."""


def every_steps(rate_hz: float, macro_step_ns: int) -> int:
    """Macro steps between two frames at ``rate_hz`` (at least 1)."""
    return max(1, round(1e9 / (rate_hz * macro_step_ns)))


def check_rate(rate_hz) -> float:
    if isinstance(rate_hz, bool) or not isinstance(rate_hz, int | float) or not rate_hz >= 0:
        raise VisualConfigurationError(
            f"visual_rate_hz must be a number >= 0 (0: no visual channel), got {rate_hz!r}"
        )
    return float(rate_hz)


@functools.cache
def route_centre_line_functions() -> tuple[Callable[[str, float], dict | None], ...]:
    """The ``tankcar_cosim.route_centre_line`` entry points, loaded, by name (once per
    process). Loading imports the track package (about 1.7 s in a recorder that has not
    imported it), so the channel calls this when RunInfo comes, before the first step,
    not on the stepping path at the first frame."""
    return tuple(
        entry.load()
        for entry in sorted(entry_points(group=ROUTE_ENTRY_POINTS), key=lambda e: e.name)
    )


def route_centre_line(scenario_yaml: str, origin_distance: float) -> dict | None:
    """The route's centre line in the channel's world frame from the first
    ``tankcar_cosim.route_centre_line`` entry point (by name) that knows the scenario, or
    None (module docstring)."""
    for function in route_centre_line_functions():
        line = function(scenario_yaml, origin_distance)
        if line is not None:
            return line
    return None


class VisualChannel:
    """Builds the visual topics of one bag (module docstring)."""

    def __init__(self, rate_hz: float = DEFAULT_RATE_HZ):
        self.rate_hz = check_rate(rate_hz)
        self.macro_step_ns = 0
        self._pending: dict[str, dict[int, bytes]] = {topic: {} for topic in STEPPED_INPUTS}
        self._seen: set[str] = set()
        self._cargo = None
        self._surface_table = None
        self._scenario_yaml: str | None = None
        self._route = RouteTracker()
        self._origin_distance: float | None = None
        self._route_written = False
        self.route_drawn = False  # the whole route's rails are on ROUTE_TOPIC
        #: why the free surface or the route is drawn in a simpler form (shown in the label)
        self.notes: list[str] = []
        self._next = 0  # first step index not yet completed
        self.frames = 0

    @property
    def enabled(self) -> bool:
        return self.rate_hz > 0

    def topics(self) -> dict[str, str]:
        """{topic: type} of the visual topics (empty when the channel is off)."""
        if not self.enabled:
            return {}
        return {topic: spec[0] for topic, spec in (VISUAL_TOPICS | LATCHED_VISUAL_TOPICS).items()}

    def take(self, topic: str, data: bytes, step: int | None = None) -> None:
        """A message of an input topic (others are ignored). ``step``: the index of a
        stepped sample, when the caller knows it (the recorder read its header, the
        in-process sink encoded it); None: read from the bytes."""
        pending = self._pending.get(topic)
        if pending is not None:
            self._seen.add(topic)
            pending[read_data_header(data).step if step is None else step] = data
        elif topic == CARGO_PROPERTIES_TOPIC:
            self._cargo = record_decoder("tankcar_msgs/msg/CargoProperties").decode(data)
            try:
                self._surface_table = surface_table(
                    self._cargo.surface_point_y, self._cargo.surface_mode_shape
                )
            except FreeSurfaceError as error:  # drawn as the chord, and said so
                self._surface_table = None
                self.notes.append(f"free surface drawn as the chord: {error}")
        elif topic == RUN_INFO_TOPIC and self._scenario_yaml is None:
            self._scenario_yaml = (
                record_decoder("tankcar_msgs/msg/RunInfo").decode(data).scenario_yaml
            )
            if self._scenario_yaml and self.enabled:
                route_centre_line_functions()  # the imports now, not at the first frame

    def complete(
        self, step: int, write: Callable[[str, bytes, int], None], epoch_offset_ns: int | None
    ) -> None:
        """Every message of the steps up to ``step`` is in: ``write(topic, payload, t_ns)``
        (simulated time; the caller adds the epoch) the frames of those steps, their
        headers stamped ``t_ns + epoch_offset_ns``. Nothing yet while the offset is unknown
        (None: RunInfo has not come) or the macro step is (module docstring)."""
        if step < self._next or not self.enabled or self.macro_step_ns <= 0:
            return
        if epoch_offset_ns is None:
            return
        every = every_steps(self.rate_hz, self.macro_step_ns)
        tracks = self._pending[TRACK_INPUT_TOPIC]
        for index in range(self._next, step + 1):
            data = tracks.get(index)
            if data is None:
                continue
            end = header_end(data)  # a sample taken (and so read) before
            distance = _TRACK_DISTANCE.unpack_from(data, end + _TRACK_DISTANCE_AFTER_HEADER)[0]
            if self._origin_distance is None:
                self._origin_distance = distance
            pose = self._route.advance(
                distance,
                _TRACK_DISTANCE.unpack_from(data, end + _TRACK_CURVATURE_AFTER_HEADER)[0],
            )
            if index % every == 0:
                if not self._route_written:
                    self._write_route(data, write, epoch_offset_ns)
                self._frame(index, pose, write, epoch_offset_ns)
        self._next = step + 1
        for topic, pending in self._pending.items():
            done = [i for i in pending if i <= step]
            if topic == SLOSH_WRENCH_TOPIC and done:
                done.remove(max(done))  # held by the next frames (a cargo coupled coarser)
            for index in done:
                del pending[index]

    def _write_route(self, track_data: bytes, write, epoch_offset_ns: int) -> None:
        """The whole route's rails, once, at the first frame's time (module docstring)."""
        self._route_written = True
        line = None
        if self._scenario_yaml:
            try:
                line = route_centre_line(self._scenario_yaml, self._origin_distance)
            except ValueError as error:  # the track refuses the same scenario
                self.notes.append(f"route not drawn: {error}")
        if line is None:
            return
        t_ns = int(record_decoder(STEPPED_INPUTS[TRACK_INPUT_TOPIC]).decode(track_data).t_ns)
        write(ROUTE_TOPIC, route_markers(line, t_ns + epoch_offset_ns), t_ns)
        self.route_drawn = True

    def _record(self, topic: str, index: int):
        if topic not in self._seen:
            return None
        pending = self._pending[topic]
        data = pending.get(index)
        if data is None and topic == SLOSH_WRENCH_TOPIC:
            # a cargo coupled every N macro steps (multirate): the wrench the vehicle holds
            held = [i for i in pending if i <= index]
            data = pending[max(held)] if held else None
        return None if data is None else record_decoder(STEPPED_INPUTS[topic]).decode(data)

    def _frame(self, index: int, pose, write, epoch_offset_ns: int) -> None:
        track = self._record(TRACK_INPUT_TOPIC, index)
        records = StepRecords(
            track_input=track,
            vehicle_state=self._record(VEHICLE_STATE_TOPIC, index),
            wheel_rail=self._record(WHEEL_RAIL_TOPIC, index),
            slosh_wrench=self._record(SLOSH_WRENCH_TOPIC, index),
            cargo=self._cargo,
            surface_table=self._surface_table,
            local_rails=not self.route_drawn,
            note="; ".join(self.notes),
        )
        t_ns = int(track.t_ns)
        for topic, payload in build_frame(records, pose, t_ns + epoch_offset_ns):
            write(topic, payload, t_ns)
        self.frames += 1


def visual_channel_for(writer: BagWriter, rate_hz: float) -> VisualChannel | None:
    """A channel for the bag of ``writer``, or None when ``rate_hz`` is 0 (off). Its topics
    are added to the bag with the first frame (:func:`visual_channel_id`), so a run that
    draws nothing (no vehicle, e.g. the oscillator) has no empty visual topics."""
    channel = VisualChannel(rate_hz)
    if not channel.enabled:
        return None
    return channel


def visual_channel_id(writer: BagWriter, topic: str) -> int:
    """The bag channel of visual ``topic``; added on first use, its schema from the
    installed message packages."""
    if not writer.has_topic(topic):
        latched = topic in LATCHED_VISUAL_TOPICS
        type_name = (LATCHED_VISUAL_TOPICS if latched else VISUAL_TOPICS)[topic][0]
        # not published over DDS: the profile a plain rosbag2 writer would note
        durability = "transient_local" if latched else "volatile"
        profile = qos_profile("reliable", durability, "keep_last", 1 if latched else 100)
        writer.add_installed_topic(topic, type_name, [profile])
    return writer.channel_id(topic)
