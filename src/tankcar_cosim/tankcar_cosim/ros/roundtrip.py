"""Measuring functions for the lockstep benchmark (and ``make check-ros``). ROS code.

- :func:`measure_raw_round_trip`: a ping node in this process and a pong node in another
  process (``python -m tankcar_cosim.ros.roundtrip pong``); one round trip = publish a Signal,
  the pong republishes it, the ping receives it. Reliable, KEEP_LAST 100 (the loop QoS).
- :func:`measure_lockstep_step`: coordinator + N no-op participants (``participant_node``
  with :class:`NoOpParticipant`) as separate processes, no recorder; the wall time per
  macro step, from the coordinator's progress lines.

Both need the built workspace (``. scripts/env.sh``) and run in their own ROS domain.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from tankcar_cosim.messages import Signal
from tankcar_cosim.participant import ParameterSpec, Participant, Port
from tankcar_cosim.topics import BENCH_PING_TOPIC, BENCH_PONG_TOPIC, BENCH_PREFIX

PING_TOPIC = BENCH_PING_TOPIC
PONG_TOPIC = BENCH_PONG_TOPIC


class NoOpParticipant(Participant):
    """Publishes one empty Signal per step on /tankcar/bench/<name>; reads nothing."""

    name = "noop"
    parameters = (ParameterSpec("topic", "", str, "output topic (default /tankcar/bench/<name>)"),)

    def configure(self, config):
        topic = config["topic"] or BENCH_PREFIX + self.name
        self.outputs = (Port(topic, "tankcar_msgs/msg/Signal", offset=0),)
        self._topic = topic

    def initialize(self, t0_ns, inputs):
        return {}

    def do_step(self, k, t_ns, dt_ns, inputs):
        return {self._topic: Signal(step=k, t_ns=t_ns)}


def _pong_main(argv: list[str]) -> int:
    import rclpy

    from tankcar_cosim.ros.qos import LOOP_QOS
    from tankcar_cosim.ros.ros_runtime import init_ros, shutdown, spin
    from tankcar_msgs.msg import Signal as SignalMessage

    flag, _ = init_ros(argv)
    node = rclpy.create_node("bench_pong")
    publisher = node.create_publisher(SignalMessage, PONG_TOPIC, LOOP_QOS)
    node.create_subscription(SignalMessage, PING_TOPIC, publisher.publish, LOOP_QOS)
    try:
        spin(node, lambda: False, flag, period_s=1.0)
    finally:
        shutdown(node)
    return 0


def _process_cpu_s(pid: int) -> float | None:
    """User + system CPU time of process ``pid`` (every thread) [s]; None off Linux."""
    try:
        with open(f"/proc/{pid}/stat") as file:
            fields = file.read().rsplit(")", 1)[1].split()
    except OSError:
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def measure_raw_round_trip(count: int = 3000, warmup: int = 200, env=None) -> dict:
    """Median, quartiles and mean of ``count`` two-process rclpy round trips [µs], and
    the CPU time both processes spent per round trip (``cpu_us``, every thread of the
    ping process and of the pong process; None where /proc is missing)."""
    import resource

    import rclpy

    from tankcar_cosim.processes import ProcessGroupSet
    from tankcar_cosim.ros.qos import LOOP_QOS
    from tankcar_cosim.ros.ros_runtime import configure_middleware, make_executor
    from tankcar_msgs.msg import Signal as SignalMessage

    configure_middleware()  # the ping publishes as the runtime's nodes do
    with ProcessGroupSet(terminate_timeout_s=3) as children:
        pong = children.start(
            [sys.executable, "-m", "tankcar_cosim.ros.roundtrip", "pong"], env=env
        )
        context = rclpy.Context()
        rclpy.init(context=context)
        node = rclpy.create_node("bench_ping", context=context)
        received = []
        node.create_subscription(SignalMessage, PONG_TOPIC, received.append, LOOP_QOS)
        publisher = node.create_publisher(SignalMessage, PING_TOPIC, LOOP_QOS)
        executor = make_executor(context=context)
        executor.add_node(node)
        try:
            deadline = time.monotonic() + 30
            while publisher.get_subscription_count() == 0 or not node.count_publishers(PONG_TOPIC):
                executor.spin_once(timeout_sec=0.05)
                if time.monotonic() > deadline:
                    raise TimeoutError("the pong process did not appear within 30 s")
            samples = []
            message = SignalMessage()
            for i in range(warmup + count):
                if i == warmup:
                    usage0 = resource.getrusage(resource.RUSAGE_SELF)
                    pong_cpu0 = _process_cpu_s(pong.pid)
                received.clear()
                message.step = i
                start = time.perf_counter_ns()
                publisher.publish(message)
                while not received:
                    executor.spin_once(timeout_sec=1.0)
                    if not received and time.perf_counter_ns() - start > 5e9:
                        raise TimeoutError(f"round trip {i} lost")
                if i >= warmup:
                    samples.append((time.perf_counter_ns() - start) / 1000.0)
            usage = resource.getrusage(resource.RUSAGE_SELF)
            pong_cpu = _process_cpu_s(pong.pid)
        finally:
            executor.shutdown(timeout_sec=0)
            node.destroy_node()
            rclpy.shutdown(context=context)
    quartiles = statistics.quantiles(samples, n=4)
    cpu_us = None
    if pong_cpu is not None and pong_cpu0 is not None:
        ping_s = usage.ru_utime + usage.ru_stime - usage0.ru_utime - usage0.ru_stime
        cpu_us = (ping_s + pong_cpu - pong_cpu0) / count * 1e6
    return {
        "median_us": statistics.median(samples),
        "mean_us": statistics.fmean(samples),
        "q1_us": quartiles[0],
        "q3_us": quartiles[2],
        "count": count,
        "cpu_us": cpu_us,
    }


def read_traces(folder: str | Path) -> dict[str, dict[int, int]]:
    """The TANKCAR_TRACE_DIR files of a run: {"<node>:<event>": {step: monotonic ns}}
    (first occurrence of each event and step)."""
    events: dict[str, dict[int, int]] = {}
    for path in Path(folder).glob("*.trace"):
        node = path.stem.rsplit("-", 1)[0]
        for line in path.read_text().splitlines():
            event, step, stamp = line.split()
            events.setdefault(f"{node}:{event}", {}).setdefault(int(step), int(stamp))
    return events


def step_breakdown(events: dict[str, dict[int, int]], participants: list[str]) -> dict:
    """Medians [µs] of the parts of a step, from the coordinator's and the participants'
    trace stamps (system-wide monotonic clock), over the steps but the first and last 10.

    - ``step``: command k to command k+1; ``command_publish``: the coordinator's publish
      call; ``command_to_callback``: command publish to the participant's callback
      (median over participants of each one's median); ``participant``: callback to the
      start of the StepDone publish (the participant's Python work, output publish
      included); ``done_publish``: its StepDone publish call; ``done_to_coordinator``:
      StepDone publish to the coordinator's callback; ``last_done_to_next``: last StepDone
      received to the next command; ``last_callback``: command publish to the latest
      participant callback of the step.
    """
    commands = events.get("coordinator:command_publish", {})
    steps = sorted(commands)[10:-10]
    parts: dict[str, list[float]] = {}

    def add(name: str, value_ns: int) -> None:
        parts.setdefault(name, []).append(value_ns / 1000.0)

    per_participant: dict[str, dict[str, list[float]]] = {}
    for k in steps:
        start = commands[k]
        if k + 1 in commands:
            add("step", commands[k + 1] - start)
        add("command_publish", events["coordinator:command_published"][k] - start)
        received = []
        callbacks = []
        for name in participants:
            callback = events[f"{name}:command_received"][k]
            done = events[f"{name}:done_publish"][k]
            arrived = events[f"coordinator:done_received:{name}"][k]
            callbacks.append(callback)
            received.append(arrived)
            mine = per_participant.setdefault(name, {})
            mine.setdefault("command_to_callback", []).append((callback - start) / 1000.0)
            mine.setdefault("participant", []).append((done - callback) / 1000.0)
            mine.setdefault("done_publish", []).append(
                (events[f"{name}:done_published"][k] - done) / 1000.0
            )
            mine.setdefault("done_to_coordinator", []).append((arrived - done) / 1000.0)
        add("last_callback", max(callbacks) - start)
        if k + 1 in commands:
            add("last_done_to_next", commands[k + 1] - max(received))
    result = {name: statistics.median(values) for name, values in parts.items()}
    for key in ("command_to_callback", "participant", "done_publish", "done_to_coordinator"):
        result[key] = statistics.median(
            statistics.median(mine[key]) for mine in per_participant.values()
        )
    result["step_mean"] = statistics.fmean(parts["step"])
    return result


def measure_lockstep_step(
    participants: int = 3,
    steps: int = 3000,
    env=None,
    recorder: bool = False,
    out=None,
    trace: bool = False,
    cpu: bool = False,
) -> dict:
    """Wall time per macro step [µs] of a run of no-op participants (coordinator timing).

    The figure is the coordinator's wall time from publishing STEP 0 to receiving the last
    StepDone, over the steps after the first: start-up and discovery are excluded.
    ``trace``: the nodes write protocol time stamps (TANKCAR_TRACE_DIR) and the result
    holds :func:`step_breakdown` (``breakdown``). ``cpu``: the nodes write their CPU time
    (TANKCAR_PROFILE_DIR); ``cpu_us`` is the CPU time of all the run's processes per step
    (every thread, from STEP 0 to the end), ``cpu_per_node_us`` {node: (process, its
    spinning thread)} per step.
    """
    from tankcar_cosim.launch import executable_path
    from tankcar_cosim.processes import ProcessGroupSet

    names = [f"noop{i}" for i in range(participants)]
    dt_ns = 1_000_000
    env = dict(os.environ if env is None else env)
    scratch = tempfile.TemporaryDirectory(prefix="tankcar_bench_")
    if trace:
        env["TANKCAR_TRACE_DIR"] = os.path.join(scratch.name, "trace")
    if cpu:
        env["TANKCAR_PROFILE_DIR"] = os.path.join(scratch.name, "cpu")
    coordinator = [
        executable_path("tankcar_cosim", "coordinator"),
        "--ros-args",
        "-p",
        f"required_participants:=[{','.join(names)}]",
        "-p",
        f"macro_step_ns:={dt_ns}",
        "-p",
        f"end_time_s:={steps * dt_ns / 1e9}",
        "-p",
        f"require_recorder:={'true' if recorder else 'false'}",
    ]
    node = executable_path("tankcar_cosim", "participant_node")
    with scratch, ProcessGroupSet(terminate_timeout_s=3) as children:
        proc = children.start(coordinator, env=env, stdout=subprocess.PIPE, name="coordinator")
        for name in names:
            children.start(
                [
                    node,
                    "--ros-args",
                    "-r",
                    f"__node:={name}",
                    "-p",
                    "participant_class:=tankcar_cosim.ros.roundtrip:NoOpParticipant",
                ],
                env=env,
                name=name,
            )
        if recorder:
            children.start(
                [
                    executable_path("tankcar_cosim", "recorder"),
                    "--ros-args",
                    "-p",
                    f"output:={out}",
                ],
                env=env,
                name="recorder",
            )
        result = ""
        for raw in proc.stdout:
            line = raw.decode().strip()
            if line.startswith("result"):
                result = line
        proc.wait(timeout=30)
        if not children.wait_all(10.0):
            raise RuntimeError("benchmark run: a node did not exit after END")
        if not result.startswith("result END"):
            raise RuntimeError(f"benchmark run failed: {result or 'no result'}")
        fields = dict(part.split("=", 1) for part in result.split() if "=" in part)
        steps_run = int(fields["steps"])  # wall time runs from STEP 0 to the last StepDone
        measured = {
            "step_us": float(fields["stepping_wall_s"]) / steps_run * 1e6,
            "steps": steps_run,
            "participants": participants,
        }
        if trace:
            measured["breakdown"] = step_breakdown(read_traces(env["TANKCAR_TRACE_DIR"]), names)
        if cpu:
            total = 0.0
            per_node = {}
            for path in sorted(Path(env["TANKCAR_PROFILE_DIR"]).glob("*.rusage")):
                values = dict(part.split("=") for part in path.read_text().split())
                process_s = float(values["user_s"]) + float(values["sys_s"])
                total += process_s
                per_node[path.stem.rsplit("-", 1)[0]] = (
                    process_s / steps_run * 1e6,
                    float(values["spin_thread_cpu_s"]) / steps_run * 1e6,
                )
            measured["cpu_us"] = total / steps_run * 1e6
            measured["cpu_per_node_us"] = per_node  # (process, spinning thread) per step
    return measured


def main(argv: list[str] | None = None) -> int:
    """``python -m tankcar_cosim.ros.roundtrip [measure] [--count N]`` prints the raw round
    trip's figures; ``... pong [--ros-args ...]`` is the pong process of that measurement."""
    argv = sys.argv if argv is None else argv
    parser = argparse.ArgumentParser(
        prog="python -m tankcar_cosim.ros.roundtrip",
        description="Two-process rclpy round trip of the lockstep benchmark (needs the "
        "built workspace: . scripts/env.sh).",
    )
    parser.add_argument(
        "mode",
        nargs="?",
        choices=("measure", "pong"),
        default="measure",
        help="measure: ping here, pong in a child process, print the figures (default); "
        "pong: be the pong process (started by measure)",
    )
    parser.add_argument(
        "--count", type=int, default=2000, help="round trips to measure (default 2000)"
    )
    # ROS arguments (--ros-args ...) belong to rclpy, not to this parser
    ros_start = argv.index("--ros-args") if "--ros-args" in argv else len(argv)
    args = parser.parse_args(argv[1:ros_start])
    if args.count < 1:
        parser.error(f"--count must be at least 1, got {args.count}")
    if args.mode == "pong":
        return _pong_main(argv)
    print(measure_raw_round_trip(count=args.count))
    return 0


if __name__ == "__main__":
    sys.exit(main())
    _ = np  # numpy is imported for Signal defaults
