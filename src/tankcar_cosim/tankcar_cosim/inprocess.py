"""The in-process runner: the participants in one process, same order and data as a ROS run.

It is the reference a ROS run must match bit for bit, and the fast path for sweeps. It
follows the lockstep protocol of docs/cosim.md without DDS: INITIALIZE (participants in
dependency order), then steps k = 0..N-1 (participants in same-step dependency order,
:mod:`tankcar_cosim.schedule`; a participant with a coupling step of several macro steps
only at the last step of each of its windows, :mod:`tankcar_cosim.multirate`), then END
(or ABORT on an error). Every record a ROS run would carry (RunInfo, StepCommand, /clock,
data, StepDone) goes to an optional ``sink`` (e.g.
:class:`tankcar_cosim.inprocess_bag.BagSink`, which writes the same bag).

No ROS import here.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from tankcar_cosim.data_header import stamp
from tankcar_cosim.messages import Clock, RunInfo, StepCommand, StepDone
from tankcar_cosim.multirate import (
    check_coarse_participant,
    held_index,
    is_stepped,
    window_indices,
    window_start,
)
from tankcar_cosim.participant import (
    Participant,
    Port,
    as_step_result,
    check_outputs,
    expected_outputs,
)
from tankcar_cosim.schedule import ParticipantPorts, build_schedule
from tankcar_cosim.topics import BY_NAME, CLOCK_TOPIC, RUN_INFO_TOPIC, STEP_DONE_TOPIC, STEP_TOPIC

CONTROL_TOPICS = {
    CLOCK_TOPIC: BY_NAME[CLOCK_TOPIC].type,
    STEP_TOPIC: BY_NAME[STEP_TOPIC].type,
    STEP_DONE_TOPIC: BY_NAME[STEP_DONE_TOPIC].type,
    RUN_INFO_TOPIC: BY_NAME[RUN_INFO_TOPIC].type,
}


class Sink(Protocol):
    """Where the runner's records go. A sink may also have ``write_checked(topic, record,
    latched)`` (same arguments): the runner then uses it for the records it has checked or
    built itself, which the sink need not check again (BagSink); a subclass that overrides
    ``write`` alone gets every record through it (:func:`checked_writer`)."""

    def write(self, topic: str, record: Any, latched: bool) -> None: ...


def checked_writer(sink: Any):
    """The sink's ``write_checked``, or None when every record must go through ``write``: a
    sink without it, or a subclass that overrides ``write`` below the class that defines
    ``write_checked`` (it intercepts records in ``write``, e.g. to count or drop them, and
    would silently miss the checked ones)."""
    method = getattr(sink, "write_checked", None)
    if method is None:
        return None
    mro = type(sink).__mro__
    owner_write = next((k for k in mro if "write" in vars(k)), None)
    owner_checked = next((k for k in mro if "write_checked" in vars(k)), None)
    if owner_write is None or owner_checked is None:
        return method  # set on the instance: its own pairing
    return method if issubclass(owner_checked, owner_write) else None


class RunInterruptedError(RuntimeError):
    """The run was stopped from outside (``stop_requested``); the ABORT record is written."""

    def __init__(self, message: str, step: int):
        super().__init__(message)
        self.step = step


class RunAbortedError(RuntimeError):
    """A participant failed: the message names it and the step."""

    def __init__(self, message: str, participant: str, step: int, phase: int):
        super().__init__(message)
        self.participant = participant
        self.step = step
        self.phase = phase


@dataclass
class RunResult:
    steps: int  # number of completed steps N (the last time is N * dt)
    end_reason: str
    history: dict[str, list[Any]] = field(default_factory=dict)


def steps_for(end_time_ns: int, macro_step_ns: int) -> int:
    """Number of steps N so that N * dt covers end_time (ceil; exact when it divides)."""
    return math.ceil(end_time_ns / macro_step_ns)


class InProcessRunner:
    """Run named participants in lockstep in this process.

    ``participants``: sequence of configured :class:`Participant` instances (their
    ``name`` attribute is the participant name). Stop at ``end_time_ns`` (N = ceil(end/dt)
    steps) or when a participant ends the run; at least one of the two must be possible.
    ``stop_requested()`` (optional) is asked before every step: a non-empty text (e.g.
    "SIGINT") ends the run with ABORT("run interrupted by <text> at step k") and
    :class:`RunInterruptedError`, so that a stopped run's bag ends like a ROS run's.
    ``coupling_steps``: {participant name: N macro steps} for the participants coupled at
    a coarser step (:mod:`tankcar_cosim.multirate`); the others are stepped every step.
    """

    def __init__(
        self,
        participants: Sequence[Participant],
        macro_step_ns: int,
        end_time_ns: int | None = None,
        *,
        sink: Sink | None = None,
        run_info: RunInfo | None = None,
        run_id: str = "in-process",
        keep_history: bool = False,
        stop_requested: Callable[[], str] | None = None,
        coupling_steps: Mapping[str, int] | None = None,
    ):
        if int(macro_step_ns) <= 0:
            raise ValueError(f"macro_step_ns must be a positive integer, got {macro_step_ns}")
        self.participants = list(participants)
        self.macro_step_ns = int(macro_step_ns)
        self.end_time_ns = end_time_ns
        self.sink = sink
        self._write_checked = checked_writer(sink)
        self.run_info = run_info
        self.run_id = run_info.run_id if run_info is not None else run_id
        self.keep_history = keep_history
        self.stop_requested = stop_requested
        by_name = {p.name: p for p in self.participants}
        self._by_name = by_name
        self.schedule = build_schedule(
            [ParticipantPorts(p.name, tuple(p.inputs), tuple(p.outputs)) for p in participants]
        )
        self._latched = {
            port.topic for p in self.participants for port in p.outputs if port.latched
        }
        self.coupling_steps = {p.name: 1 for p in self.participants}
        for name, every in (coupling_steps or {}).items():
            if name not in by_name:
                raise ValueError(
                    f"coupling_steps: no participant {name!r} (participants: {', '.join(by_name)})"
                )
            if isinstance(every, bool) or not isinstance(every, int) or every < 1:
                raise ValueError(
                    f"coupling_steps: participant {name}: a whole number of macro steps >= 1, "
                    f"got {every!r}"
                )
            check_coarse_participant(name, by_name[name].inputs, by_name[name].outputs, int(every))
            self.coupling_steps[name] = int(every)
        #: {topic: coupling step of its producer}: its consumers hold it in between
        self._topic_every = {
            port.topic: self.coupling_steps[p.name] for p in self.participants for port in p.outputs
        }
        # records a later step can still need: a window, or a held one (multirate)
        self._keep = 2 * max(self.coupling_steps.values(), default=1)
        self._store: dict[str, dict[int, Any]] = {}
        self.history: dict[str, list[Any]] = {}

    # --- plumbing -------------------------------------------------------------------------

    def _emit(self, topic: str, record: Any, checked: bool = True) -> None:
        """To the sink and the history. ``checked``: the record passed check_record (the
        participants' outputs, in check_outputs) or was built here from integers and texts
        (StepCommand, StepDone, Clock), so a sink with ``write_checked`` does not check it
        again (one check per record)."""
        if self.sink is not None:
            latched = topic in self._latched or topic == RUN_INFO_TOPIC
            if checked and self._write_checked is not None:
                self._write_checked(topic, record, latched)
            else:
                self.sink.write(topic, record, latched)
        if self.keep_history:
            self.history.setdefault(topic, []).append(record)

    def _command(self, phase: int, step: int, reason: str = "") -> None:
        self._emit(
            STEP_TOPIC,
            StepCommand(
                run_id=self.run_id,
                phase=phase,
                step=step,
                t_ns=step * self.macro_step_ns,
                dt_ns=self.macro_step_ns,
                reason=reason,
                wall_time_ns=time.time_ns(),
            ),
        )

    def _done(self, name: str, step: int, phase: int, status: int, message: str, t0: int):
        self._emit(
            STEP_DONE_TOPIC,
            StepDone(
                run_id=self.run_id,
                participant=name,
                step=step,
                phase=phase,
                status=status,
                message=message,
                wall_time_ns=time.time_ns(),
                compute_time_ns=time.perf_counter_ns() - t0,
            ),
        )

    def _inputs(self, participant: Participant, k: int | None) -> dict[str, Any]:
        """Inputs of a step (``k``) or of INITIALIZE (``k is None``: single records)."""
        inputs = {}
        for port in participant.inputs:
            if k is None and not port.needed_at_initialize:
                continue
            if k is not None and port.latched:
                continue
            store = self._store[port.topic]
            if k is None or port.latched:
                inputs[port.topic] = store[0]
                continue
            producer_every = self._topic_every[port.topic]
            if port.window:
                every = self.coupling_steps[participant.name]
                inputs[port.topic] = tuple(
                    store[held_index(i, producer_every)]
                    for i in window_indices(k, port.offset, every)
                )
            else:
                inputs[port.topic] = store[held_index(k + port.offset, producer_every)]
        return inputs

    def _publish(self, participant: Participant, ports: dict[str, Port], outputs, k):
        index_of = {t: (0 if k is None else k + p.offset) for t, p in ports.items()}
        check_outputs(participant.name, ports, outputs, index_of)
        for topic in ports:  # declared order: deterministic
            # the data header, as a lockstep node stamps it (data_header): same bags
            record = stamp(outputs[topic], self.run_id, participant.name)
            index = 0 if ports[topic].latched else index_of[topic]
            store = self._store.setdefault(topic, {})
            store[index] = record
            store.pop(index - self._keep, None)  # older than any window or held record
            self._emit(topic, record)

    def _abort(self, name: str, step: int, phase: int, error: BaseException, t0: int):
        what = "INITIALIZE" if phase == StepCommand.PHASE_INITIALIZE else f"step {step}"
        text = f"{type(error).__name__}: {error}"
        self._done(name, step, phase, StepDone.STATUS_ERROR, text, t0)
        reason = f"participant {name} failed at {what}: {text}"
        self._command(StepCommand.PHASE_ABORT, step, reason)
        raise RunAbortedError(reason, name, step, phase) from error

    # --- the run ---------------------------------------------------------------------------

    def run(self) -> RunResult:
        n_steps = None
        if self.end_time_ns is not None:
            n_steps = steps_for(int(self.end_time_ns), self.macro_step_ns)
        if self.run_info is not None:
            self._emit(RUN_INFO_TOPIC, self.run_info, checked=False)  # the caller's
        init = StepCommand.PHASE_INITIALIZE
        self._command(init, 0)
        for name in self.schedule.initialize_order:
            participant = self._by_name[name]
            t0 = time.perf_counter_ns()
            try:
                ports = expected_outputs(participant, phase_initialize=True)
                outputs = participant.initialize(0, self._inputs(participant, None)) or {}
                self._publish(participant, ports, outputs, None)
            except Exception as error:
                self._abort(name, 0, init, error, t0)
            self._done(name, 0, init, StepDone.STATUS_OK, "", t0)
        # the output ports of a step, per participant (declared once, class attributes)
        step_ports = {
            name: expected_outputs(self._by_name[name], phase_initialize=False)
            for name in self.schedule.step_order
        }
        k = 0
        end_reason = "end time reached"
        phase = StepCommand.PHASE_STEP
        while n_steps is None or k < n_steps:
            stop = self.stop_requested() if self.stop_requested is not None else ""
            if stop:
                reason = f"run interrupted by {stop} at step {k}"
                self._command(StepCommand.PHASE_ABORT, k, reason)
                raise RunInterruptedError(reason, k)
            t_ns = k * self.macro_step_ns
            self._command(phase, k)
            self._emit(CLOCK_TOPIC, Clock(t_ns=t_ns))
            enders = []
            for name in self.schedule.step_order:
                every = self.coupling_steps[name]
                if not is_stepped(k, every):
                    continue
                participant = self._by_name[name]
                t0 = time.perf_counter_ns()
                try:
                    ports = step_ports[name]
                    result = as_step_result(
                        participant.do_step(
                            k,
                            window_start(k, every) * self.macro_step_ns,
                            every * self.macro_step_ns,
                            self._inputs(participant, k),
                        )
                    )
                    self._publish(participant, ports, result.outputs, k)
                except Exception as error:
                    self._abort(name, k, phase, error, t0)
                status = StepDone.STATUS_END if result.end_of_run else StepDone.STATUS_OK
                self._done(name, k, phase, status, result.message, t0)
                if result.end_of_run:
                    enders.append(name)
            k += 1
            if enders:
                end_reason = f"end of run signalled by {', '.join(enders)} at step {k - 1}"
                break
        self._command(StepCommand.PHASE_END, k, end_reason)
        return RunResult(steps=k, end_reason=end_reason, history=self.history)
