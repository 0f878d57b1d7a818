"""The coordinator node: owns the simulated clock and steps the participants in lockstep.

Protocol (SPEC 4.3, docs/cosim.md "Protocol"):

1. wait (``start_timeout_s``) until every participant of ``required_participants`` has
   announced READY, and, when ``require_recorder``, until the recorder is READY and
   records every output topic the participants declared; check the declared ports
   (:func:`tankcar_cosim.schedule.build_schedule`: producers, offsets, cycles);
2. publish RunInfo (transient local) and StepCommand(INITIALIZE, 0); wait for StepDone(OK)
   of every required participant;
3. for k = 0, 1, ...: publish StepCommand(STEP, k) and /clock(t_k = k dt, integer ns),
   wait for StepDone(k) of every required participant stepped at k (one coupled every N
   macro steps, parameter ``coupling_steps``: at k = jN - 1 only, :mod:`tankcar_cosim.multirate`;
   its READY must announce the same N) (and, so that the recorder never
   falls behind by more than ``recorder_window`` steps, its acknowledgement of k - window);
4. after step N-1 (N = ceil(end_time / dt)) or a StepDone(END): wait for the recorder to
   acknowledge every step, publish StepCommand(END, N); else, on StepDone(ERROR), a step
   or start timeout, or SIGINT/SIGTERM, publish StepCommand(ABORT, reason naming who
   failed at which step); then wait (``close_timeout_s``) for the recorder to confirm the
   bag is closed, and exit (0 END, 1 aborted by a failure, 130/143 by a signal).

Progress lines ``progress step=<k> t_ns=<t> wall_s=<s>`` go to stdout (the runner shows
them); the final line is ``result END|ABORT <reason>``. When stdout breaks (its reader,
``tankcar run``, was killed) the run is aborted: nobody else would end it, and the other
nodes would wait for commands for ever.
"""

from __future__ import annotations

import json
import math
import os
import socket
import sys
import time
import uuid
from pathlib import Path
from typing import Any

import yaml
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException
from rclpy.node import Node
from rosgraph_msgs.msg import Clock

from tankcar_cosim.control_cdr import (
    StepCommandEncoder,
    StepDoneDecoder,
    StepDoneFields,
    encode_clock,
)
from tankcar_cosim.dropped_messages import FOREIGN, MALFORMED, OUT_OF_SEQUENCE, DroppedMessages
from tankcar_cosim.messages import StepCommand as CommandRecord
from tankcar_cosim.messages import StepDone as DoneRecord
from tankcar_cosim.multirate import is_stepped, parse_coupling_steps
from tankcar_cosim.participant import ConfigurationError, ParameterSpec, Port
from tankcar_cosim.ros.lockstep_node import check_topic_names
from tankcar_cosim.ros.qos import CLOCK_QOS, LOOP_QOS
from tankcar_cosim.ros.ros_parameters import declare_all, refuse_unknown
from tankcar_cosim.ros.ros_runtime import (
    EXIT_FAILED,
    EXIT_OK,
    PROFILE,
    RECORDER_NAME,
    TRACE,
    create_draining_subscription,
    fail,
    init_ros,
    node_main,
    spin,
    take_all,
    wall_timer,
)
from tankcar_cosim.scenario import RUN_BOUNDS
from tankcar_cosim.schedule import ParticipantPorts, ScheduleError, build_schedule
from tankcar_cosim.topics import CLOCK_TOPIC, RUN_INFO_TOPIC, STEP_DONE_TOPIC, STEP_TOPIC
from tankcar_msgs.msg import RunInfo, StepCommand, StepDone

PROGRESS_PERIOD_S = 0.5

WAIT_READY, INITIALIZING, STEPPING, FINISHING, CLOSING, DONE = range(6)


def say(text: str) -> bool:
    """Print a line to stdout; False when nobody reads it any more (broken pipe).

    After a broken pipe stdout goes to /dev/null (file descriptor level, so that what is
    still buffered, and Python's flush at exit, do not fail again).
    """
    try:
        print(text, flush=True)
        return True
    except BrokenPipeError:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        os.close(devnull)
        return False


_STEP_MS = RUN_BOUNDS["macro_step_ms"]
_TIMEOUT_S = RUN_BOUNDS["step_timeout_s"]
#: The coordinator's parameters (docs/cosim.md "Protocol"); bounds as the scenario's run keys.
PARAMETERS = (
    ParameterSpec("macro_step_ms", 2.0, float, "macro step [ms]", *_STEP_MS),
    ParameterSpec(
        "macro_step_ns",
        0,
        int,
        "macro step [ns]; wins over macro_step_ms when > 0",
        0,
        round(_STEP_MS[1] * 1e6),
    ),
    ParameterSpec(
        "end_time_s",
        0.0,
        float,
        "end of simulated time [s]; 0: a participant ends the run",
        0.0,
        RUN_BOUNDS["end_time_s"][1],
    ),
    ParameterSpec(
        "required_participants", [], list, "names of the participants to step", item_type=str
    ),
    ParameterSpec(
        "coupling_steps",
        [],
        list,
        "PARTICIPANT=N: stepped every N macro steps (others: every step)",
        item_type=str,
    ),
    ParameterSpec("require_recorder", False, bool, "wait for the recorder and its acks"),
    ParameterSpec("start_timeout_s", 30.0, float, "wait for READY at most [s]", *_TIMEOUT_S),
    ParameterSpec("step_timeout_s", 10.0, float, "wait for a step at most [s]", *_TIMEOUT_S),
    ParameterSpec("close_timeout_s", 10.0, float, "wait for the bag's closing [s]", *_TIMEOUT_S),
    ParameterSpec("recorder_window", 20, int, "recorder lag allowed [steps]", 1, 100_000),
    ParameterSpec("run_info_file", "", str, "YAML file with RunInfo fields"),
    ParameterSpec("run_id", "", str, "run id ('': a random one)"),
    ParameterSpec(
        "abort_reason_file",
        "",
        str,
        "file whose text, when present, is the reason of an abort by SIGINT/SIGTERM",
    ),
)


class Coordinator(Node):
    def __init__(self):
        super().__init__("coordinator")
        where = f"node {self.get_name()}"
        check_topic_names(self)
        refuse_unknown(self, [spec.name for spec in PARAMETERS], where)
        values = declare_all(self, PARAMETERS, where)
        macro_step_ms = values["macro_step_ms"]
        macro_step_ns = values["macro_step_ns"]
        end_time_s = values["end_time_s"]
        self.required = [str(n) for n in values["required_participants"]]
        self.require_recorder = values["require_recorder"]
        self.start_timeout_s = values["start_timeout_s"]
        self.step_timeout_s = values["step_timeout_s"]
        self.close_timeout_s = values["close_timeout_s"]
        self.recorder_window = values["recorder_window"]
        run_info_file = values["run_info_file"]
        self.abort_reason_file = values["abort_reason_file"]
        self.run_id = values["run_id"] or uuid.uuid4().hex
        if macro_step_ns <= 0:
            if not (math.isfinite(macro_step_ms) and macro_step_ms > 0):
                raise ConfigurationError(f"parameter 'macro_step_ms' must be > 0: {macro_step_ms}")
            macro_step_ns = round(macro_step_ms * 1_000_000)
        self.dt_ns = int(macro_step_ns)
        if not (math.isfinite(end_time_s) and end_time_s >= 0):
            raise ConfigurationError(f"parameter 'end_time_s' must be >= 0: {end_time_s}")
        self.end_time_ns = round(end_time_s * 1e9)
        self.n_steps = math.ceil(self.end_time_ns / self.dt_ns) if self.end_time_ns else None
        if not self.required:
            raise ConfigurationError("parameter 'required_participants' must name participants")
        if len(set(self.required)) != len(self.required) or RECORDER_NAME in self.required:
            raise ConfigurationError(
                f"parameter 'required_participants' must be unique names other than "
                f"'{RECORDER_NAME}': {self.required}"
            )
        self.run_info = self._make_run_info(run_info_file)
        self.coupling_steps = parse_coupling_steps(values["coupling_steps"])
        participants = {*self.required, *self.run_info.participant_names}
        unknown = sorted(set(self.coupling_steps) - participants)
        if unknown:
            raise ConfigurationError(
                f"parameter 'coupling_steps': {', '.join(unknown)} not a participant of the "
                f"run ({', '.join(sorted(participants))})"
            )
        if all(self.coupling_steps.get(name, 1) > 1 for name in self.required):
            raise ConfigurationError(
                "parameter 'coupling_steps': at least one required participant must be "
                "stepped every macro step (the macro step is the finest coupling step)"
            )
        # every participant of the run (required or not) and the recorder: a StepDone
        # from any other name is not of this run
        self.known_senders = {*self.required, *self.run_info.participant_names, RECORDER_NAME}
        self.dropped = DroppedMessages(self.get_logger().warning)
        self.foreign_publishers: set[tuple[str, str]] = set()  # (topic, node) warned about
        self.graph_checked = 0.0

        # StepCommand, StepDone and /clock travel as CDR built and read by control_cdr
        # (serialized publish, raw subscription): no message objects per step
        self._command_publisher = self.create_publisher(StepCommand, STEP_TOPIC, LOOP_QOS)
        self._command_encoder = StepCommandEncoder(self.run_id)
        self._done_decoder = StepDoneDecoder()
        self._clock_publisher = self.create_publisher(Clock, CLOCK_TOPIC, CLOCK_QOS)
        self._run_info_publisher = self.create_publisher(RunInfo, RUN_INFO_TOPIC, LOOP_QOS)
        self._done_subscription = create_draining_subscription(
            self, StepDone, STEP_DONE_TOPIC, self._on_done_data, LOOP_QOS, raw=True
        )

        self.state = WAIT_READY
        self.ports: dict[str, ParticipantPorts] = {}
        self.recorder_topics: set[str] = set()
        self.recorder_acked = -1  # highest step the recorder has everything of
        self.recorder_closed = False
        self.k = 0
        self.phase = CommandRecord.PHASE_INITIALIZE
        self.waiting: set[str] = set()
        self.end_requested_by: list[str] = []
        self.result: tuple[int, str] | None = None  # (exit code, reason)
        #: "configuration" when a participant's configuration error aborted the run (the
        #: result line says so: tankcar run then exits 2, a bad scenario)
        self.cause = ""
        self.final_phase = CommandRecord.PHASE_END
        self.started_monotonic = time.monotonic()
        self.phase_started = time.monotonic()
        self.run_started_wall = 0.0
        self.last_progress = 0.0
        self.first_step_wall = time.monotonic()
        self.stepping_wall_s = 0.0
        wall_timer(self, 0.05, self._on_timer)

    def _make_run_info(self, run_info_file: str) -> RunInfo:
        info = RunInfo()
        fields: dict[str, Any] = {}
        if run_info_file:
            try:
                fields = yaml.safe_load(Path(run_info_file).read_text()) or {}
            except (OSError, yaml.YAMLError) as error:
                raise ConfigurationError(f"parameter 'run_info_file': {error}") from None
        info.run_id = self.run_id
        info.scenario_name = str(fields.get("scenario_name", ""))
        info.scenario_yaml = str(fields.get("scenario_yaml", ""))
        info.participant_names = [str(x) for x in fields.get("participant_names", self.required)]
        info.participant_parameters = [str(x) for x in fields.get("participant_parameters", [])]
        info.versions = [str(x) for x in fields.get("versions", [])]
        info.seed = int(fields.get("seed", 0))
        info.macro_step_ns = self.dt_ns
        info.end_time_ns = self.end_time_ns
        info.host = socket.gethostname()
        return info

    # --- messages ------------------------------------------------------------------------------

    def _command(self, phase: int, step: int, reason: str = "") -> None:
        data = self._command_encoder.encode(
            phase, step, step * self.dt_ns, self.dt_ns, reason, time.time_ns()
        )
        if TRACE.enabled:
            TRACE.stamp("command_publish", step)
        self._command_publisher.publish(data)
        if TRACE.enabled:
            TRACE.stamp("command_published", step)

    def _on_done_data(self, data: bytes) -> None:
        try:
            done = self._done_decoder.decode(data)
        except ValueError as error:  # ControlCdrError: never fatal, whoever sent it
            self.dropped.drop(STEP_DONE_TOPIC, MALFORMED, str(error))
            return
        self._on_done(done)

    def _on_done(self, done: StepDoneFields) -> None:
        name = done.participant
        if TRACE.enabled:
            TRACE.stamp(f"done_received:{name}", done.step)
        if name not in self.known_senders:
            self.dropped.drop(STEP_DONE_TOPIC, FOREIGN, f"sender {name!r} is not of this run")
            return
        if done.status == DoneRecord.STATUS_READY:
            # READY carries the run id the node was given, or none (started by hand)
            if done.run_id not in ("", self.run_id):
                self.dropped.drop(STEP_DONE_TOPIC, FOREIGN, f"READY of run {done.run_id!r}")
            elif self.state == WAIT_READY:
                self._on_ready(name, done.message)
            return
        if (
            self.state == WAIT_READY
            and done.status == DoneRecord.STATUS_ERROR
            and name in self.required
            and done.run_id in ("", self.run_id)
        ):
            # a participant that cannot start (its configuration, lockstep_node's
            # report_configuration_error) announces it like READY, before any run id
            self.cause = "configuration" if done.message.startswith("configuration") else ""
            self._abort(f"participant {name} failed before start: {done.message}")
            return
        if done.run_id != self.run_id:
            self.dropped.drop(STEP_DONE_TOPIC, FOREIGN, f"{name}'s answer to run {done.run_id!r}")
            return
        if name == RECORDER_NAME:
            if done.phase in (CommandRecord.PHASE_END, CommandRecord.PHASE_ABORT):
                self.recorder_closed = True
            elif done.status == DoneRecord.STATUS_ERROR:
                self._abort(f"recorder failed: {done.message}")
            elif done.phase == CommandRecord.PHASE_STEP:
                self.recorder_acked = max(self.recorder_acked, int(done.step))
            self._advance()
            return
        if done.status == DoneRecord.STATUS_ERROR:
            what = (
                "INITIALIZE"
                if done.phase == CommandRecord.PHASE_INITIALIZE
                else (f"step {done.step}")
            )
            self._abort(f"participant {name} failed at {what}: {done.message}")
            return
        if self.state not in (INITIALIZING, STEPPING):
            return
        if done.phase != self.phase or done.step != self.k or name not in self.waiting:
            if name in self.required:  # not waited for: a repeat, or not (yet) commanded
                self.dropped.drop(
                    STEP_DONE_TOPIC,
                    OUT_OF_SEQUENCE,
                    f"{name}: phase {done.phase} step {done.step} while waiting for phase "
                    f"{self.phase} step {self.k}",
                )
            return
        self.waiting.discard(name)
        if done.status == DoneRecord.STATUS_END:
            self.end_requested_by.append(name)
        self._advance()

    def _on_ready(self, name: str, message: str) -> None:
        try:
            description = json.loads(message) if message else {}
        except json.JSONDecodeError:
            description = {}
        if name == RECORDER_NAME:
            self.recorder_topics = set(description.get("recording", []))
            return
        announced = int(description.get("coupling_steps", 1))
        expected = self.coupling_steps.get(name, 1)
        if announced != expected:
            self._abort(
                f"participant {name} announces a coupling step of {announced} macro step(s), "
                f"the run has {expected} (parameter coupling_steps)"
            )
            return
        try:
            self.ports[name] = ParticipantPorts(
                name,
                tuple(Port.from_description(d) for d in description.get("inputs", [])),
                tuple(Port.from_description(d) for d in description.get("outputs", [])),
            )
        except (ValueError, KeyError) as error:
            self._abort(f"participant {name} announced invalid ports: {error}")

    # --- state machine ---------------------------------------------------------------------------

    def _all_ready(self) -> bool:
        if any(name not in self.ports for name in self.required):
            return False
        if self.require_recorder:
            outputs = {p.topic for n in self.required for p in self.ports[n].outputs}
            if not outputs <= self.recorder_topics:
                return False
        return True

    def _start(self) -> None:
        try:
            build_schedule([self.ports[name] for name in self.required])
        except ScheduleError as error:
            self._abort(f"the participants' ports do not form a lockstep: {error}")
            return
        self._warn_about_foreign_publishers()
        self.run_info.start_wall_time_ns = time.time_ns()
        self._run_info_publisher.publish(self.run_info)
        self.state = INITIALIZING
        self.phase = CommandRecord.PHASE_INITIALIZE
        self.k = 0
        self.waiting = set(self.required)
        self.phase_started = time.monotonic()
        self.run_started_wall = time.monotonic()
        self._command(CommandRecord.PHASE_INITIALIZE, 0)

    def _warn_about_foreign_publishers(self) -> None:
        """Warn (once per topic and node) about nodes that publish on the run's topics
        without being their producer: checked at the start, every second of the run and at
        its end (a node's name can reach the graph after its publishers). Their samples are
        refused only when foreign, malformed or out of sequence (docs/cosim.md,
        "Isolation"): data samples carry no sender, so one with the right index could be
        taken for the producer's."""
        self.graph_checked = time.monotonic()
        expected = {STEP_TOPIC: {self.get_name()}, RUN_INFO_TOPIC: {self.get_name()}}
        expected[STEP_DONE_TOPIC] = set(self.known_senders)
        for name in self.required:
            for port in self.ports[name].outputs:
                expected.setdefault(port.topic, set()).add(name)
        for topic, producers in expected.items():
            try:
                nodes = {info.node_name for info in self.get_publishers_info_by_topic(topic)}
            except Exception:  # noqa: BLE001 - a diagnostic only: never in the way of a run
                return
            others = sorted(
                node
                for node in nodes - producers - {"_NODE_NAME_UNKNOWN_"}
                if (topic, node) not in self.foreign_publishers
            )
            self.foreign_publishers.update((topic, node) for node in others)
            if others:
                self.get_logger().warning(
                    f"{topic} has publishers besides {', '.join(sorted(producers))}: "
                    f"{', '.join(others)} (their messages are checked, see docs/cosim.md, "
                    f"Isolation)"
                )

    def _recorder_ok_for(self, step: int) -> bool:
        return not self.require_recorder or self.recorder_acked >= step

    def _advance(self) -> None:
        """Start the next step (or finish) if everything the current one needs is in."""
        if self.state in (INITIALIZING, STEPPING) and not self.waiting:
            last = self.k if self.state == STEPPING else -1
            steps_done = last + 1
            if self.end_requested_by or (self.n_steps is not None and steps_done >= self.n_steps):
                self.state = FINISHING
                self.k = steps_done
                self.phase_started = time.monotonic()
                if self.end_requested_by:
                    self.final_reason = (
                        f"end of run signalled by {', '.join(self.end_requested_by)} at step {last}"
                    )
                else:
                    self.final_reason = "end time reached"
            else:
                next_k = steps_done
                if not self._recorder_ok_for(next_k - 1 - self.recorder_window):
                    return  # let the recorder catch up; the timer retries
                if self.state == INITIALIZING:
                    self.first_step_wall = time.monotonic()
                    PROFILE.mark()
                self.state = STEPPING
                self.phase = CommandRecord.PHASE_STEP
                self.k = next_k
                self.waiting = {
                    n for n in self.required if is_stepped(next_k, self.coupling_steps.get(n, 1))
                }
                self.phase_started = time.monotonic()
                self._command(CommandRecord.PHASE_STEP, next_k)
                self._clock_publisher.publish(encode_clock(next_k * self.dt_ns))
                return
        if self.state == FINISHING and self._recorder_ok_for(self.k - 1):
            self.stepping_wall_s = time.monotonic() - self.first_step_wall
            self._command(CommandRecord.PHASE_END, self.k, self.final_reason)
            self._finish(EXIT_OK, self.final_reason, CommandRecord.PHASE_END)

    def _abort(self, reason: str, recorder_gone: bool = False) -> None:
        if self.state in (CLOSING, DONE):
            return
        self._command(CommandRecord.PHASE_ABORT, self.k, reason)
        self._finish(EXIT_FAILED, reason, CommandRecord.PHASE_ABORT)
        if recorder_gone:
            self.state = DONE  # no bag-closed confirmation will come

    def _finish(self, code: int, reason: str, phase: int) -> None:
        if self.state != WAIT_READY:
            self._warn_about_foreign_publishers()
        # END/ABORT must reach every node before this one may exit (reliable delivery
        # needs the writer alive until the readers acknowledged). Before the start no
        # node holds anything of the run: a short wait (a reader that exits on the ABORT
        # often leaves the wait to its timeout), and tankcar run ends whoever missed it.
        wait_s = 0.5 if self.state == WAIT_READY else 2.0
        self._command_publisher.wait_for_all_acked(Duration(seconds=wait_s))
        self.result = (code, reason)
        self.final_phase = phase
        self.state = CLOSING if self.require_recorder else DONE
        self.phase_started = time.monotonic()

    def _missing_text(self) -> str:
        missing = sorted(self.waiting)
        if self.state == FINISHING or (not missing and self.require_recorder):
            return f"the recorder (acknowledged step {self.recorder_acked})"
        return ", ".join(missing)

    def _on_timer(self) -> None:
        # safety net for samples the executor did not announce (ros_runtime.take_all)
        take_all(self._done_subscription, self._done_subscription.callback)
        now = time.monotonic()
        if self.state == WAIT_READY:
            if self._all_ready():
                self._start()
            elif now - self.started_monotonic > self.start_timeout_s:
                missing = [n for n in self.required if n not in self.ports]
                if self.require_recorder and not missing:
                    missing = [RECORDER_NAME]
                self._abort(
                    f"start timeout ({self.start_timeout_s} s): not READY: {', '.join(missing)}"
                )
            return
        if self.state in (INITIALIZING, STEPPING, FINISHING):
            self._advance()
            if self.state in (INITIALIZING, STEPPING, FINISHING):
                if now - self.phase_started > self.step_timeout_s:
                    what = "INITIALIZE" if self.state == INITIALIZING else f"step {self.k}"
                    missing = self._missing_text()
                    self._abort(
                        f"{what}: no StepDone from {missing} within "
                        f"{self.step_timeout_s} s (participant missing or stuck)",
                        recorder_gone=missing.startswith("the recorder"),
                    )
                    return
            if now - self.graph_checked > 1.0:
                self._warn_about_foreign_publishers()
            if now - self.last_progress > PROGRESS_PERIOD_S:
                self.last_progress = now
                progress = (
                    f"progress step={self.k} t_ns={self.k * self.dt_ns} "
                    f"wall_s={now - self.run_started_wall:.3f}"
                )
                if not say(progress):
                    self._abort(f"stdout closed at step {self.k}: its reader (tankcar run) is gone")
        elif self.state == CLOSING:
            if self.recorder_closed or now - self.phase_started > self.close_timeout_s:
                if not self.recorder_closed:
                    print(
                        "coordinator: the recorder did not confirm the bag closed", file=sys.stderr
                    )
                self.state = DONE

    def signal_abort(self, signal_name: str) -> None:
        """Abort on SIGINT/SIGTERM. What is already received goes first (a participant's
        error that arrived with the signal is the reason), then the text of
        ``abort_reason_file`` when it exists (``tankcar run`` writes there which node
        died before it signals), else the signal."""
        take_all(self._done_subscription, self._done_subscription.callback)
        if self.state in (CLOSING, DONE):
            return
        what = "before start" if self.state == WAIT_READY else f"at step {self.k}"
        cause = ""
        if self.abort_reason_file:
            try:
                cause = Path(self.abort_reason_file).read_text().strip()
            except OSError:
                cause = ""
        if cause:
            self._abort(f"{cause} ({what})")
        else:
            self._abort(f"run interrupted by {signal_name} {what}")


def _cause_field(node: Coordinator) -> str:
    return f"cause={node.cause} " if node.cause else ""


def main(argv: list[str] | None = None) -> int:
    flag, _ = init_ros(argv, usage=__doc__)
    try:
        return node_main(lambda holder: _run(flag, holder))
    finally:
        os.sys.stdout.flush()


def _run(flag, holder: list) -> int:
    try:
        node = Coordinator()
    except (ConfigurationError, ValueError, ParameterException) as error:
        return fail(f"configuration error: {error}", "coordinator")
    holder.append(node)
    spin(node, lambda: node.state == DONE, flag)
    if flag.signum is not None:
        code = flag.exit_code
        node.signal_abort(flag.name)
        flag.signum = None  # a second signal ends the wait for the recorder
        spin(node, lambda: node.state == DONE, flag)
        say(f"result ABORT {_cause_field(node)}{node.result[1]}")
        print(f"coordinator: {node.result[1]}", file=sys.stderr, flush=True)
        return code
    if node.dropped.total:
        print(f"coordinator: {node.dropped.summary()}", file=sys.stderr, flush=True)
    code, reason = node.result
    kind = "END" if node.final_phase == CommandRecord.PHASE_END else "ABORT"
    coupling = "".join(f"{name}:{every} " for name, every in node.coupling_steps.items())
    coupling = f"coupling_steps={coupling.strip().replace(' ', ',')} " if coupling else ""
    say(
        f"result {kind} steps={node.k} stepping_wall_s={node.stepping_wall_s:.6f} "
        f"{coupling}{_cause_field(node)}{reason}"
    )
    if code != EXIT_OK:
        print(f"coordinator: run aborted: {reason}", file=sys.stderr, flush=True)
    return code


def console_main() -> None:
    sys.exit(main())


if __name__ == "__main__":
    console_main()
