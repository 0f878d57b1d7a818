"""The lockstep over DDS: separate processes, recorder, failures (needs the built workspace).

Each test uses its own ROS domain (fixture ros_domain) and kills every process it started.
Runs are short (a few hundred steps); the bigger ones are in benchmarks/.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rclpy")

from tankcar_cosim import bag_cli, run_cli  # noqa: E402
from tankcar_cosim.bag.reader import BagReader  # noqa: E402
from tankcar_cosim.examples.oscillator import MASS_STATE, SPRING_FORCE, closed_form  # noqa: E402
from tankcar_cosim.pytest_plugin import needs_workspace  # noqa: E402
from tankcar_cosim.resources import package_file  # noqa: E402
from tankcar_cosim.scenario import load_scenario  # noqa: E402
from tankcar_cosim.testing import ros_environment, running_processes  # noqa: E402

pytestmark = [pytest.mark.ros, needs_workspace]

OSCILLATOR = package_file("tankcar_cosim", "examples/oscillator.yaml")
DATA_TOPICS = (MASS_STATE, SPRING_FORCE, "/clock")


def _have_workspace() -> bool:
    try:
        from tankcar_cosim.launch import executable_path

        executable_path("tankcar_cosim", "coordinator")
        return True
    except Exception:  # noqa: BLE001 - any failure means: not built
        return False


if not _have_workspace():  # pragma: no cover
    pytest.skip("tankcar_cosim is not built (colcon build)", allow_module_level=True)


def payloads(bag: Path, topic: str) -> list:
    """What two runs must share on ``topic``: the data without its run id (testing.run_payloads)."""
    from tankcar_cosim.testing import run_payloads

    return run_payloads(bag, topic)


def log_times(bag: Path, topic: str) -> list[int]:
    return [m.log_time_ns for m in BagReader(bag).raw_messages([topic])]


def processes_mentioning(text: str) -> list[int]:
    """Pids of live processes whose command line contains ``text`` (orphan check)."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            state = next(
                line
                for line in (entry / "status").read_text().splitlines()
                if line.startswith("State")
            )
        except (OSError, StopIteration):
            continue
        if text in cmdline and "Z" not in state.split()[1]:
            found.append(int(entry.name))
    return found


def log_tails(logs: Path, lines: int = 20) -> str:
    """The last lines of every process log of a run (``tankcar run`` writes ``logs/``), for
    failure messages: a failed run must say why in the test report itself."""
    parts = []
    for log in sorted(logs.glob("*.log")):
        text = log.read_text(errors="replace").strip().splitlines()[-lines:]
        parts.append(f"--- {log.name}\n" + "\n".join(text))
    return "\n".join(parts) or f"(no logs in {logs})"


def wait_for_progress(coordinator, min_step: int) -> str:
    """Read the coordinator's stdout until a progress line with step > ``min_step``.

    Fails with what the coordinator said if it ends first (a run that failed early must
    not be mistaken for the event the test is about, e.g. a kill or a signal)."""
    seen = []
    for raw in coordinator.stdout:
        line = raw.decode(errors="replace")
        seen.append(line)
        if line.startswith("progress") and int(line.split()[1].split("=")[1]) > min_step:
            return "".join(seen)
    pytest.fail(
        f"the coordinator ended (status {coordinator.wait(timeout=30)}) before step "
        f"{min_step + 1}:\n{''.join(seen)}"
    )


def start_run(procs, scenario, out: Path, tmp: Path, order, delays=None, env=None):
    """Start the processes of a scenario in ``order`` (names), with optional delays [s]."""
    out.mkdir(parents=True, exist_ok=True)
    resolved = out / "scenario.yaml"
    resolved.write_text(scenario.resolved_yaml())
    commands = run_cli.process_commands(scenario, out, resolved, tmp, "test-run")
    started = {}
    for name in order:
        if delays and name in delays:
            time.sleep(delays[name])
        stdout = subprocess.PIPE if name == "coordinator" else None
        started[name] = procs.start(commands[name], name=name, env=env, stdout=stdout)
    return started


def wait_or_dump(process: subprocess.Popen, timeout_s: float) -> int:
    """``process.wait``; on a timeout the node prints its threads' Python stacks (SIGUSR1,
    ros_runtime.init_ros) into its stderr, which the test report shows, before failing.

    (Added after one CI run in which the failing participant of
    test_bad_output_is_refused_and_the_run_aborted did not exit within 10 s of the
    coordinator, against 0.6-1.0 s in 48 runs since; the dump is what will tell why.)
    """
    try:
        return process.wait(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        process.send_signal(signal.SIGUSR1)
        time.sleep(1.0)
        pytest.fail(f"pid {process.pid} did not exit within {timeout_s} s (stacks in stderr)")


@pytest.fixture(scope="module")
def oscillator_bags(tmp_path_factory):
    """Two ROS runs and one in-process run of the oscillator (0.4 s, 200 steps), and one
    of each with the spring coupled every 5 macro steps (multi-rate, docs/cosim.md)."""
    from tankcar_cosim.testing import release_domain_id, unique_domain_id

    root = tmp_path_factory.mktemp("oscillator")
    bags = {}
    multirate = ["--set", "run.coupling_step_ms.spring=10"]
    for label, extra in (
        ("ros_a", []),
        ("ros_b", []),
        ("in_process", ["--in-process"]),
        ("ros_multirate", multirate),
        ("in_process_multirate", [*multirate, "--in-process"]),
    ):
        domain = unique_domain_id()
        previous = os.environ.get("ROS_DOMAIN_ID")
        os.environ["ROS_DOMAIN_ID"] = str(domain)
        try:
            code = run_cli.main(
                [
                    str(OSCILLATOR),
                    "--out",
                    str(root / label),
                    "--quiet",
                    "--set",
                    "run.end_time_s=0.4",
                ]
                + extra
            )
        finally:
            release_domain_id(domain)
            if previous is None:
                os.environ.pop("ROS_DOMAIN_ID", None)
            else:
                os.environ["ROS_DOMAIN_ID"] = previous
        logs = root / label / "logs"
        assert code == 0, f"{label} run failed (status {code}); logs in {logs}:\n{log_tails(logs)}"
        bags[label] = root / label
    return bags


def test_ros_run_equals_in_process_run_bit_for_bit(oscillator_bags):
    """SPEC 4.4: the co-simulation equals a run of the same component code in one process;
    here byte for byte on every data topic (CDR payloads and log times)."""
    ros, local = oscillator_bags["ros_a"], oscillator_bags["in_process"]
    for topic in DATA_TOPICS:
        assert payloads(ros, topic) == payloads(local, topic), topic
        assert log_times(ros, topic) == log_times(local, topic)


def test_multirate_ros_run_equals_in_process_run_bit_for_bit(oscillator_bags):
    """SPEC 4.3/4.4 at a coarse coupling step: the spring stepped every 5 macro steps gives
    the same bag over DDS as in one process (data payloads and log times, and the same
    StepDones: the spring's at k = 4, 9, ... only), and the force every 5th index."""
    ros, local = oscillator_bags["ros_multirate"], oscillator_bags["in_process_multirate"]
    for topic in DATA_TOPICS:
        assert payloads(ros, topic) == payloads(local, topic), topic
        assert log_times(ros, topic) == log_times(local, topic)
    forces = BagReader(ros).records(SPRING_FORCE)
    assert [r.step for r in forces] == list(range(0, 201, 5))
    assert [r.step for r in BagReader(ros).records(MASS_STATE)] == list(range(201))
    strip = lambda r: (r.participant, r.step, r.phase, r.status)  # noqa: E731
    dones = [
        sorted(
            strip(r)
            for r in BagReader(x).records("/tankcar/step_done")
            if r.status != r.STATUS_READY and r.participant != "recorder"
        )
        for x in (ros, local)
    ]
    assert dones[0] == dones[1]
    spring_steps = [d[1] for d in dones[0] if d[0] == "spring" and d[2] == 1]
    assert spring_steps == list(range(4, 200, 5))
    assert "spring: 10.0" in BagReader(ros).run_info().scenario_yaml
    # the single-rate run differs (the coupling step acts): not the same bag
    assert payloads(ros, MASS_STATE) != payloads(oscillator_bags["ros_a"], MASS_STATE)


def test_two_ros_runs_give_identical_payloads(oscillator_bags):
    """Determinism (SPEC 4.3): data topics identical; control topics identical except run id,
    wall-clock fields and the number of READY announcements."""
    a, b = oscillator_bags["ros_a"], oscillator_bags["ros_b"]
    for topic in DATA_TOPICS:
        assert payloads(a, topic) == payloads(b, topic), topic
    strip_command = lambda r: (r.phase, r.step, r.t_ns, r.dt_ns, r.reason)  # noqa: E731
    commands = [[strip_command(r) for r in BagReader(x).records("/tankcar/step")] for x in (a, b)]
    assert commands[0] == commands[1]
    # READY announcements repeat every 0.2 s until the start: their number is timing
    strip_done = lambda r: (r.participant, r.step, r.phase, r.status, r.message)  # noqa: E731
    dones = [
        sorted(
            strip_done(r)
            for r in BagReader(x).records("/tankcar/step_done")
            if r.status != r.STATUS_READY
        )
        for x in (a, b)
    ]
    assert dones[0] == dones[1]
    info = [BagReader(x).run_info() for x in (a, b)]
    assert info[0].run_id != info[1].run_id
    for field in ("scenario_name", "scenario_yaml", "participant_names", "seed", "macro_step_ns"):
        assert getattr(info[0], field) == getattr(info[1], field)


def test_ros_run_matches_closed_form_and_counts(oscillator_bags):
    """One message per step per topic, indices 0..N; x within the coupling error (3 % X0)."""
    reader = BagReader(oscillator_bags["ros_a"])
    counts = reader.message_counts()
    steps = 200
    states = reader.records(MASS_STATE)
    assert [s.step for s in states] == list(range(steps + 1))
    assert [s.step for s in reader.records(SPRING_FORCE)] == list(range(steps + 1))
    assert counts["/clock"] == steps and counts["/tankcar/step"] == steps + 2
    t = np.array([s.t_ns for s in states]) * 1e-9
    x = np.array([s.values[0] for s in states])
    exact, _ = closed_form(t, 1.0, 4 * np.pi**2, 0.4, 0.1, 0.0)
    assert np.abs(x - exact).max() < 0.03 * 0.1
    assert reader.metadata["message_count"] == sum(counts.values())


def test_bag_info_prints_topics_counts_and_run_info(oscillator_bags, capsys):
    assert bag_cli.main(["info", str(oscillator_bags["ros_a"])]) == 0
    text = capsys.readouterr().out
    assert "/tankcar/example/mass_state" in text and "201" in text
    assert "scenario:        oscillator" in text and "macro step:      2000000 ns" in text


def test_killed_participant_aborts_the_run_naming_it(ros_domain, ros_processes, tmp_path):
    """SIGKILL of a participant mid-run: the coordinator aborts within the step timeout,
    names it and the step, exits 1; every process exits; the bag holds every step before."""
    scenario = load_scenario(OSCILLATOR, ["run.end_time_s=60", "run.step_timeout_s=2"])
    out = tmp_path / "killed"
    env = ros_environment(ros_domain)
    order = ["coordinator", "recorder", "mass", "spring"]
    started = start_run(ros_processes, scenario, out, tmp_path, order, env=env)
    coordinator = started["coordinator"]
    wait_for_progress(coordinator, 100)  # the run is well under way
    os.killpg(started["spring"].pid, signal.SIGKILL)
    killed_at, killed_wall_ns = time.monotonic(), time.time_ns()
    rest = coordinator.stdout.read().decode()
    assert coordinator.wait(timeout=20) == 1
    exited_after_s = time.monotonic() - killed_at
    assert "no StepDone from spring within 2.0 s" in rest
    assert started["mass"].wait(timeout=10) == 2  # aborted because of another
    assert started["recorder"].wait(timeout=10) == 0
    reader = BagReader(out)
    assert not reader.truncated
    commands = reader.records("/tankcar/step")
    assert commands[-1].phase == commands[-1].PHASE_ABORT
    failed_step = commands[-1].step
    assert "step " + str(failed_step) in commands[-1].reason
    forces = [r.step for r in reader.records(SPRING_FORCE)]
    assert forces[: failed_step + 1] == list(range(failed_step + 1))  # every step before
    # The abort (the ABORT command's wall clock stamp): within the step timeout of the
    # kill, plus the coordinator's 0.05 s timer and scheduling delay (2.00-2.05 s measured
    # at load 5). The exit comes later: the coordinator waits up to 2 s for every reader
    # to acknowledge the ABORT (the killed spring's never does), then for the recorder to
    # close the bag (4.1-4.25 s from the kill at load 5): bounded separately, so that a
    # loaded machine's slower closing is not taken for a late abort.
    detected_after_s = (commands[-1].wall_time_ns - killed_wall_ns) * 1e-9
    assert 0 < detected_after_s < 2 + 1
    assert exited_after_s < 2 + 2 + 3


def test_participants_in_any_order_and_late(ros_domain, ros_processes, tmp_path):
    """Spring first, coordinator next, the mass 2 s late, the recorder last: runs to END.
    The spring runs with use_sim_time (its READY timer must not wait for /clock)."""
    scenario = load_scenario(
        OSCILLATOR, ["run.end_time_s=0.2", "participants.1.parameters.use_sim_time=true"]
    )
    env = ros_environment(ros_domain)
    order = ["spring", "coordinator", "mass", "recorder"]
    started = start_run(
        ros_processes,
        scenario,
        tmp_path / "late",
        tmp_path,
        order,
        {"mass": 2.0, "recorder": 1.0},
        env,
    )
    output = started["coordinator"].communicate(timeout=60)[0].decode()
    assert started["coordinator"].returncode == 0, output
    assert "result END steps=100" in output
    for name in ("spring", "mass", "recorder"):
        assert started[name].wait(timeout=10) == 0, name
    assert BagReader(tmp_path / "late").message_counts()[MASS_STATE] == 101


@pytest.mark.parametrize(
    ("fault", "text"),
    [
        ("wrong_index", "output /tankcar/example/mass_state carries index 7, expected 6"),
        ("nan", "field Signal.values[0] is nan"),
    ],
)
def test_bad_output_is_refused_and_the_run_aborted(ros_domain, tmp_path, fault, text):
    """A wrong step index or a NaN: the run is aborted with a clear error (not continued)."""
    scenario = load_scenario(
        OSCILLATOR,
        [
            "run.end_time_s=0.2",
            "participants.0.class=tankcar_cosim.examples.faulty:FaultyMass",
            f"participants.0.parameters.fault={fault}",
            "participants.0.parameters.fault_step=5",
        ],
    )
    env = ros_environment(ros_domain)
    with running_processes() as procs:
        started = start_run(
            procs,
            scenario,
            tmp_path / fault,
            tmp_path,
            ["coordinator", "recorder", "mass", "spring"],
            env=env,
        )
        output = started["coordinator"].communicate(timeout=60)[0].decode()
        assert started["coordinator"].returncode == 1
        assert "participant mass failed at step 5" in output and text in output
        assert wait_or_dump(started["mass"], timeout_s=10) == 1
        assert started["spring"].wait(timeout=10) == 2
    assert BagReader(tmp_path / fault).records("/tankcar/step")[-1].phase == 3  # ABORT


def test_ctrl_c_on_tankcar_run_aborts_and_leaves_no_process(ros_domain, tmp_path):
    """SIGINT to `tankcar run`: ABORT to every node, exit 130, no process left, bag closed."""
    out = tmp_path / "interrupted"
    env = ros_environment(ros_domain)
    command = [sys.executable, "-m", "tankcar_cosim.run_cli", str(OSCILLATOR), "--out", str(out)]
    command += ["--set", "run.end_time_s=600"]
    with running_processes() as procs:
        # A child inherits an ignored SIGINT (a shell without job control ignores it in
        # background commands: `pytest ... &` in a script or CI step), and Python then
        # keeps it ignored: the runner would never see the Ctrl-C this test sends. A
        # handler is not inherited (exec resets it to the default), so install one here.
        previous = signal.signal(signal.SIGINT, signal.default_int_handler)
        try:
            runner = procs.start(command, env=env, stderr=subprocess.PIPE, name="runner")
        finally:
            signal.signal(signal.SIGINT, previous)
        seen = []
        for raw in runner.stderr:
            seen.append(raw.decode(errors="replace"))
            if b"real-time factor" in raw:
                break
        else:  # the run failed before it was under way: that is not what this test is about
            pytest.fail(
                f"`tankcar run` ended (status {runner.wait(timeout=30)}) before its first "
                f"progress line:\n{''.join(seen)}\n{log_tails(out / 'logs')}"
            )
        time.sleep(0.5)
        runner.send_signal(signal.SIGINT)
        rest = runner.communicate(timeout=40)[1].decode()
        assert runner.returncode == 130, rest
    assert processes_mentioning(str(out)) == []
    reader = BagReader(out)
    assert not reader.truncated
    last = reader.records("/tankcar/step")[-1]
    assert last.phase == last.PHASE_ABORT and "SIGINT" in last.reason


def test_player_replays_every_message_of_a_topic(ros_domain, oscillator_bags):
    """`player` as fast as possible: a subscriber gets every recorded mass state, in order.

    The subscriber keeps all (as the recorder does): the player's acknowledgement wait means
    "in the reader's history", and a keep-last-100 reader whose process falls 100 samples
    behind on a loaded machine loses the oldest by DDS semantics (docs/cosim.md, limits)."""
    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from tankcar_cosim.launch import executable_path
    from tankcar_msgs.msg import Signal as SignalMessage

    keep_all = QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE,
        history=HistoryPolicy.KEEP_ALL,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("player_test", context=context)
    received = []
    node.create_subscription(SignalMessage, MASS_STATE, received.append, keep_all)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    bag = oscillator_bags["ros_a"]
    command = [executable_path("tankcar_cosim", "player"), "--ros-args", "-p", f"bag:={bag}"]
    command += ["-p", "rate:=0.0", "-p", f"topics:=[{MASS_STATE}]", "-p", "wait_subscribers:=1"]
    try:
        with running_processes() as procs:
            player = procs.start(command, env=ros_environment(ros_domain), name="player")
            deadline = time.monotonic() + 30
            while len(received) < 201 and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.1)
            assert player.wait(timeout=10) == 0
    finally:
        executor.shutdown(timeout_sec=0)
        node.destroy_node()
        rclpy.shutdown(context=context)
    assert [m.step for m in received] == list(range(201))


def test_player_waits_for_any_subscriber_or_named_topics_and_says_what_it_played(
    ros_domain, oscillator_bags
):
    """All data topics played, a subscriber on one of them only: ``wait_subscribers:=1``
    plays (it used to wait for a subscriber on every topic, 30 s, then give up) and prints
    per topic the count and simulated span; ``wait_topics`` naming a topic nobody
    subscribes to gives up after ``wait_timeout_s``, naming it, and plays nothing.

    The old rule shows as a failed exit: waiting for a subscriber on every topic, the
    player gives up after ``wait_timeout_s`` and exits 1 (no wall-clock bound here, which
    a loaded machine breaks). The subscriber keeps all, as in
    test_player_replays_every_message_of_a_topic: a keep-last-100 reader whose process falls
    100 samples behind loses the oldest by DDS semantics (docs/cosim.md, limits)."""
    import rclpy
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

    from tankcar_cosim.launch import executable_path
    from tankcar_msgs.msg import Signal as SignalMessage

    keep_all = QoSProfile(
        reliability=ReliabilityPolicy.RELIABLE,
        history=HistoryPolicy.KEEP_ALL,
        durability=DurabilityPolicy.TRANSIENT_LOCAL,
    )
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("player_any_test", context=context)
    received = []
    node.create_subscription(SignalMessage, MASS_STATE, received.append, keep_all)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    bag = oscillator_bags["ros_a"]
    player = [executable_path("tankcar_cosim", "player"), "--ros-args", "-p", f"bag:={bag}"]
    player += ["-p", "rate:=0.0"]
    try:
        with running_processes() as procs:
            process = procs.start(
                [*player, "-p", "wait_subscribers:=1"],
                env=ros_environment(ros_domain),
                name="player",
                stdout=subprocess.PIPE,
            )
            deadline = time.monotonic() + 30
            while len(received) < 201 and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.1)
            assert process.wait(timeout=10) == 0
            out = process.stdout.read().decode()
            refused = procs.start(
                [*player, "-p", f"wait_topics:=[{SPRING_FORCE}]", "-p", "wait_timeout_s:=1.0"],
                env=ros_environment(ros_domain),
                name="player_refused",
                stdout=subprocess.PIPE,
                stderr=subprocess.PIPE,
            )
            assert refused.wait(timeout=20) == 1
            refused_err = refused.stderr.read().decode()
            refused_out = refused.stdout.read().decode()
    finally:
        executor.shutdown(timeout_sec=0)
        node.destroy_node()
        rclpy.shutdown(context=context)
    assert [m.step for m in received] == list(range(201))
    counts = BagReader(bag).message_counts()
    played = [t for t in counts if t not in ("/tankcar/step", "/tankcar/step_done")]
    total = sum(counts[t] for t in played)
    assert f"played {total} messages on {len(played)} topics" in out, out
    mass_line = next(line for line in out.splitlines() if line.strip().startswith(MASS_STATE))
    assert mass_line.split()[1] == "201" and "t = 0.000000 .. 0.400000 s" in mass_line
    assert f"subscriber(s) on {SPRING_FORCE} after 1 s; not playing" in refused_err
    assert "messages on" not in refused_out


def test_player_paces_by_the_rate_factor_and_replays_clock(ros_domain, oscillator_bags):
    """`player` with rate 0.5: the 0.4 s of recorded time take 0.8 s; no message is
    published before its time (start + log time / rate), so none arrives early by more
    than the first one's delivery time; /clock replays the recorded times. A player that
    ignores the rate plays the 201 messages in a few ms and fails the span check."""
    import rclpy
    from rosgraph_msgs.msg import Clock as ClockMessage

    from tankcar_cosim.launch import executable_path
    from tankcar_cosim.ros.qos import CLOCK_QOS, LOOP_QOS
    from tankcar_msgs.msg import Signal as SignalMessage

    rate = 0.5
    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("player_rate_test", context=context)
    received, clocks = [], []
    node.create_subscription(
        SignalMessage, MASS_STATE, lambda m: received.append((time.monotonic(), m)), LOOP_QOS
    )
    node.create_subscription(ClockMessage, "/clock", clocks.append, CLOCK_QOS)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    bag = oscillator_bags["ros_a"]
    command = [executable_path("tankcar_cosim", "player"), "--ros-args", "-p", f"bag:={bag}"]
    command += ["-p", f"rate:={rate}", "-p", f"topics:=[{MASS_STATE}]"]
    command += ["-p", "wait_subscribers:=1"]
    try:
        with running_processes() as procs:
            player = procs.start(command, env=ros_environment(ros_domain), name="player")
            deadline = time.monotonic() + 30
            while len(received) < 201 and time.monotonic() < deadline:
                executor.spin_once(timeout_sec=0.05)
            assert player.wait(timeout=10) == 0
            for _ in range(20):  # the last /clock samples
                executor.spin_once(timeout_sec=0.01)
    finally:
        executor.shutdown(timeout_sec=0)
        node.destroy_node()
        rclpy.shutdown(context=context)
    assert [m.step for _, m in received] == list(range(201))
    first_wall, first = received[0]
    for arrived, message in received:
        due = (message.t_ns - first.t_ns) * 1e-9 / rate
        assert arrived - first_wall >= due - 0.1, (message.step, arrived - first_wall, due)
    span = received[-1][0] - first_wall
    assert 0.8 - 0.1 <= span <= 0.8 + 5.0
    recorded = [c.t_ns for c in BagReader(bag).records("/clock")]
    replayed = [c.clock.sec * 1_000_000_000 + c.clock.nanosec for c in clocks]
    assert len(replayed) >= len(recorded) - 2  # volatile /clock: the first may precede matching
    assert replayed == recorded[len(recorded) - len(replayed) :]


def test_tankcar_run_names_a_node_that_fails_to_start(ros_domain, tmp_path, capsys):
    """A participant refusing its parameters: `tankcar run` names it at once, exit 2 (a
    configuration error, as in-process; test_cosim_parameters checks the reason)."""
    out = tmp_path / "bad_mass"
    started = time.monotonic()
    code = run_cli.main(
        [
            str(OSCILLATOR),
            "--out",
            str(out),
            "--quiet",
            "--set",
            "participants.0.parameters.mass=-1",
        ]
    )
    assert code == 2
    assert time.monotonic() - started < 20  # not the 30 s start timeout
    err = capsys.readouterr().err
    assert "participant mass failed before start" in err and "parameter 'mass' must be" in err
    assert processes_mentioning(str(out)) == []


def test_coupling_step_announced_unlike_the_run_aborts_before_start(ros_domain, tmp_path, capsys):
    """Multi-rate: a node told another coupling step than the coordinator (here the spring
    given coupling_steps spring=5 by hand, the run single-rate) announces it in READY; the
    coordinator refuses to start, naming the participant and both counts; every process
    exits."""
    out = tmp_path / "mismatch"
    code = run_cli.main(
        [
            str(OSCILLATOR),
            "--out",
            str(out),
            "--quiet",
            "--set",
            "participants.1.parameters.coupling_steps=[spring=5]",
        ]
    )
    assert code == 1
    err = capsys.readouterr().err
    assert "participant spring announces a coupling step of 5 macro step(s), the run has 1" in err
    assert processes_mentioning(str(out)) == []


def test_killed_recorder_leaves_a_readable_bag(ros_domain, ros_processes, tmp_path):
    """SIGKILL of the recorder mid-run: its file is readable up to the last complete chunk
    (a prefix of the run, every index in order), metadata.yaml is valid rosbag2 metadata of
    a prefix, the coordinator aborts naming the recorder, and `tankcar bag reindex` makes
    the bag complete: rosbags (which needs the MCAP summary) then reads the same messages."""
    from rosbags.highlevel import AnyReader

    from tankcar_cosim.bag.reindex import REINDEX_KEY, reindex
    from tankcar_cosim.bag.writer import BAG_STATE_KEY

    scenario = load_scenario(OSCILLATOR, ["run.end_time_s=60", "run.step_timeout_s=2"])
    out = tmp_path / "killed_recorder"
    env = ros_environment(ros_domain)
    order = ["recorder", "coordinator", "mass", "spring"]
    started = start_run(ros_processes, scenario, out, tmp_path, order, env=env)
    coordinator = started["coordinator"]
    wait_for_progress(coordinator, 1500)
    os.killpg(started["recorder"].pid, signal.SIGKILL)
    rest = coordinator.stdout.read().decode()
    assert coordinator.wait(timeout=30) == 1
    assert "no StepDone from the recorder" in rest
    reader = BagReader(out)
    assert reader.truncated
    assert reader.metadata["custom_data"] == {BAG_STATE_KEY: "recording"}
    states = [r.step for r in reader.records(MASS_STATE)]
    assert len(states) > 100 and states == list(range(len(states)))
    prefix = sorted((m.topic, m.log_time_ns, m.data) for m in reader.raw_messages())
    assert 0 < reader.metadata["message_count"] <= len(prefix)
    result = reindex(out)
    assert result.rewritten and result.message_count == len(prefix)
    assert "recovered" in BagReader(out).metadata["custom_data"][REINDEX_KEY]
    assert not BagReader(out).truncated
    assert [r.step for r in BagReader(out).records(MASS_STATE)] == states
    with AnyReader([out]) as rosbags_reader:
        recovered = sorted((c.topic, t, bytes(d)) for c, t, d in rosbags_reader.messages())
    assert recovered == prefix


PUBLISHER_SCRIPT = """
import sys, time
import numpy as np
import rclpy
from tankcar_cosim.messages import CargoProperties, Signal
from tankcar_cosim.ros.qos import LOOP_QOS
from tankcar_cosim.ros.ros_conversion import converter
rclpy.init()
node = rclpy.create_node("bytes_publisher")
records = []
for n in range(6):
    records.append(("/tankcar/test/props", CargoProperties(model="m" * n, parameters_yaml="p" * n)))
    records.append(("/tankcar/test/signal", Signal(step=n, names=["x" * n], values=np.ones(n))))
publishers = {}
for topic, record in records:
    if topic not in publishers:
        publishers[topic] = node.create_publisher(
            converter(record.ROS_TYPE).message_type, topic, LOOP_QOS
        )
while any(p.get_subscription_count() == 0 for p in publishers.values()):
    time.sleep(0.05)
for topic, record in records:
    publishers[topic].publish(converter(record.ROS_TYPE).to_ros(record))
for p in publishers.values():
    p.wait_for_all_acked(rclpy.duration.Duration(seconds=5))
"""


def test_bytes_from_another_process_equal_the_in_process_bytes(ros_domain, ros_processes):
    """What the recorder receives from another process equals serialize_message +
    zero_padding, for strings of every length mod 4 at the end of a message (CargoProperties)
    and inside it (Signal)."""
    import rclpy

    from tankcar_cosim.cdr import zero_padding
    from tankcar_cosim.messages import CargoProperties, Signal
    from tankcar_cosim.ros.qos import LOOP_QOS
    from tankcar_cosim.ros.ros_conversion import converter, serialize_record

    context = rclpy.Context()
    rclpy.init(context=context)
    node = rclpy.create_node("bytes_test", context=context)
    received = {"/tankcar/test/props": [], "/tankcar/test/signal": []}
    for topic, cls in (("/tankcar/test/props", CargoProperties), ("/tankcar/test/signal", Signal)):
        message_type = converter(cls.ROS_TYPE).message_type
        node.create_subscription(message_type, topic, received[topic].append, LOOP_QOS, raw=True)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    env = ros_environment(ros_domain)
    try:
        ros_processes.start([sys.executable, "-c", PUBLISHER_SCRIPT], env=env, name="publisher")
        deadline = time.monotonic() + 30
        while sum(map(len, received.values())) < 12 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
    finally:
        executor.shutdown(timeout_sec=0)
        node.destroy_node()
        rclpy.shutdown(context=context)
    for n in range(6):
        props = CargoProperties(model="m" * n, parameters_yaml="p" * n)
        signal_record = Signal(step=n, names=["x" * n], values=np.ones(n))
        for topic, record in (
            ("/tankcar/test/props", props),
            ("/tankcar/test/signal", signal_record),
        ):
            expected = zero_padding(record.ROS_TYPE, serialize_record(record))
            assert received[topic][n] == expected, (topic, n)


def test_recorder_survives_a_ready_that_subscribes_while_it_takes_queues(ros_domain, tmp_path):
    """Regression (docs/cosim.md, "The rare failure of test_cosim_ros.py"): the
    recorder's timer takes every queue empty (take_pending); a participant's READY taken
    there makes the recorder subscribe to the outputs it announces, i.e. add to the dict
    being iterated. That raised 'dictionary changed size during iteration' and the
    recorder exited 1 before the start, about once in 20 oscillator runs at load 5 (the
    READY arrived between the executor's wait and the timer). Here deterministic: the
    READY is published without spinning, so it is still queued when take_pending runs.
    The recorder must iterate a snapshot of its subscriptions (a copy, or a list that
    ``_subscribe`` replaces instead of growing)."""
    import json

    import rclpy
    from rclpy.duration import Duration

    from tankcar_cosim.ros.qos import LOOP_QOS
    from tankcar_cosim.ros.recorder import Recorder
    from tankcar_cosim.topics import STEP_DONE_TOPIC
    from tankcar_msgs.msg import StepDone

    rclpy.init(args=["--ros-args", "-p", f"output:={tmp_path / 'bag'}"])
    recorder = announcer = None
    try:
        recorder = Recorder()
        announcer = rclpy.create_node("announcer")
        publisher = announcer.create_publisher(StepDone, STEP_DONE_TOPIC, LOOP_QOS)
        deadline = time.monotonic() + 10
        while publisher.get_subscription_count() == 0 and time.monotonic() < deadline:
            time.sleep(0.01)
        ports = {
            "inputs": [],
            "outputs": [{"topic": MASS_STATE, "type": "tankcar_msgs/msg/Signal"}],
        }
        ready = StepDone(participant="mass", status=StepDone.STATUS_READY)
        ready.message = json.dumps(ports)
        publisher.publish(ready)
        assert publisher.wait_for_all_acked(Duration(seconds=10))
        assert MASS_STATE not in recorder.subscriptions_by_topic
        assert recorder.take_pending() == 1  # the READY, and it subscribed while taken
        assert MASS_STATE in recorder.subscriptions_by_topic
        assert recorder.stepped_offsets[MASS_STATE] == 0
    finally:
        if recorder is not None:
            recorder.close()
            recorder.destroy_node()
        if announcer is not None:
            announcer.destroy_node()
        rclpy.shutdown()


ORPHAN_PARENT_SCRIPT = """
import sys, time
from tankcar_cosim.processes import ProcessGroupSet
group = ProcessGroupSet()  # never left: this process is SIGKILLed, its child orphaned
child = group.start([sys.executable, "-c", "import time; time.sleep(60)"], name="orphan")
print(child.pid, flush=True)
time.sleep(60)
"""


def _reserved_elsewhere(domain_id: int) -> bool:
    """Whether some process holds the reservation lock of ``domain_id``."""
    import fcntl

    from tankcar_cosim.testing import domain_lock_path

    fd = os.open(domain_lock_path(domain_id), os.O_RDWR | os.O_CREAT, 0o600)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        return True
    finally:
        os.close(fd)  # closing also drops a lock taken here
    return False


def test_a_domain_stays_reserved_while_an_orphan_of_its_run_lives(tmp_path):
    """Orphans of a killed run (its owner SIGKILLed, or pytest ended by `timeout`'s SIGTERM
    with no teardown) keep announcing READY in their domain, and a later run given that
    domain takes them in (measured with an orphaned mass: "spring failed at step 26: input
    /tankcar/example/mass_state: expected index 28, received 0"). The reservation's lock
    goes to every child started through ProcessGroupSet and on to their children, so the
    domain stays reserved until the last orphan exits. Here: this process reserves, starts
    a parent that starts a child, releases; the parent is SIGKILLed (the child orphaned)."""
    from tankcar_cosim.testing import release_domain_id, unique_domain_id

    domain = unique_domain_id()
    orphan_pid = None
    try:
        with running_processes(terminate_timeout_s=2) as procs:
            parent = procs.start(
                [sys.executable, "-c", ORPHAN_PARENT_SCRIPT],
                env=ros_environment(domain),
                stdout=subprocess.PIPE,
                name="parent",
            )
            orphan_pid = int(parent.stdout.readline())
            release_domain_id(domain)
            assert _reserved_elsewhere(domain)  # parent and child hold it
            os.kill(parent.pid, signal.SIGKILL)
            parent.wait(timeout=10)
        assert processes_alive([orphan_pid])  # orphaned: its own session, not ended
        assert _reserved_elsewhere(domain)  # ... and still holding the domain
        os.kill(orphan_pid, signal.SIGKILL)
        deadline = time.monotonic() + 10
        while processes_alive([orphan_pid]) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert not _reserved_elsewhere(domain)  # the last holder gone: free again
    finally:
        release_domain_id(domain)
        if orphan_pid is not None and processes_alive([orphan_pid]):
            os.kill(orphan_pid, signal.SIGKILL)


def processes_alive(pids: list[int]) -> bool:
    """Whether any of ``pids`` runs (a zombie does not count: its init reaps it)."""
    for pid in pids:
        try:
            state = next(
                line
                for line in Path(f"/proc/{pid}/status").read_text().splitlines()
                if line.startswith("State")
            )
        except (OSError, StopIteration):
            continue
        if "Z" not in state.split()[1]:
            return True
    return False


def children_of(pid: int) -> list[int]:
    """Pids of the live processes whose parent is ``pid``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            found.append(int(entry.name))
    return found


def test_killed_runner_ends_its_run(ros_domain, tmp_path):
    """SIGKILL of `tankcar run` itself (it cannot end its children then): the coordinator
    finds its stdout broken at its next progress line (0.5 s) and aborts the run, so every
    node exits and the bag is closed. Before, the coordinator died of BrokenPipeError and
    the recorder and the participants waited for commands for ever (measured: all three
    still there 20 s later, the bag open)."""
    out = tmp_path / "runner_killed"
    command = [sys.executable, "-m", "tankcar_cosim.run_cli", str(OSCILLATOR), "--out", str(out)]
    command += ["--set", "run.end_time_s=600"]
    nodes: list[int] = []
    try:
        with running_processes() as procs:
            runner = procs.start(
                command, env=ros_environment(ros_domain), stderr=subprocess.PIPE, name="runner"
            )
            seen = []
            for raw in runner.stderr:
                seen.append(raw.decode(errors="replace"))
                if b"real-time factor" in raw:
                    break
            else:
                pytest.fail(f"`tankcar run` ended before its first progress line:\n{seen}")
            nodes = children_of(runner.pid)
            assert len(nodes) == 4  # coordinator, recorder, mass, spring
            os.kill(runner.pid, signal.SIGKILL)
            runner.wait(timeout=10)
        deadline = time.monotonic() + 15
        while processes_alive(nodes) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not processes_alive(nodes), log_tails(out / "logs")
    finally:
        for pid in nodes:
            if processes_alive([pid]):
                os.kill(pid, signal.SIGKILL)
    reader = BagReader(out)
    assert not reader.truncated
    last = reader.records("/tankcar/step")[-1]
    assert last.phase == last.PHASE_ABORT and "stdout closed" in last.reason
