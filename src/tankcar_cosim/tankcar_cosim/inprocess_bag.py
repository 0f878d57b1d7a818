"""Write an in-process run into the same bag a ROS run gives. ROS code (QoS metadata).

Records are checked (:func:`tankcar_cosim.messages.check_record`; the in-process runner
hands the records it checked itself, or built, to :meth:`BagSink.write_checked`, so each
record is checked once) and encoded with
:mod:`tankcar_cosim.record_cdr`, the encoder the participant nodes publish with; it is
byte-identical to ``rclpy.serialization.serialize_message`` with the alignment padding
zeroed (tested for every type), so every payload equals the ROS run's (tested on the
oscillator).

The visual channel (:mod:`tankcar_cosim.visual.channel`) and the log-time epoch
(:mod:`tankcar_cosim.log_epoch`) are the recorder's: the same classes, fed with the same
bytes (the encoded records), completed at each StepCommand (everything of the steps before
it is then written), so the visual payloads equal the ROS run's.
"""

from __future__ import annotations

from typing import Any

from tankcar_cosim.bag.writer import BagWriter, log_time_from_record
from tankcar_cosim.log_epoch import SIM, EpochWriter
from tankcar_cosim.messages import check_record
from tankcar_cosim.qos import bag_qos_for
from tankcar_cosim.record_cdr import record_encoder
from tankcar_cosim.visual.channel import DEFAULT_RATE_HZ, visual_channel_for, visual_channel_id

STEP_COMMAND_TYPE = "tankcar_msgs/msg/StepCommand"
RUN_INFO_TYPE = "tankcar_msgs/msg/RunInfo"


class BagSink:
    """Sink of :class:`tankcar_cosim.inprocess.InProcessRunner` that writes a bag."""

    def __init__(
        self,
        writer: BagWriter,
        *,
        visual_rate_hz: float = DEFAULT_RATE_HZ,
        log_time_epoch: str = SIM,
    ):
        self.writer = writer
        self._macro_step_ns = 0
        self._channels: dict[str, int] = {}  # topic -> bag channel id
        self._encoders: dict[int, Any] = {}  # channel id -> record_cdr encoder
        self.epoch = EpochWriter(writer.write_channel, log_time_epoch)
        self.visual = visual_channel_for(writer, visual_rate_hz)  # None: off

    def write(self, topic: str, record: Any, latched: bool) -> None:
        check_record(record, topic)
        self.write_checked(topic, record, latched)

    def write_checked(self, topic: str, record: Any, latched: bool) -> None:
        """:meth:`write` of a record that passed :func:`check_record` already."""
        channel = self._channels.get(topic)
        if channel is None:
            channel = self._channels[topic] = self._add_topic(topic, record.ROS_TYPE)
        data = self._encoders[channel].encode(record)
        type_name = record.ROS_TYPE
        if type_name == STEP_COMMAND_TYPE:
            self._macro_step_ns = int(record.dt_ns)
        log_time = log_time_from_record(record, self._macro_step_ns)
        if type_name == RUN_INFO_TYPE:
            self.epoch.start(record.start_wall_time_ns)
        self.epoch.write(channel, data, log_time)
        if self.visual is not None:
            if type_name == STEP_COMMAND_TYPE:
                self._visual_complete(record)
            else:
                self.visual.take(topic, data, getattr(record, "step", None))

    def _add_topic(self, topic: str, type_name: str) -> int:
        if not self.writer.has_topic(topic):
            self.writer.add_installed_topic(topic, type_name, bag_qos_for(topic))
        channel = self.writer.channel_id(topic)
        self._encoders[channel] = record_encoder(type_name)
        return channel

    def _visual_complete(self, command) -> None:
        """A command for step k (or END/ABORT at k): every message of the steps < k is in."""
        self.visual.macro_step_ns = self._macro_step_ns
        if command.phase != command.PHASE_INITIALIZE:
            self.visual.complete(int(command.step) - 1, self._write_visual, self.epoch.offset_ns)

    def _write_visual(self, topic: str, data: bytes, t_ns: int) -> None:
        self.epoch.write(visual_channel_id(self.writer, topic), data, t_ns)

    def close(self) -> None:
        """Write what the epoch still holds (no RunInfo came); the caller closes the writer."""
        self.epoch.flush()
