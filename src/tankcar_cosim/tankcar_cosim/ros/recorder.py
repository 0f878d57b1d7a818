"""The recorder node: every /tankcar topic and /clock into a rosbag2-compatible MCAP bag.

Raw subscriptions (serialized CDR as received; nothing is decoded but the few bytes that
give the log time, as :func:`tankcar_cosim.bag.writer.log_time_from_cdr` reads them),
KEEP_ALL and reliable, written by :class:`tankcar_cosim.bag.writer.BagWriter`. The node is
served by :func:`tankcar_cosim.ros.recorder_spin.spin_subscriptions` (one wait set, every queue
taken empty, a step's messages per wake-up); TANKCAR_RECORDER_EXECUTOR=single or events
serves it with an rclpy executor instead (the code before that loop, for comparison).

Topics: the control topics at once; every output the participants announce in their READY
(with its type and index offset); any other /tankcar topic found by discovery. The
recorder's own READY lists what it records; the coordinator starts only when that covers
every declared output. Once all messages of step k have arrived (StepCommand(k) and the
index k + offset of every stepped output) step k is complete; the recorder acknowledges
StepDone(k) for every k with (k + 1) % ``ack_every_steps`` == 0 (parameter, default 10)
and for the last step of the run (from RunInfo's end time, or the step a participant
answered with STATUS_END); an acknowledgement covers every earlier step (the coordinator
keeps the highest). The coordinator keeps the recorder at most ``recorder_window`` (20)
steps behind, so no history overflows and nothing is dropped; ``ack_every_steps`` must
not exceed that window, else the recorder acknowledges its highest complete step after
ACK_IDLE_S (5 s) without a message once it holds everything commanded (a stall, never a loss).
The acknowledged steps are a function of the run alone (not of timing, barring that
stall), so two runs record the same StepDones. The visual channel (parameter
``visual_rate_hz``, default 25, 0: off; :mod:`tankcar_cosim.visual.channel`) is built from
the data messages as received, each frame once its step is complete; log times follow the
parameter ``log_time_epoch`` (``sim`` or ``run_start``, :mod:`tankcar_cosim.log_epoch`).
On END or ABORT at step k it drains what
is still in flight (everything of step k - 1, then a quiet moment), closes the bag
(summary, metadata.yaml), reports StepDone(phase END/ABORT) and exits 0.

Only the run's messages reach the bag (docs/cosim.md, "Isolation"). The run is the one of
parameter ``run_id`` (``tankcar run`` sets it), else of the first RunInfo or INITIALIZE
received. Dropped and logged (:mod:`tankcar_cosim.dropped_messages`), never written: a
sample that cannot be decoded or does not have its type's size; a StepCommand, StepDone
or RunInfo of another run, a StepDone from a name that is not one of the run's
participants (RunInfo) nor the recorder; a StepCommand out of sequence (anything but
INITIALIZE first, then STEP 0, 1, ..., then one END or ABORT), a second RunInfo; a data
message whose data header (:mod:`tankcar_cosim.data_header`) does not parse, names another
run, or a sender that is not the topic's producer (the participant whose READY announced
it; a topic nobody announced: any participant of RunInfo), one whose index is not the next
on its topic (0, 1, 2, ...), a second sample of a latched output, a /clock that is not the
next step's time. Topics are discovered until
the run starts; after that, the run's topics are known (READY) and nothing new is added.
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from pathlib import Path

from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from tankcar_cosim.bag.writer import STEPPED_TYPES, BagWriter, log_time_from_cdr
from tankcar_cosim.control_cdr import StepCommandDecoder, StepDoneDecoder, StepDoneEncoder
from tankcar_cosim.data_header import (
    DataHeaderError,
    fixed_sample_size,
    foreign_reason,
    read_data_header,
)
from tankcar_cosim.dropped_messages import FOREIGN, MALFORMED, OUT_OF_SEQUENCE, DroppedMessages
from tankcar_cosim.log_epoch import EPOCHS, SIM, EpochWriter, LogEpochError, check_epoch
from tankcar_cosim.messages import RECORD_TYPES, is_data_record
from tankcar_cosim.multirate import held_index
from tankcar_cosim.participant import ConfigurationError, ParameterSpec
from tankcar_cosim.qos import bag_qos_for
from tankcar_cosim.record_cdr import fixed_size_after_header
from tankcar_cosim.ros.recorder_spin import spin_subscriptions
from tankcar_cosim.ros.ros_conversion import ros_message_class
from tankcar_cosim.ros.ros_parameters import declare_all, refuse_unknown
from tankcar_cosim.ros.ros_runtime import (
    EXIT_FAILED,
    EXIT_OK,
    RECORDER_NAME,
    create_draining_subscription,
    fail,
    init_ros,
    node_main,
    spin,
    take_all,
    wall_timer,
)
from tankcar_cosim.topics import (
    CLOCK_TOPIC,
    RUN_INFO_TOPIC,
    STEP_DONE_TOPIC,
    STEP_TOPIC,
    TANKCAR_PREFIX,
)
from tankcar_cosim.visual.channel import (
    DEFAULT_RATE_HZ,
    INPUT_TOPICS,
    VisualConfigurationError,
    check_rate,
    visual_channel_for,
    visual_channel_id,
)
from tankcar_msgs.msg import StepCommand, StepDone

#: Data types of the contract (they start with run_id and sender: data_header).
DATA_TYPES = frozenset(name for name, cls in RECORD_TYPES.items() if is_data_record(cls))
CONTROL_TOPICS = {
    STEP_TOPIC: "tankcar_msgs/msg/StepCommand",
    STEP_DONE_TOPIC: "tankcar_msgs/msg/StepDone",
    RUN_INFO_TOPIC: "tankcar_msgs/msg/RunInfo",
    CLOCK_TOPIC: "rosgraph_msgs/msg/Clock",
}
#: "waitset" (recorder_spin.spin_subscriptions) or an rclpy executor: "single", "events"
RECORDER_EXECUTOR = os.environ.get("TANKCAR_RECORDER_EXECUTOR", "waitset")
LATCHED = -1  # offset marker of a latched output: one message, at INITIALIZE
DRAIN_QUIET_S = 0.3
DRAIN_MAX_S = 5.0
ACK_EVERY_STEPS = 10
#: with everything commanded so far complete and no message for this long, the highest
#: complete step is acknowledged whatever ack_every_steps says: the coordinator must be
#: waiting for it (its window is smaller than ack_every_steps). Long, because a sample
#: DDS resends can leave the recorder idle for a while in a healthy run, and an ack off
#: the fixed indices makes two runs' bags differ in their recorder StepDones: a lost
#: datagram is repaired at the writer's next heartbeat (Fast DDS default period 3 s), and
#: 2 s fired once in a CI rehearsal's 400-step burst test (an ack at step 258). Below the
#: coordinator's default step timeout (10 s), so a misconfigured window is slow, not fatal.
ACK_IDLE_S = 5.0
TICK_S = 0.2
#: the spin loop's pause after a pass that took messages: PAUSE_STEPS macro steps at the
#: run's current pace, within [PAUSE_MIN_S, PAUSE_MAX_S]. The coordinator stalls when
#: the recorder is more than its window (20) behind; after a pass the recorder's last
#: acknowledgement is at most ack_every_steps - 1 (9) behind, so 4 steps leave a margin.
PAUSE_STEPS = 4
#: answers (StepDone) kept while their command has not arrived; beyond, they are dropped
EARLY_ANSWERS_MAX = 10_000
PAUSE_MIN_S = 0.0005
PAUSE_MAX_S = 0.005


def _subscription_qos(topic: str) -> QoSProfile:
    durability = (
        DurabilityPolicy.VOLATILE if topic == CLOCK_TOPIC else DurabilityPolicy.TRANSIENT_LOCAL
    )
    return QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE,
        history=HistoryPolicy.KEEP_ALL,
        durability=durability,
    )


class Recorder(Node):
    def __init__(self):
        super().__init__(RECORDER_NAME, start_parameter_services=False)
        specs = (
            ParameterSpec("output", "", str, "bag folder to write (required)"),
            ParameterSpec(
                "ack_every_steps", ACK_EVERY_STEPS, int, "acknowledge every N steps", minimum=1
            ),
            ParameterSpec("run_id", "", str, "run to record ('': the first one)"),
            ParameterSpec(
                "visual_rate_hz", DEFAULT_RATE_HZ, float, "visual channel rate [Hz], 0: off"
            ),
            ParameterSpec(
                "log_time_epoch", SIM, str, "log times: sim or run_start", choices=EPOCHS
            ),
        )
        where = f"node {self.get_name()}"
        refuse_unknown(self, [spec.name for spec in specs], where)
        values = declare_all(self, specs, where)
        output = values["output"]
        if not output:
            raise ConfigurationError("parameter 'output' (bag folder) is required")
        self.ack_every = values["ack_every_steps"]
        self.executor_kind = RECORDER_EXECUTOR
        if self.executor_kind not in ("waitset", "single", "events"):
            raise ConfigurationError(
                "TANKCAR_RECORDER_EXECUTOR must be waitset, single or events, got "
                f"{self.executor_kind!r}"
            )
        try:  # before the bag exists: a bad value leaves no half-written bag
            rate = check_rate(values["visual_rate_hz"])
            epoch = check_epoch(values["log_time_epoch"])
        except (LogEpochError, VisualConfigurationError) as error:
            raise ConfigurationError(f"parameter {error}") from error
        self.writer = BagWriter(Path(str(output)))
        self.epoch = EpochWriter(self.writer.write_channel, epoch)
        self.visual = visual_channel_for(self.writer, rate)
        self.dt_ns = 0
        # the run recorded: given, else adopted from its first RunInfo or INITIALIZE
        self.run_id = values["run_id"]
        self.run_participants: set[str] = set()  # RunInfo.participant_names
        self.run_info_seen = False
        self.next_index: dict[str, int] = {}  # stepped topic -> the index it must carry next
        self.clocks_written = 0
        self.last_clock_ns = -1
        self.dropped = DroppedMessages(self.get_logger().warning)
        self.answered: dict[str, int] = {}  # participant -> rank of its last answer recorded
        self.early_answers: list[tuple[bytes, object]] = []  # (sample, fields): not commanded yet
        self.subscriptions_by_topic = {}
        self.stepped_offsets: dict[str, int] = {}  # data topic -> offset of its producer
        #: data topic -> coupling step of its producer (READY, multirate): one index in N
        self.topic_every: dict[str, int] = {}
        self.participant_every: dict[str, int] = {}  # participant -> its coupling step
        self.producers: dict[str, str] = {}  # data topic -> participant announcing it (READY)
        self.latest_index: dict[str, int] = {}
        self.last_command_step = -1
        self.last_command_phase = -1
        self.acked = -1  # highest step acknowledged
        self.complete_step = -1  # highest step of which everything has arrived
        self.last_step: int | None = None  # from RunInfo (end time) or a STATUS_END answer
        self.initialize_acked = False
        self.served: list[tuple] = []  # (subscription, callback): what the spin loop serves
        self.step_wall_s = 0.0  # wall time per macro step, measured (batch_pause)
        self._pace_step = -1
        self._pace_at = time.monotonic()
        self.participants: set[str] = set()  # every participant that announced READY
        self.last_done: dict[str, int] = {}  # participant -> last STEP it answered
        self.end_step = 0
        self.end_phase: int | None = None
        self.end_seen_at = 0.0
        self.last_message_at = time.monotonic()
        self.closed = False
        self.entities_changed = False
        self._done_encoder = StepDoneEncoder("", RECORDER_NAME)  # StepDone as CDR bytes
        self._command_decoder = StepCommandDecoder()
        self._done_decoder = StepDoneDecoder()
        self._done_publisher = self.create_publisher(
            StepDone,
            STEP_DONE_TOPIC,
            QoSProfile(
                reliability=ReliabilityPolicy.RELIABLE,
                history=HistoryPolicy.KEEP_LAST,
                depth=100,
                durability=DurabilityPolicy.TRANSIENT_LOCAL,
            ),
        )
        for topic, type_name in CONTROL_TOPICS.items():
            self._subscribe(topic, type_name)
        if self.executor_kind != "waitset":
            wall_timer(self, TICK_S, self._on_timer)

    def _subscribe(self, topic: str, type_name: str, offset: int | None = None) -> None:
        if offset is not None:
            self.stepped_offsets[topic] = offset
        if topic in self.subscriptions_by_topic:
            return
        self.writer.add_installed_topic(topic, type_name, bag_qos_for(topic))
        callback = self._handler(topic, type_name)
        if self.executor_kind == "waitset":
            subscription = self.create_subscription(
                ros_message_class(type_name),
                topic,
                callback,
                _subscription_qos(topic),
                raw=True,
            )
        else:
            subscription = create_draining_subscription(
                self,
                ros_message_class(type_name),
                topic,
                callback,
                _subscription_qos(topic),
                raw=True,
            )
        self.subscriptions_by_topic[topic] = subscription
        self.served = self.served + [(subscription, callback)]
        self.entities_changed = True  # see tankcar_cosim.ros.ros_runtime.spin

    def _send_done(self, step: int, phase: int, status: int, text: str = "") -> None:
        if self._done_encoder.run_id != self.run_id:
            self._done_encoder = StepDoneEncoder(self.run_id, RECORDER_NAME)
        self._done_publisher.publish(
            self._done_encoder.encode(step, phase, status, text, time.time_ns(), 0)
        )

    def _handler(self, topic: str, type_name: str):
        """The callback of one topic: log time, write, protocol bookkeeping."""
        channel = self.writer.channel_id(topic)
        write = self.writer.write_channel if self.epoch.epoch == SIM else self.epoch.write
        take = self.visual.take if self.visual is not None and topic in INPUT_TOPICS else None
        monotonic = time.monotonic

        if type_name in STEPPED_TYPES:
            rest_size = fixed_size_after_header(type_name)  # None: sequences or strings
            next_index = self.next_index
            topic_every = self.topic_every
            drop = self.dropped.drop

            def on_stepped(data: bytes) -> None:
                if self.closed:
                    return
                self.last_message_at = monotonic()
                try:
                    header = read_data_header(data)
                except DataHeaderError as error:
                    drop(topic, MALFORMED, f"not a {type_name} sample: {error}")
                    return
                size = fixed_sample_size(header.end, rest_size)
                if (size is not None and len(data) != size) or len(data) < header.end:
                    drop(topic, MALFORMED, f"{len(data)} bytes, not a {type_name} sample")
                    return
                if header.run_id != self.run_id or header.sender != self.producers.get(topic):
                    problem = foreign_reason(header, self.run_id, self._senders_of(topic))
                    if problem:
                        drop(topic, FOREIGN, problem)
                        return
                step = header.step
                expected = next_index.get(topic, 0)
                if step != expected:
                    drop(topic, OUT_OF_SEQUENCE, f"index {step}, expected {expected}")
                    return
                next_index[topic] = step + topic_every.get(topic, 1)
                write(channel, data, header.t_ns)
                if take is not None:
                    take(topic, data, step)
                if topic in self.stepped_offsets:
                    self.latest_index[topic] = step
                    self._acknowledge()

            return on_stepped

        if topic == STEP_TOPIC:

            def on_command(data: bytes) -> None:
                if self.closed:
                    return
                self.last_message_at = monotonic()
                try:
                    command = self._command_decoder.decode(data)
                except ValueError as error:  # ControlCdrError
                    self.dropped.drop(topic, MALFORMED, str(error))
                    return
                if self.run_id and command.run_id != self.run_id:
                    self.dropped.drop(topic, FOREIGN, f"command of run {command.run_id!r}")
                    return
                problem = self._out_of_sequence(command)
                if problem:
                    self.dropped.drop(topic, OUT_OF_SEQUENCE, problem)
                    return
                write(channel, data, command.t_ns)
                self.run_id, self.dt_ns = command.run_id, command.dt_ns
                if command.phase in (StepCommand.PHASE_END, StepCommand.PHASE_ABORT):
                    self.end_phase = command.phase
                    self.end_step = int(command.step)
                    self.end_seen_at = monotonic()
                else:
                    self.last_command_phase = command.phase
                    self.last_command_step = command.step
                    if self.early_answers:
                        self._release_early_answers()
                self._acknowledge()

            return on_command

        if topic == STEP_DONE_TOPIC:
            answered = self.answered
            READY, INITIALIZE, STEP = (
                StepDone.STATUS_READY,
                StepCommand.PHASE_INITIALIZE,
                StepCommand.PHASE_STEP,
            )

            def on_done(data: bytes) -> None:
                if self.closed:
                    return
                self.last_message_at = monotonic()
                try:
                    done = self._done_decoder.decode(data)
                except ValueError as error:  # ControlCdrError
                    self.dropped.drop(topic, MALFORMED, str(error))
                    return
                participant = done.participant
                if done.status == READY or participant == RECORDER_NAME:
                    problem = self._foreign_done(done)  # the rare ones: the checks in full
                    if problem:
                        self.dropped.drop(topic, FOREIGN, problem)
                        return
                else:  # a participant's answer, every step: the same checks, inlined
                    if (self.run_id and done.run_id != self.run_id) or (
                        self.run_participants and participant not in self.run_participants
                    ):
                        self.dropped.drop(topic, FOREIGN, self._foreign_done(done))
                        return
                    phase = done.phase
                    rank = -1 if phase == INITIALIZE else done.step
                    if rank < answered.get(participant, -2):
                        self.dropped.drop(
                            topic,
                            OUT_OF_SEQUENCE,
                            f"{participant}: phase {phase} step {done.step} after a later answer",
                        )
                        return
                    if phase == STEP:
                        commanded = (
                            self.last_command_phase == STEP and done.step <= self.last_command_step
                        )
                    else:
                        commanded = phase != INITIALIZE or self.last_command_phase >= 0
                    if not commanded:
                        # an answer may overtake its command (two writers); it waits for it
                        if len(self.early_answers) >= EARLY_ANSWERS_MAX:
                            self.dropped.drop(topic, OUT_OF_SEQUENCE, "too many early answers")
                        else:
                            self.early_answers.append((data, done))
                        return
                    answered[participant] = rank
                write(channel, data, done.step * self.dt_ns)
                if done.participant != RECORDER_NAME:
                    self._on_step_done(done)

            self._write_answer = on_done
            return on_done

        def on_other(data: bytes) -> None:  # /clock, RunInfo, latched outputs, discovered
            if self.closed:
                return
            self.last_message_at = monotonic()
            if topic == RUN_INFO_TOPIC:
                info = self._run_info_of(data)
                if info is None:
                    return
                write(channel, data, log_time_from_cdr(type_name, data, self.dt_ns))
                if take is not None:
                    take(topic, data)
                self._on_run_info(info)
                return
            try:
                log_time = log_time_from_cdr(type_name, data, self.dt_ns)
            except Exception as error:  # noqa: BLE001 - whatever the bytes, not fatal
                self.dropped.drop(topic, MALFORMED, f"{type(error).__name__}: {error}")
                return
            if topic == CLOCK_TOPIC:
                dt_ns = self.dt_ns
                if not (  # the common case: the next step's time, well formed
                    dt_ns > 0
                    and log_time == self.clocks_written * dt_ns
                    and len(data) == 12
                    and data[1] == 1
                    and data[0] == 0
                ):
                    problem = self._clock_out_of_sequence(data, log_time)
                    if problem:
                        self.dropped.drop(topic, problem[0], problem[1])
                        return
                self.clocks_written += 1
                self.last_clock_ns = log_time
            elif topic in self.stepped_offsets or type_name in DATA_TYPES:
                problem = self._latched_problem(topic, type_name, data)
                if problem:
                    self.dropped.drop(topic, problem[0], problem[1])
                    return
            write(channel, data, log_time)
            if take is not None:
                take(topic, data)
            if topic in self.stepped_offsets:
                self.latest_index[topic] = 0  # latched
                self._acknowledge()

        return on_other

    def _senders_of(self, topic: str) -> str | set[str] | None:
        """Who may send data on ``topic``: its producer (the participant whose READY
        announced it), else any participant of the run (RunInfo), else anyone (not yet
        known: a recorder started without a run id, before RunInfo)."""
        producer = self.producers.get(topic)
        if producer is not None:
            return producer
        return self.run_participants or None

    def _latched_problem(self, topic: str, type_name: str, data: bytes) -> tuple[str, str] | None:
        """(kind, why) if this sample of a latched data topic is not the run's one."""
        if type_name in DATA_TYPES:
            try:
                header = read_data_header(data, stepped=False)
            except DataHeaderError as error:
                return MALFORMED, f"not a {type_name} sample: {error}"
            problem = foreign_reason(header, self.run_id, self._senders_of(topic))
            if problem:
                return FOREIGN, problem
        if topic in self.stepped_offsets and self.latest_index.get(topic, -1) >= 0:
            return OUT_OF_SEQUENCE, "a second sample of a latched output"
        return None

    def _out_of_sequence(self, command) -> str:
        """Why ``command`` (of this run) cannot be the next one; empty if it can:
        INITIALIZE, then STEP 0, 1, ..., and one END or ABORT at any time."""
        phase, last_phase = command.phase, self.last_command_phase
        if self.end_phase is None:
            if phase == StepCommand.PHASE_STEP:  # every step: the common case first
                if last_phase == StepCommand.PHASE_STEP:
                    if command.step == self.last_command_step + 1:
                        return ""
                elif last_phase == StepCommand.PHASE_INITIALIZE and command.step == 0:
                    return ""
            elif phase in (StepCommand.PHASE_END, StepCommand.PHASE_ABORT):
                return ""
            elif phase == StepCommand.PHASE_INITIALIZE and last_phase < 0:
                return ""
        what = f"command phase {phase} step {command.step}"
        if self.end_phase is not None:
            return f"{what} after the run ended"
        if phase == StepCommand.PHASE_INITIALIZE:
            return f"{what}: a second INITIALIZE"
        if last_phase < 0:
            return f"{what} before INITIALIZE"
        expected = 0 if last_phase == StepCommand.PHASE_INITIALIZE else self.last_command_step + 1
        return f"{what}, expected STEP {expected}"

    def _release_early_answers(self) -> None:
        """Write the answers that arrived before their command, now that it is in."""
        waiting, self.early_answers = self.early_answers, []
        for data, _ in waiting:
            self._write_answer(data)

    def discard_early_answers(self) -> None:
        """At the end: answers to commands that never came are not the run's."""
        for _, done in self.early_answers:
            self.dropped.drop(
                STEP_DONE_TOPIC,
                OUT_OF_SEQUENCE,
                f"{done.participant}: phase {done.phase} step {done.step} was never commanded",
            )
        self.early_answers = []

    def _foreign_done(self, done) -> str:
        """Why the StepDone ``done`` is not of this run; empty if it is. READY carries the
        run id its node was given, or none (a node started by hand)."""
        if done.status == StepDone.STATUS_READY:
            if done.run_id and self.run_id and done.run_id != self.run_id:
                return f"READY of run {done.run_id!r}"
        elif self.run_id and done.run_id != self.run_id:
            return f"{done.participant}'s answer to run {done.run_id!r}"
        if (
            self.run_participants
            and done.participant != RECORDER_NAME
            and done.participant not in self.run_participants
        ):
            return f"sender {done.participant!r} is not a participant of this run"
        return ""

    def _clock_out_of_sequence(self, data: bytes, t_ns: int) -> tuple[str, str] | None:
        """(kind, why) if this /clock sample is not the next of the run: the coordinator
        publishes t = k dt with STEP k, k = 0, 1, ..."""
        if len(data) != 12 or data[:2] != b"\x00\x01":
            return MALFORMED, f"{len(data)} bytes, not a rosgraph_msgs/Clock sample"
        if self.dt_ns > 0:
            expected = self.clocks_written * self.dt_ns
            if t_ns != expected:
                return OUT_OF_SEQUENCE, f"t = {t_ns} ns, expected {expected} ns"
        elif self.clocks_written == 0 and t_ns != 0:
            return OUT_OF_SEQUENCE, f"t = {t_ns} ns, expected 0 ns"
        elif t_ns <= self.last_clock_ns:
            return OUT_OF_SEQUENCE, f"t = {t_ns} ns, not after {self.last_clock_ns} ns"
        return None

    def _run_info_of(self, data: bytes):
        """The RunInfo in ``data`` if it is this run's first; None (dropped) otherwise.
        Without a given run id the first RunInfo names the run."""
        from rclpy.serialization import deserialize_message

        from tankcar_msgs.msg import RunInfo

        try:
            info = deserialize_message(data, RunInfo)
        except Exception as error:  # noqa: BLE001 - rclpy raises several kinds
            self.dropped.drop(RUN_INFO_TOPIC, MALFORMED, f"{type(error).__name__}: {error}")
            return None
        if self.run_id and info.run_id != self.run_id:
            self.dropped.drop(RUN_INFO_TOPIC, FOREIGN, f"RunInfo of run {info.run_id!r}")
            return None
        if self.run_info_seen:
            self.dropped.drop(RUN_INFO_TOPIC, OUT_OF_SEQUENCE, "a second RunInfo")
            return None
        self.run_info_seen = True
        self.epoch.start(info.start_wall_time_ns)
        self.run_id = info.run_id
        self.run_participants = set(info.participant_names)
        if info.macro_step_ns > 0 and self.dt_ns <= 0:
            self.dt_ns = int(info.macro_step_ns)
        return info

    def _on_run_info(self, info) -> None:
        """The last step of the run, if it is planned (``end_time_ns`` > 0): the
        coordinator's N = ceil(end_time / dt) steps (coordinator.py), last index N - 1."""
        if info.end_time_ns > 0 and info.macro_step_ns > 0:
            self.last_step = math.ceil(info.end_time_ns / info.macro_step_ns) - 1
        self._acknowledge()

    def _on_step_done(self, done) -> None:
        """A participant's StepDone (decoded): READY ports, last answers, END signal."""
        if done.status != StepDone.STATUS_READY:
            if done.phase == StepCommand.PHASE_STEP:
                self.last_done[done.participant] = max(
                    self.last_done.get(done.participant, -1), int(done.step)
                )
                if done.status == StepDone.STATUS_END:
                    # the run ends after this step (coordinator: end_requested_by)
                    if self.last_step is None or done.step < self.last_step:
                        self.last_step = int(done.step)
                    self._acknowledge()
            elif done.phase == StepCommand.PHASE_INITIALIZE:
                self.last_done.setdefault(done.participant, -1)
            return
        self.participants.add(done.participant)
        if done.message:
            try:
                description = json.loads(done.message)
                ports = description.get("outputs", [])
                every = int(description.get("coupling_steps", 1))
            except (json.JSONDecodeError, AttributeError, TypeError, ValueError):
                return
            if every > 1:
                self.participant_every[done.participant] = every
            for port in ports:
                if every > 1:
                    self.topic_every[port["topic"]] = every
                offset = LATCHED if port.get("latched") else int(port.get("offset", 0))
                self._subscribe(port["topic"], port["type"], offset)
                self.producers.setdefault(port["topic"], done.participant)

    def _complete(self, step: int) -> bool:
        """Everything of step ``step`` (-1: INITIALIZE) has arrived."""
        for topic, offset in self.stepped_offsets.items():
            index = self.latest_index.get(topic, -1)
            if offset == LATCHED:
                if index < 0:
                    return False
            elif step == -1:
                if offset == 1 and index < 0:
                    return False
            elif index < held_index(step + offset, self.topic_every.get(topic, 1)):
                return False
        return True

    def _acknowledge(self) -> None:
        # INITIALIZE is acknowledged even when STEP 0 arrived first (data of INITIALIZE may
        # come after the next command): always exactly one INITIALIZE acknowledgement
        if self.last_command_phase >= 0 and not self.initialize_acked:
            if self._complete(-1):
                self.initialize_acked = True
                self._send_done(0, StepCommand.PHASE_INITIALIZE, StepDone.STATUS_OK)
        if self.last_command_phase != StepCommand.PHASE_STEP or not self.initialize_acked:
            return
        complete = self.complete_step
        while complete < self.last_command_step and self._complete(complete + 1):
            complete += 1
        self.complete_step = complete
        if self.visual is not None:
            self.visual.macro_step_ns = self.dt_ns
            self.visual.complete(complete, self._write_visual, self.epoch.offset_ns)
        if complete <= self.acked:
            return
        # every step k <= complete with (k + 1) % ack_every == 0, in order, then the last
        every = self.ack_every
        step = (self.acked + 1) // every * every + every - 1  # first such k > acked
        while step <= complete:
            self.acked = step
            self._send_done(step, StepCommand.PHASE_STEP, StepDone.STATUS_OK)
            step += every
        if self.last_step is not None and self.acked < self.last_step <= complete:
            self.acked = self.last_step
            self._send_done(self.acked, StepCommand.PHASE_STEP, StepDone.STATUS_OK)

    def _write_visual(self, topic: str, data: bytes, t_ns: int) -> None:
        self.epoch.write(visual_channel_id(self.writer, topic), data, t_ns)

    def batch_pause(self, now: float | None = None) -> float:
        """Seconds the spin loop sleeps after a pass that took messages: PAUSE_STEPS steps
        at the pace measured since the last pass that saw a new command, clamped to
        [PAUSE_MIN_S, PAUSE_MAX_S] (PAUSE_MIN_S until a pace is known)."""
        now = time.monotonic() if now is None else now
        advanced = self.last_command_step - self._pace_step
        if advanced > 0:
            if self._pace_step >= 0:
                self.step_wall_s = (now - self._pace_at) / advanced
            self._pace_step = self.last_command_step
            self._pace_at = now
        if self.step_wall_s <= 0:
            return PAUSE_MIN_S
        return min(PAUSE_MAX_S, max(PAUSE_MIN_S, PAUSE_STEPS * self.step_wall_s))

    def _acknowledge_when_idle(self) -> None:
        """Acknowledge the highest complete step when it is the last commanded one and
        ACK_IDLE_S passed without a message: the coordinator may be waiting for it (a
        window below ack_every_steps, or a last step the recorder could not know)."""
        if (
            self.end_phase is None
            and self.complete_step > self.acked
            and self.complete_step == self.last_command_step
            and time.monotonic() - self.last_message_at > ACK_IDLE_S
        ):
            self.acked = self.complete_step
            self._send_done(self.acked, StepCommand.PHASE_STEP, StepDone.STATUS_OK)

    def _on_timer(self) -> None:
        # a sample the executor did not announce is taken at the latest here (0.2 s), so
        # an acknowledgement the coordinator waits for at the end of a run never hangs
        self.take_pending()
        self._acknowledge_when_idle()
        if self.last_command_phase < 0 and self.end_phase is None:
            # READY until the run starts: what we record
            self._discover()
            self._send_done(
                0,
                StepCommand.PHASE_INITIALIZE,
                StepDone.STATUS_READY,
                json.dumps({"recording": sorted(self.stepped_offsets)}),
            )

    def _discover(self) -> None:
        for topic, types in self.get_topic_names_and_types():
            if topic.startswith(TANKCAR_PREFIX) and topic not in self.subscriptions_by_topic:
                try:
                    self._subscribe(topic, types[0])
                except Exception as error:  # an unknown type: note it, record the rest
                    self.get_logger().warning(f"not recording {topic} ({types[0]}): {error}")

    def drained(self) -> bool:
        """After END or ABORT at step k: everything of step k - 1 is in (every message the
        step needs and every participant's StepDone of it: the coordinator commanded k, so
        all of them were sent; a sample that DDS has to resend can arrive a while after
        END/ABORT), then DRAIN_QUIET_S without a message; at most DRAIN_MAX_S in all."""
        if self.end_phase is None:
            return False
        now = time.monotonic()
        if now - self.end_seen_at > DRAIN_MAX_S:
            return True
        if self.end_step > 0:
            last = self.end_step - 1
            if any(
                self.last_done.get(name, -2) < self._last_stepped(name, last)
                for name in self.participants
            ):
                return False
            if self.last_command_phase == StepCommand.PHASE_STEP and self.complete_step < last:
                return False
        return now - self.last_message_at > DRAIN_QUIET_S

    def _last_stepped(self, name: str, step: int) -> int:
        """The last step at or before ``step`` that participant ``name`` answers (one coupled
        every N macro steps answers k = jN - 1 only; -1: none, its INITIALIZE)."""
        every = self.participant_every.get(name, 1)
        return (step + 1) // every * every - 1

    def take_pending(self) -> int:
        """Write every message still queued in a reader (after the spin loop has ended)."""
        return sum(take_all(subscription, callback) for subscription, callback in self.served)

    def close(self) -> None:
        if not self.closed:
            self.closed = True
            self.epoch.flush()
            if self.epoch.missing_run_info:
                print(
                    "recorder: no RunInfo arrived: log times written from 0 (log_time_epoch "
                    "run_start needs the run's start time)",
                    file=sys.stderr,
                )
            self.writer.close()


def main(argv: list[str] | None = None) -> int:
    flag, _ = init_ros(argv, usage=__doc__)
    return node_main(lambda holder: _run(flag, holder))


def _run(flag, holder: list) -> int:
    node = None
    try:
        try:
            node = Recorder()
        except (ConfigurationError, ValueError, ParameterException) as error:
            return fail(f"configuration error: {error}", RECORDER_NAME)
        holder.append(node)
        # The recorder creates subscriptions while it runs and must lose nothing at the
        # end, two things the EventsExecutor gets wrong (docs/cosim.md, "EventsExecutor
        # caveats"); its own wait-set loop does both at a fraction of the
        # SingleThreadedExecutor's cost (recorder_spin).
        if node.executor_kind == "waitset":
            spin_subscriptions(
                node.context,
                lambda: node.served,
                node.drained,
                lambda: flag.signum is not None,
                tick=node._on_timer,
                tick_period_s=TICK_S,
                profile_name=node.get_name(),
                pause=node.batch_pause,
            )
        else:
            spin(node, node.drained, flag, executor_kind=node.executor_kind)
        late = node.take_pending()
        if late:
            print(f"recorder: {late} message(s) taken after the spin loop", file=sys.stderr)
        node.discard_early_answers()
        if node.dropped.total:
            print(f"recorder: {node.dropped.summary()}", file=sys.stderr)
        node.close()
        phase = node.end_phase if node.end_phase is not None else StepCommand.PHASE_ABORT
        node._send_done(
            node.acked + 1, phase, StepDone.STATUS_OK, f"bag closed: {node.writer.folder}"
        )
        # the confirmation must reach the coordinator before this DDS participant goes
        node._done_publisher.wait_for_all_acked(Duration(seconds=2.0))
        if flag.signum is not None:
            return flag.exit_code
        return EXIT_OK
    except Exception as error:  # a bag that cannot be written: say so, close what we can
        if node is not None:
            try:
                node.close()
            except Exception:  # noqa: BLE001 - closing is best effort here
                pass
        print(f"recorder: {type(error).__name__}: {error}", file=sys.stderr, flush=True)
        return EXIT_FAILED


def console_main() -> None:
    sys.exit(main())


if __name__ == "__main__":
    console_main()
