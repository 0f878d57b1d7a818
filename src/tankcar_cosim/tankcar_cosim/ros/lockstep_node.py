"""The generic ROS adapter that turns any :class:`Participant` into a lockstep node.

``run_participant(ParticipantClass, argv)`` is a whole node: a domain package's console
script is ``sys.exit(run_participant(VehicleParticipant))``. The node

1. declares the participant's parameters and the standard ones (``participant_name``,
   default: the node name; ``config_file`` and ``config_section``, nested configuration:
   the section of a YAML file; ``command_timeout_s``, 0: off;
   ``run_id``, the run it belongs to: ``tankcar run`` sets it, empty: the run id of the
   first INITIALIZE it receives; ``data_senders`` and ``run_participants``, who may send
   its inputs; ``coupling_steps``, PARTICIPANT=N for the participants of the run
   coupled every N macro steps, :mod:`tankcar_cosim.multirate`), typed, read-only and with
   the values used (:mod:`tankcar_cosim.ros.ros_parameters`; the rule is
   :func:`tankcar_cosim.participant.build_config`'s), and refuses parameters it does not
   declare; a configuration error is reported to the coordinator
   (StepDone(INITIALIZE, ERROR, "configuration error: ...")) before the node exits 1;
2. configures the participant, subscribes to /tankcar/step and to its inputs, creates its
   output publishers and announces READY (StepDone, every 0.2 s until the first command,
   once /tankcar/step and every input have matched a publisher; the message is the JSON
   description of its ports, which the coordinator checks and the recorder subscribes to);
3. answers INITIALIZE and each STEP k (coupled every N macro steps: each k = jN - 1 only,
   with the window's inputs, and ignores the other commands): waits for every input with
   the expected index (an input from a producer coupled every N steps: the held one),
   calls the participant, checks its outputs (declared ports, index, finite floats),
   publishes them, then StepDone(k) (OK, END, or ERROR with the exception text);
4. exits on END (0) or ABORT (2); after its own error it waits for the ABORT and exits 1.

Every output is stamped with the data header (:mod:`tankcar_cosim.data_header`): the run
id and this node's participant name. A command of another run (run id), or out of order (a
STEP before INITIALIZE, a step that is not the next), and an input message that cannot be
decoded, whose data header names another run or a sender that is not the topic's producer
(parameter ``data_senders``, else any of ``run_participants``, else the topic registry's
role), or whose index is not the next one expected on its topic, are dropped and logged
(:mod:`tankcar_cosim.dropped_messages`): whoever sent them, they change nothing. The node
waits on for what the protocol expects; if that never comes, the coordinator's step
timeout names this participant, and its log says what it dropped. The input it waits for
(the right index) with a NaN or infinity in a float field is an error (SPEC 3.6: NaN
inputs are refused with a clear error): StepDone(ERROR) naming topic and field, and the
run aborts.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path
from typing import Any

import yaml
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node

from tankcar_cosim.control_cdr import (
    StepCommandDecoder,
    StepCommandFields,
    StepDoneEncoder,
)
from tankcar_cosim.data_header import foreign_reason, stamp
from tankcar_cosim.dropped_messages import FOREIGN, MALFORMED, OUT_OF_SEQUENCE, DroppedMessages
from tankcar_cosim.messages import StepCommand as CommandRecord
from tankcar_cosim.messages import StepDone as DoneRecord
from tankcar_cosim.messages import check_record
from tankcar_cosim.multirate import (
    check_coarse_participant,
    held_index,
    is_stepped,
    parse_coupling_steps,
    window_indices,
)
from tankcar_cosim.participant import (
    ConfigurationError,
    ParameterSpec,
    Participant,
    as_step_result,
    build_config,
    check_outputs,
    expected_outputs,
    load_participant_class,
)
from tankcar_cosim.record_cdr import record_decoder, record_encoder
from tankcar_cosim.ros.qos import LOOP_QOS, qos_for
from tankcar_cosim.ros.ros_conversion import ros_message_class
from tankcar_cosim.ros.ros_parameters import declare, declare_all, given_parameters, refuse_unknown
from tankcar_cosim.ros.ros_runtime import (
    EXIT_ABORTED,
    EXIT_FAILED,
    EXIT_OK,
    PROFILE,
    TRACE,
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
    default_producer,
)
from tankcar_cosim.yaml_numbers import safe_load
from tankcar_msgs.msg import StepCommand, StepDone

READY_PERIOD_S = 0.2
#: inputs kept before the run id is known (a node started without ``run_id``); beyond, dropped
UNCHECKED_INPUTS_MAX = 10_000
#: The topics every node of a run shares (they may not be remapped, check_topic_names).
CONTROL_TOPICS = (STEP_TOPIC, STEP_DONE_TOPIC, RUN_INFO_TOPIC, CLOCK_TOPIC)
#: At most this long a node that failed its configuration waits for a coordinator to
#: receive its report (LockstepNode.report_configuration_error) before it exits 1.
CONFIGURATION_REPORT_S = 5.0
STANDARD_SPECS = (
    ParameterSpec("participant_name", "", str, "name in the run ('': the node name)"),
    ParameterSpec("config_file", "", str, "YAML file of nested configuration (a scenario)"),
    ParameterSpec("config_section", "", str, "key of config_file for the participant; a.b: nested"),
    ParameterSpec(
        "command_timeout_s",
        0.0,
        float,
        "exit 1 when no StepCommand comes for this long once started (0: off)",
        minimum=0.0,
    ),
    ParameterSpec("run_id", "", str, "run to serve ('': the run of the first INITIALIZE)"),
    ParameterSpec(
        "data_senders",
        [],
        list,
        "TOPIC=PARTICIPANT: the producer of each data topic (see run_participants)",
        item_type=str,
    ),
    ParameterSpec(
        "run_participants",
        [],
        list,
        "the run's participant names: may send an input without a data_senders entry "
        "(neither given: the topic registry's producer role)",
        item_type=str,
    ),
    ParameterSpec(
        "coupling_steps",
        [],
        list,
        "PARTICIPANT=N: coupled every N macro steps (others: every step); this node's own "
        "entry and its inputs' producers' count",
        item_type=str,
    ),
)
STANDARD_PARAMETERS = tuple(spec.name for spec in STANDARD_SPECS)
CLASS_SPEC = ParameterSpec("participant_class", "", str, "package.module:Class to run")


def check_topic_names(node: Node, control_topics=CONTROL_TOPICS) -> None:
    """Refuse a remap of a control topic; warn that a namespace moves no topic.

    The runtime's topics are absolute (SPEC 4.2; docs/cosim.md "Topics, namespaces and
    remapping"): a namespace applies to node names (and their parameter services) only.
    Data topics may be remapped (READY announces the resolved names); the control topics
    are shared by every node of a run, so a remap on one node would cut it off the run.
    """
    for topic in control_topics:
        resolved = node.resolve_topic_name(topic)
        if resolved != topic:
            raise ConfigurationError(
                f"control topic {topic} is remapped to {resolved}: not supported (every node "
                f"of a run uses {topic}; runs are kept apart by their DDS domain)"
            )
    if node.get_namespace() != "/":
        node.get_logger().warning(
            f"namespace {node.get_namespace()}: the tankcar topics are absolute, the "
            f"namespace applies to the node name only (use ROS_DOMAIN_ID to separate runs)"
        )


class StepError(RuntimeError):
    """A protocol error the participant detected (wrong index, NaN, out-of-order command)."""


def load_section(config_file: str, config_section: str) -> dict[str, Any]:
    """The ``config_section`` key of YAML file ``config_file`` (the whole file if empty).

    A dotted section (``participants.mass``) walks nested keys.
    """
    if not config_file:
        if config_section:
            raise ConfigurationError("parameter 'config_section' is set but 'config_file' is not")
        return {}
    path = Path(config_file)
    try:
        document = safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as error:
        raise ConfigurationError(f"parameter 'config_file': cannot read {path}: {error}") from None
    section: Any = document
    for key in [k for k in config_section.split(".") if k]:
        if not isinstance(section, dict) or key not in section:
            raise ConfigurationError(
                f"parameter 'config_section': file {path} has no section '{config_section}'"
            )
        section = section[key]
    if section is None:
        return {}
    if not isinstance(section, dict):
        raise ConfigurationError(
            f"section '{config_section}' of {path} must be a mapping, got {type(section).__name__}"
        )
    return section


class _InputBuffer:
    """Records received on one input topic, keyed by index; checks the index sequence
    (0, then every ``every`` steps: the coupling step of the topic's producer)."""

    def __init__(self, port, every: int = 1):
        self.port = port
        self.every = every
        self.next_index = 0
        self.records: dict[int, Any] = {}

    def accept(self, record: Any) -> None:
        index = int(record.step) if hasattr(record, "step") else 0  # latched: no index
        if index != self.next_index:
            raise StepError(
                f"input {self.port.topic}: expected index {self.next_index}, received {index}"
            )
        self.records[index] = record
        self.next_index = index + self.every


class LockstepNode(Node):
    def __init__(self, participant_class: type[Participant] | None, node_name: str):
        super().__init__(node_name)
        self.name = self.get_name()
        self._run_id = ""
        #: The text of a configuration error (bad parameter, section, participant refusing
        #: its configuration): the node then only reports it (report_configuration_error).
        self.configuration_error: str | None = None
        try:
            self._configure_participant(participant_class)
        except (ConfigurationError, ValueError, ParameterException) as error:
            self.configuration_error = str(error)
            self._done_publisher = self.create_publisher(StepDone, STEP_DONE_TOPIC, LOOP_QOS)
            self._done_encoder = StepDoneEncoder("", self.name)
            return

        self._done_publisher = self.create_publisher(StepDone, STEP_DONE_TOPIC, LOOP_QOS)
        # control messages travel as CDR built and read by control_cdr (raw subscription,
        # serialized publish): no generated message objects on the step's critical path
        self._step_subscription = create_draining_subscription(
            self, StepCommand, STEP_TOPIC, self._on_command_data, LOOP_QOS, raw=True
        )
        self._output_publishers = {}
        # outputs are published as CDR built from the record, inputs are read from raw
        # subscriptions (record_cdr): no generated message objects per step
        self._encoders = {}
        self._decoders = {}
        for port in self.participant.outputs:
            message_class = ros_message_class(port.type_name)
            self._output_publishers[port.topic] = self.create_publisher(
                message_class, port.topic, qos_for(port.topic)
            )
            self._encoders[port.topic] = record_encoder(port.type_name)
        self._inputs: dict[str, _InputBuffer] = {}
        self._input_subscriptions = []
        for port in self.participant.inputs:
            self._inputs[port.topic] = _InputBuffer(port, self._input_every[port.topic])
            self._decoders[port.topic] = record_decoder(port.type_name)
            self._input_subscriptions.append(
                create_draining_subscription(
                    self,
                    ros_message_class(port.type_name),
                    port.topic,
                    lambda data, topic=port.topic: self._on_input(topic, data),
                    qos_for(port.topic),
                    raw=True,
                )
            )
        # READY announces the names the ports resolve to (a remap `-r /tankcar/x:=/y`
        # applies to the publisher or subscription, and the coordinator's schedule and the
        # recorder must see the topic that is actually used)
        ready: dict[str, Any] = {"coupling_steps": self.every} if self.every > 1 else {}
        self._ports_json = json.dumps(
            {
                **ready,
                "inputs": [
                    dict(p.describe(), topic=s.topic_name)
                    for p, s in zip(self.participant.inputs, self._input_subscriptions, strict=True)
                ],
                "outputs": [
                    dict(p.describe(), topic=self._output_publishers[p.topic].topic_name)
                    for p in self.participant.outputs
                ],
            }
        )
        self._initialize_ports = expected_outputs(self.participant, phase_initialize=True)
        self._step_ports = expected_outputs(self.participant, phase_initialize=False)
        self._pending: StepCommandFields | None = None
        self._last_handled: tuple[int, int] | None = None  # (phase, step)
        # the run this node serves: given (tankcar run), else the first INITIALIZE's
        self._expected_run_id = self._given_run_id
        self._run_id = self._expected_run_id
        self._unchecked_inputs: list[tuple[str, Any]] = []  # before the run id is known
        self.dropped = DroppedMessages(self.get_logger().warning)
        self._done_encoder = StepDoneEncoder(self._run_id, self.name)
        self._command_decoder = StepCommandDecoder()
        self._started = False
        self._failed = False
        self.exit_code: int | None = None
        self._last_command_time = time.monotonic()
        self._ready_timer = wall_timer(self, READY_PERIOD_S, self._announce_ready)
        # safety net for samples the executor did not announce (ros_runtime.take_all)
        self._drain_timer = wall_timer(self, 0.1, self._drain)
        self._watch_timer = (
            wall_timer(self, 1.0, self._watch) if self.command_timeout_s > 0 else None
        )

    def _configure_participant(self, participant_class: type[Participant] | None) -> None:
        """Declare the parameters, read the section, configure the participant.

        Every parameter is typed, described, bounded and read-only
        (:mod:`tankcar_cosim.ros.ros_parameters`), and shows the value used: the given one,
        else the section's, else the default, else what the participant resolved itself.
        A given parameter that is not declared is refused, naming the known ones.
        """
        where = f"node {self.get_name()}"
        check_topic_names(self)
        standard = STANDARD_SPECS
        if participant_class is None:
            standard = (CLASS_SPEC, *STANDARD_SPECS)
            dotted = given_parameters(self).get("participant_class", "")
            if not dotted:
                raise ConfigurationError("parameter 'participant_class' is required")
            participant_class = load_participant_class(str(CLASS_SPEC.coerce(dotted, where)))
        specs = participant_class.parameters
        for spec in specs:
            if spec.name in STANDARD_PARAMETERS or spec.name == CLASS_SPEC.name:
                raise ConfigurationError(f"parameter name '{spec.name}' is reserved")
        refuse_unknown(
            self,
            [spec.name for spec in (*standard, *specs)],
            f"{where} (participant class {participant_class.__name__})",
        )
        values = declare_all(self, standard, where)
        self.name = values["participant_name"] or self.get_name()
        self.command_timeout_s = values["command_timeout_s"]
        self._given_run_id = values["run_id"]
        self._input_senders = self._senders_of_inputs(
            participant_class, values["data_senders"], values["run_participants"]
        )
        coupling_steps = parse_coupling_steps(values["coupling_steps"])
        self.every = coupling_steps.get(self.name, 1)
        check_coarse_participant(
            self.name, participant_class.inputs, participant_class.outputs, self.every
        )
        producers = {
            entry.partition("=")[0]: entry.partition("=")[2] for entry in values["data_senders"]
        }
        #: {input topic: coupling step of its producer} (held between its steps)
        self._input_every = {
            port.topic: coupling_steps.get(
                producers.get(port.topic) or default_producer(port.topic) or "", 1
            )
            for port in participant_class.inputs
        }
        section = load_section(values["config_file"], values["config_section"])
        names = {spec.name for spec in specs}
        explicit = {n: v for n, v in given_parameters(self).items() if n in names}
        config = build_config(participant_class, section, explicit, where)
        self.participant = participant_class()
        self.participant.name = self.name
        self.participant.configure(config)
        resolved = self.participant.resolved_parameters()
        for spec in specs:
            value = config.get(spec.name)
            if value is None and resolved.get(spec.name) is not None:
                value = spec.coerce(resolved[spec.name], f"{where}, resolved")
            declare(self, spec, value)

    @staticmethod
    def _senders_of_inputs(participant_class, entries, run_participants) -> dict:
        """{input topic: expected sender} (data_header.foreign_reason's ``senders``): the
        ``data_senders`` entry, else any of ``run_participants`` (a run whose producer of
        the topic plays no registry role, e.g. the open-loop replay), else (a node started
        by hand) the registry's producer role, else None (anyone: only the run id is
        checked)."""
        given = {}
        for entry in entries:
            topic, separator, sender = entry.partition("=")
            if not separator or not topic.startswith("/") or not sender:
                raise ConfigurationError(
                    f"parameter 'data_senders': entry {entry!r} is not TOPIC=PARTICIPANT"
                )
            given[topic] = sender
        senders = {}
        for port in participant_class.inputs:
            senders[port.topic] = (
                given.get(port.topic)
                or (set(run_participants) or None)
                or default_producer(port.topic)
            )
        return senders

    def report_configuration_error(self, timeout_s: float = CONFIGURATION_REPORT_S) -> None:
        """Tell the coordinator: StepDone(INITIALIZE, step 0, ERROR, "configuration error:
        ..."), so that it aborts the run at once with this text as the reason instead of
        waiting for its start timeout. Waits (at most ``timeout_s``) until a coordinator's
        subscription is matched, and until it acknowledged the message (transient local
        would deliver it to a later reader only while this node lives)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline and not any(
            info.node_name == "coordinator"
            for info in self.get_subscriptions_info_by_topic(STEP_DONE_TOPIC)
        ):
            time.sleep(0.05)
        self._send_done(
            0,
            CommandRecord.PHASE_INITIALIZE,
            DoneRecord.STATUS_ERROR,
            f"configuration error: {self.configuration_error}",
        )
        remaining = max(0.5, deadline - time.monotonic())
        self._done_publisher.wait_for_all_acked(Duration(seconds=remaining))

    def flush_publishers(self, timeout_s: float = 2.0) -> None:
        """Wait until every subscriber acknowledged what this node published (the recorder
        must get the last StepDone before this DDS participant disappears)."""
        for publisher in (self._done_publisher, *self._output_publishers.values()):
            publisher.wait_for_all_acked(Duration(seconds=timeout_s))

    # --- READY -------------------------------------------------------------------------------

    def _matched(self) -> bool:
        if self._step_subscription.get_publisher_count() == 0:
            return False
        return all(s.get_publisher_count() > 0 for s in self._input_subscriptions)

    def _announce_ready(self) -> None:
        if self._started:
            self._ready_timer.cancel()
            return
        if self._matched():
            self._send_done(
                0, CommandRecord.PHASE_INITIALIZE, DoneRecord.STATUS_READY, self._ports_json
            )

    def _drain(self) -> None:
        for subscription in (self._step_subscription, *self._input_subscriptions):
            take_all(subscription, subscription.callback)

    def _watch(self) -> None:
        if self._started and time.monotonic() - self._last_command_time > self.command_timeout_s:
            self.get_logger().error(
                f"no StepCommand for {self.command_timeout_s} s: coordinator gone? exiting"
            )
            self.exit_code = EXIT_FAILED

    # --- protocol ------------------------------------------------------------------------------

    def _send_done(self, step: int, phase: int, status: int, text: str = "", compute_ns=0):
        encoder = self._done_encoder
        if encoder.run_id != self._run_id:
            encoder = self._done_encoder = StepDoneEncoder(self._run_id, self.name)
        data = encoder.encode(step, phase, status, text, time.time_ns(), compute_ns)
        if TRACE.enabled:
            TRACE.stamp("done_publish", step)
        self._done_publisher.publish(data)
        if TRACE.enabled:
            TRACE.stamp("done_published", step)

    def _error(self, text: str) -> None:
        """Report an error for the command in progress (or the last one) and wait for ABORT."""
        if self._failed:
            return
        self._failed = True
        phase, step = self._last_handled or (CommandRecord.PHASE_INITIALIZE, 0)
        if self._pending is not None:
            phase, step = self._pending.phase, self._pending.step
        self.get_logger().error(f"participant {self.name}: {text}")
        self._send_done(step, phase, DoneRecord.STATUS_ERROR, text)
        self._pending = None

    def _on_command_data(self, data: bytes) -> None:
        try:
            command = self._command_decoder.decode(data)
        except ValueError as error:  # ControlCdrError
            self.dropped.drop(STEP_TOPIC, MALFORMED, str(error))
            return
        self._on_command(command)

    def _on_command(self, command: StepCommandFields) -> None:
        if TRACE.enabled:
            TRACE.stamp("command_received", command.step)
        own_run = self._expected_run_id or (self._run_id if self._started else "")
        if own_run and command.run_id != own_run:
            self.dropped.drop(
                STEP_TOPIC, FOREIGN, f"command of run {command.run_id!r} (serving {own_run!r})"
            )
            return
        self._last_command_time = time.monotonic()
        if (
            command.phase == CommandRecord.PHASE_STEP
            and not is_stepped(command.step, self.every)
            and self._started
            and command.step < self._next_step()
        ):
            return  # a step between two of this participant's (multirate): not its own
        if command.phase in (CommandRecord.PHASE_END, CommandRecord.PHASE_ABORT):
            if command.phase == CommandRecord.PHASE_ABORT:
                self.get_logger().warning(f"run aborted: {command.reason}")
            if self._failed:
                self.exit_code = EXIT_FAILED
            elif command.phase == CommandRecord.PHASE_END:
                self.exit_code = EXIT_OK
            else:
                self.exit_code = EXIT_ABORTED
            return
        if self._failed:
            return
        key = (command.phase, command.step)
        if key == self._last_handled or (
            self._pending is not None and key == (self._pending.phase, self._pending.step)
        ):
            return  # a repeated sample (transient local on reconnection): already handled
        if not self._started:
            if command.phase != CommandRecord.PHASE_INITIALIZE:
                self.dropped.drop(
                    STEP_TOPIC,
                    OUT_OF_SEQUENCE,
                    f"first command is phase {command.phase} step {command.step} of run "
                    f"{command.run_id!r}, expected INITIALIZE",
                )
                return
            self._started = True
            self._run_id = command.run_id
            unchecked, self._unchecked_inputs = self._unchecked_inputs, []
            for topic, record in unchecked:
                self._accept_input(topic, record, self._run_id)
        else:
            expected = self._next_step()
            if command.phase != CommandRecord.PHASE_STEP or command.step != expected:
                self.dropped.drop(
                    STEP_TOPIC,
                    OUT_OF_SEQUENCE,
                    f"command phase {command.phase} step {command.step} (expected STEP {expected})",
                )
                return
        self._pending = command
        if PROFILE.enabled and command.step == 0 and command.phase == CommandRecord.PHASE_STEP:
            PROFILE.mark()
        self._try_run()

    def _next_step(self) -> int:
        """The step this node answers next: after INITIALIZE the end of its first window,
        then one window further each time."""
        if self._last_handled is None:
            return self.every - 1
        if self._last_handled[0] == CommandRecord.PHASE_INITIALIZE:
            return self.every - 1
        return self._last_handled[1] + self.every

    def _on_input(self, topic: str, data: bytes) -> None:
        if self._failed:
            return
        try:
            record = self._decoders[topic].decode(data)
        except Exception as error:  # noqa: BLE001 - undecodable: whoever sent it
            self.dropped.drop(topic, MALFORMED, f"{type(error).__name__}: {error}")
            return
        own_run = self._expected_run_id or self._run_id
        if not own_run:  # run id not given and no INITIALIZE yet: checked once it comes
            if len(self._unchecked_inputs) >= UNCHECKED_INPUTS_MAX:
                self.dropped.drop(topic, OUT_OF_SEQUENCE, "too many inputs before INITIALIZE")
            else:
                self._unchecked_inputs.append((topic, record))
            return
        self._accept_input(topic, record, own_run)

    def _accept_input(self, topic: str, record: Any, own_run: str) -> None:
        senders = self._input_senders.get(topic)
        if record.run_id != own_run or (senders is not None and record.sender != senders):
            problem = foreign_reason(record, own_run, senders)
            if problem:
                self.dropped.drop(topic, FOREIGN, problem)
                return
        try:
            self._inputs[topic].accept(record)
        except StepError as error:
            self.dropped.drop(topic, OUT_OF_SEQUENCE, str(error))
            return
        try:
            check_record(record, topic)
        except ValueError as error:
            # the input this node waits for is not finite: refused with an error naming the
            # field (SPEC 3.6), never computed with
            self._error(str(error))
            return
        self._try_run()

    def _gather(self, command: StepCommandFields) -> dict[str, Any] | None:
        initialize = command.phase == CommandRecord.PHASE_INITIALIZE
        gathered = {}
        for topic, buffer in self._inputs.items():
            port = buffer.port
            if initialize and not port.needed_at_initialize:
                continue
            if not initialize and port.latched:
                continue
            if initialize or port.latched:
                record = buffer.records.get(0)
            elif port.window:
                records = [
                    buffer.records.get(held_index(i, buffer.every))
                    for i in window_indices(command.step, port.offset, self.every)
                ]
                record = None if any(r is None for r in records) else tuple(records)
            else:
                record = buffer.records.get(held_index(command.step + port.offset, buffer.every))
            if record is None:
                return None
            gathered[topic] = record
        return gathered

    def _try_run(self) -> None:
        command = self._pending
        if command is None:
            return
        inputs = self._gather(command)
        if inputs is None:
            return  # wait for the missing inputs
        self._pending = None
        initialize = command.phase == CommandRecord.PHASE_INITIALIZE
        started = time.perf_counter_ns()
        k = int(command.step)
        try:
            ports = self._initialize_ports if initialize else self._step_ports
            if initialize:
                result = as_step_result(self.participant.initialize(command.t_ns, inputs))
            else:
                result = as_step_result(  # over the window (multirate): from its start
                    self.participant.do_step(
                        k,
                        command.t_ns - (self.every - 1) * command.dt_ns,
                        self.every * command.dt_ns,
                        inputs,
                    )
                )
            index_of = {t: (0 if initialize else k + p.offset) for t, p in ports.items()}
            check_outputs(self.name, ports, result.outputs, index_of)
            for topic in ports:  # the data header (data_header): this run, this node
                stamp(result.outputs[topic], self._run_id, self.name)
            messages = [
                (topic, self._encoders[topic].encode(result.outputs[topic])) for topic in ports
            ]
        except Exception as error:  # the participant's failure is reported, not raised
            self._pending = command
            what = "INITIALIZE" if initialize else f"step {k}"
            self._error(f"{type(error).__name__} at {what}: {error}")
            return
        if TRACE.enabled:
            TRACE.stamp("outputs_publish", k)
        for topic, message in messages:
            self._output_publishers[topic].publish(message)
        for buffer in self._inputs.values():  # keep only what a later step can still need
            # the oldest index the next window can want: held, and not beyond k (single rate)
            oldest = min(
                k, held_index(max(0, k + 1 + buffer.port.offset - self.every), buffer.every)
            )
            for index in [i for i in buffer.records if i < oldest]:
                del buffer.records[index]
        self._last_handled = (command.phase, command.step)
        status = DoneRecord.STATUS_END if result.end_of_run else DoneRecord.STATUS_OK
        self._send_done(k, command.phase, status, result.message, time.perf_counter_ns() - started)


def _spec_usage(spec: ParameterSpec) -> str:
    default = "not set" if spec.default is None else repr(spec.default)
    limits = []
    if spec.minimum is not None or spec.maximum is not None:
        low = "-inf" if spec.minimum is None else spec.minimum
        high = "inf" if spec.maximum is None else spec.maximum
        limits.append(f"range [{low}, {high}]")
    if spec.choices:
        limits.append("one of " + "|".join(str(c) for c in spec.choices))
    extra = "".join(f", {limit}" for limit in limits)
    return f"{spec.name} ({spec.type.__name__}, default {default}{extra}): {spec.description}"


def participant_usage(participant_class: type[Participant] | None) -> str:
    """``--help`` text of a participant node: what it is, its parameters and its ports."""
    if participant_class is None:
        return (
            "A lockstep participant whose class is given by the parameter participant_class "
            "(package.module:Class).\n\nStandard parameters: participant_class, "
            "participant_name, config_file, config_section, command_timeout_s."
        )
    lines = [(participant_class.__doc__ or participant_class.__name__).strip(), ""]
    lines.append("Parameters (declared by the participant; read-only once the node runs):")
    for spec in participant_class.parameters:
        lines.append(f"  {_spec_usage(spec)}")
    lines.append("Standard parameters:")
    for spec in STANDARD_SPECS:
        lines.append(f"  {_spec_usage(spec)}")
    lines.append("Unknown parameters are refused.")
    for label, ports in (
        ("Inputs", participant_class.inputs),
        ("Outputs", participant_class.outputs),
    ):
        lines.append(f"{label}:")
        for port in ports:
            extra = " latched" if port.latched else f" offset {port.offset}"
            lines.append(f"  {port.topic} ({port.type_name},{extra})")
    return "\n".join(lines)


def _node_name_from(participant_class: type[Participant] | None) -> str:
    return participant_class.name if participant_class is not None else "participant"


def run_participant(
    participant_class: type[Participant] | None, argv: list[str] | None = None
) -> int:
    """Run one participant as a lockstep node until END/ABORT/signal; the exit code."""
    flag, _ = init_ros(argv, usage=participant_usage(participant_class))
    return node_main(lambda holder: _run_node(participant_class, argv, flag, holder))


def _run_node(participant_class, argv, flag, holder: list) -> int:
    arguments = sys.argv if argv is None else argv
    remapped = [a.split(":=", 1)[1] for a in arguments if str(a).startswith("__node:=")]
    label = remapped[-1] if remapped else _node_name_from(participant_class)
    try:
        flag.immediate = True  # a signal while the model is built ends the node at once
        try:
            node = LockstepNode(participant_class, _node_name_from(participant_class))
        except (ConfigurationError, ValueError) as error:
            return fail(f"configuration error: {error}", label)
        holder.append(node)
        label = node.name
        if node.configuration_error is not None:
            code = fail(f"configuration error: {node.configuration_error}", label)
            node.report_configuration_error()
            return code
        flag.immediate = False
        spin(node, lambda: node.exit_code is not None, flag)
        node.flush_publishers()
        if node.dropped.total:
            print(f"{label}: {node.dropped.summary()}", file=sys.stderr, flush=True)
        if flag.signum is not None:
            if node._started and node.exit_code is None and not node._failed:
                node._send_done(
                    (node._last_handled or (0, 0))[1],
                    CommandRecord.PHASE_STEP,
                    DoneRecord.STATUS_ERROR,
                    f"participant {node.name} ended by {flag.name}",
                )
                node._done_publisher.wait_for_all_acked(Duration(seconds=1.0))
            return flag.exit_code
        return int(node.exit_code)
    except KeyboardInterrupt:  # pragma: no cover - the handlers replace it
        return 130


def participant_node_main(argv: list[str] | None = None) -> int:
    """Console script ``participant_node``: the class comes from parameter participant_class."""
    return run_participant(None, argv)


def main() -> None:
    sys.exit(participant_node_main())


if __name__ == "__main__":
    main()
