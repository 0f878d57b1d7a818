"""``tankcar run SCENARIO.yaml [--out bags/NAME] [--set key=value ...] [--in-process]``.

Process mode (default): the coordinator, the recorder and every participant run as
separate processes, started the way ``ros2 run`` starts them
(:func:`tankcar_cosim.launch.executable_path`), each in its own process group, with
``--ros-args -r __node:=<name> --params-file <generated>`` (the participant's parameters,
``participant_name``, ``config_file`` = the resolved scenario, ``config_section``), on a
DDS domain of their own: ROS_DOMAIN_ID if the user set it, else a free id reserved for
the run (:mod:`tankcar_cosim.domains`); the id is printed. Progress (simulated time,
real-time factor) goes to stderr. Whatever happens (normal end, failure, Ctrl-C, SIGTERM,
an exception here) every process group is ended (TERM, then KILL) before the command
returns.

In-process mode: the same participants in this process
(:class:`tankcar_cosim.inprocess.InProcessRunner`), the same bag.

The bag folder gets ``scenario.yaml`` (the resolved scenario) and ``logs/`` (each
process's output). Exit status: 0 when the run ended normally, 1 when it was aborted or
any process failed, 2 for a bad scenario or a participant's configuration error (also
over ROS: the coordinator's result line says ``cause=configuration``), 130 / 143 on
Ctrl-C / SIGTERM (in-process too: the run ends between two steps with an ABORT record).
When a node dies, the coordinator is told which (``abort_reason_file``) before it is
signalled, so that the run's ABORT reason names the node.
"""

from __future__ import annotations

import argparse
import datetime
import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import uuid
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

import yaml

from tankcar_cosim.domains import (
    DomainIdError,
    DomainIdsExhaustedError,
    RunDomain,
    choose_run_domain,
)
from tankcar_cosim.launch import ExecutableNotFoundError
from tankcar_cosim.multirate import format_coupling_steps
from tankcar_cosim.participant import ConfigurationError
from tankcar_cosim.processes import ProcessGroupSet
from tankcar_cosim.scenario import Scenario, ScenarioError, load_scenario
from tankcar_cosim.shm_segments import ShmSegments
from tankcar_cosim.topics import data_senders

TANKCAR_PACKAGES = (
    "tankcar_cosim",
    "tankcar_msgs",
    "tankcar_track",
    "tankcar_vehicle",
    "tankcar_slosh",
    "tankcar_analysis",
)
EXIT_OK, EXIT_FAILED, EXIT_BAD_SCENARIO, EXIT_INTERRUPTED = 0, 1, 2, 130
#: A node's exit status when the run was aborted because of another node (ros_runtime).
EXIT_ABORTED = 2
#: In the run's work folder: why the runner signals the coordinator (a node died), read by
#: the coordinator as its abort reason (coordinator parameter abort_reason_file).
ABORT_REASON_FILE = "abort_reason.txt"
#: After an aborted run's coordinator has exited, the other nodes get this long to exit on
#: their own (those that received the ABORT need well under a second) before they are
#: ended: a node still starting up never sees an ABORT whose sender is gone.
ABORTED_RUN_GRACE_S = 1.0


class _Terminated(Exception):
    """SIGTERM received by the runner."""


def versions() -> list[str]:
    found = []
    for package in TANKCAR_PACKAGES:
        try:
            found.append(f"{package}={version(package)}")
        except PackageNotFoundError:
            continue
    found.append(f"ros_distro={os.environ.get('ROS_DISTRO', 'jazzy')}")
    return found


def run_info_fields(scenario: Scenario) -> dict[str, Any]:
    """RunInfo content (the coordinator adds run id, times, host)."""
    return {
        "scenario_name": scenario.name,
        "scenario_yaml": scenario.resolved_yaml(),
        "participant_names": [p.name for p in scenario.participants],
        "participant_parameters": [
            yaml.safe_dump(p.parameters, sort_keys=False) for p in scenario.participants
        ],
        "versions": versions(),
        "seed": scenario.run["seed"],
    }


def default_out(scenario: Scenario) -> Path:
    stamp = datetime.datetime.now().strftime("%Y%m%d_%H%M%S")
    return Path("bags") / f"{scenario.name}_{stamp}"


def prepare_out(out: Path) -> None:
    if out.exists() and (list(out.glob("*.mcap")) or (out / "metadata.yaml").exists()):
        raise ScenarioError(f"--out {out}: the folder already holds a bag")
    out.mkdir(parents=True, exist_ok=True)


# --- in-process ----------------------------------------------------------------------------


class _StopSignals:
    """SIGINT/SIGTERM during an in-process run: remembered, and the runner ends the run
    between two steps with an ABORT record (a KeyboardInterrupt in the middle of a step
    or of a bag write would leave the bag without one). A second signal interrupts at
    once (default behaviour restored)."""

    def __init__(self):
        self.name = ""
        self._previous = {}
        if threading.current_thread() is not threading.main_thread():
            return  # a sweep worker's thread: signals are its process's business
        for signum in (signal.SIGINT, signal.SIGTERM):
            if signal.getsignal(signum) is signal.SIG_IGN:
                continue  # a background job keeps ignoring the terminal's Ctrl-C
            self._previous[signum] = signal.signal(signum, self._handle)

    def _handle(self, signum, _frame):
        if self.name:  # the second one: stop waiting for the step to end
            raise KeyboardInterrupt
        self.name = signal.Signals(signum).name

    def requested(self) -> str:
        return self.name

    def restore(self) -> None:
        for signum, handler in self._previous.items():
            signal.signal(signum, handler)


def run_in_process(scenario: Scenario, out: Path | None, quiet: bool = False) -> int:
    from tankcar_cosim.bag.writer import BagWriter
    from tankcar_cosim.inprocess import InProcessRunner, RunAbortedError, RunInterruptedError
    from tankcar_cosim.inprocess_bag import BagSink
    from tankcar_cosim.messages import RunInfo
    from tankcar_cosim.participant import scenario_participants

    participants = scenario_participants(scenario)
    fields = run_info_fields(scenario)
    info = RunInfo(
        run_id=uuid.uuid4().hex,
        macro_step_ns=scenario.macro_step_ns,
        end_time_ns=scenario.end_time_ns or 0,
        start_wall_time_ns=time.time_ns(),
        host=socket.gethostname(),
        **fields,
    )
    writer = BagWriter(out) if out is not None and scenario.run["recorder"] else None
    sink = None
    if writer is not None:
        sink = BagSink(
            writer,
            visual_rate_hz=scenario.run["visual_rate_hz"],
            log_time_epoch=scenario.run["log_time_epoch"],
        )
    started = time.monotonic()
    stop = _StopSignals()
    try:
        result = InProcessRunner(
            participants,
            scenario.macro_step_ns,
            scenario.end_time_ns,
            sink=sink,
            run_info=info,
            stop_requested=stop.requested,
            coupling_steps=scenario.coupling_steps,
        ).run()
    except RunAbortedError as error:
        print(f"tankcar run: run aborted: {error}", file=sys.stderr)
        return EXIT_FAILED
    except RunInterruptedError as error:
        print(f"\ntankcar run: {error}; run aborted", file=sys.stderr)
        return EXIT_INTERRUPTED if stop.name == "SIGINT" else 143
    finally:
        stop.restore()
        if writer is not None:
            sink.close()
            writer.close()
    wall = time.monotonic() - started
    simulated = result.steps * scenario.macro_step_ns * 1e-9
    if not quiet:
        print(
            f"tankcar run: {result.end_reason}: {result.steps} steps, {simulated:.3f} s simulated "
            f"in {wall:.2f} s (real-time factor {simulated / wall if wall else 0:.2f}; "
            f"{scenario.coupling_text()})",
            file=sys.stderr,
        )
    return EXIT_OK


# --- separate processes --------------------------------------------------------------------


class _QuotedStringDumper(yaml.SafeDumper):
    """Quotes every string: the ROS parameter parser reads an unquoted ``nan``, ``yes`` or
    ``1e3`` as a number or a bool, where the scenario meant text."""


_QuotedStringDumper.add_representer(
    str, lambda dumper, text: dumper.represent_scalar("tag:yaml.org,2002:str", text, style='"')
)


def _params_file(directory: Path, name: str, parameters: dict[str, Any]) -> Path:
    path = directory / f"{name}.params.yaml"
    document = {"/**": {"ros__parameters": parameters}}
    path.write_text(yaml.dump(document, Dumper=_QuotedStringDumper, sort_keys=False))
    return path


def producers_of(scenario: Scenario) -> dict[str, str]:
    """{data topic: participant name of its producer} for the nodes' ``data_senders``:
    the registry's topics by role (topics.data_senders); the outputs of a participant
    that plays no role, from its class when the entry names one (the oscillator's mass
    and spring: their classes are light; the domain nodes' are not imported here). A
    topic left out is checked by the nodes against the run's participant names only."""
    from tankcar_cosim.participant import load_participant_class

    senders = data_senders(scenario.participants)
    roles = set(senders.values())
    for entry in scenario.participants:
        if entry.name in roles or not entry.participant_class:
            continue
        try:
            participant_class = load_participant_class(entry.participant_class)
        except (ConfigurationError, ImportError, AttributeError):
            continue  # the node itself reports a class it cannot load
        for port in participant_class.outputs:
            senders.setdefault(port.topic, entry.name)
    return senders


def process_commands(
    scenario: Scenario, out: Path, resolved: Path, workdir: Path, run_id: str
) -> dict[str, list[str]]:
    """{process name: command line} of every process of a run."""
    from tankcar_cosim.launch import executable_path

    run_info_file = workdir / "run_info.yaml"
    run_info_file.write_text(yaml.safe_dump(run_info_fields(scenario), sort_keys=False))
    coordinator_parameters = {
        "macro_step_ns": scenario.macro_step_ns,
        "end_time_s": float(scenario.run["end_time_s"] or 0.0),
        "required_participants": [p.name for p in scenario.participants if p.required],
        "require_recorder": bool(scenario.run["recorder"]),
        "start_timeout_s": float(scenario.run["start_timeout_s"]),
        "step_timeout_s": float(scenario.run["step_timeout_s"]),
        "run_info_file": str(run_info_file),
        "run_id": run_id,
        "abort_reason_file": str(workdir / ABORT_REASON_FILE),
    }
    if scenario.coupling_steps:  # an empty list has no ROS type in a parameter file
        coordinator_parameters["coupling_steps"] = format_coupling_steps(scenario.coupling_steps)
    commands = {
        "coordinator": [
            str(executable_path("tankcar_cosim", "coordinator")),
            "--ros-args",
            "--params-file",
            str(_params_file(workdir, "coordinator", coordinator_parameters)),
        ]
    }
    if scenario.run["recorder"]:
        commands["recorder"] = [
            str(executable_path("tankcar_cosim", "recorder")),
            "--ros-args",
            "-p",
            f"output:={out}",
            "-p",
            f'run_id:="{run_id}"',  # quoted: a YAML string whatever the characters
            "-p",
            f"visual_rate_hz:={float(scenario.run['visual_rate_hz'])}",
            "-p",
            f"log_time_epoch:={scenario.run['log_time_epoch']}",
        ]
    senders = [f"{topic}={name}" for topic, name in producers_of(scenario).items()]
    coupling = format_coupling_steps(scenario.coupling_steps)
    for entry in scenario.participants:
        parameters = dict(entry.parameters)
        if entry.executable == "participant_node":
            if not entry.participant_class:
                raise ConfigurationError(
                    f"{scenario.path}: participant '{entry.name}' runs participant_node "
                    f"and needs 'class'"
                )
            parameters["participant_class"] = entry.participant_class
        command = [
            str(executable_path(entry.package, entry.executable)),
            "--ros-args",
            "-r",
            f"__node:={entry.name}",
        ]
        if entry.config_section is not None:  # "" (the whole file) needs the quoting
            parameters["config_file"] = str(resolved)
            parameters["config_section"] = entry.config_section
        parameters["participant_name"] = entry.name
        parameters["run_id"] = run_id  # the node serves this run only (docs/cosim.md)
        # who may send each data topic (docs/protocol.md, "Data messages"); an empty list
        # has no ROS type in a parameter file: left out, the node's default is the same
        if senders:
            parameters["data_senders"] = senders
        parameters["run_participants"] = [p.name for p in scenario.participants]
        if coupling:  # multirate (an empty list has no ROS type: left out, as above)
            parameters["coupling_steps"] = coupling
        command += ["--params-file", str(_params_file(workdir, entry.name, parameters))]
        commands[entry.name] = command
    return commands


class _Progress:
    """Reads the coordinator's stdout; shows simulated time and real-time factor."""

    def __init__(self, stream, show: bool):
        self.stream = stream
        self.enabled = show
        self.show = show and sys.stderr.isatty()  # one updating line on a terminal
        self.result_line = ""
        self.thread = threading.Thread(target=self._read, daemon=True)
        self.thread.start()

    def _read(self):
        for raw in self.stream:
            line = raw.decode(errors="replace").strip()
            if line.startswith("progress"):
                fields = dict(p.split("=", 1) for p in line.split()[1:] if "=" in p)
                simulated = int(fields.get("t_ns", 0)) * 1e-9
                wall = float(fields.get("wall_s", 0))
                rtf = simulated / wall if wall > 0 else 0.0
                text = f"t = {simulated:9.3f} s   real-time factor {rtf:6.2f}"
                if self.show:
                    print(f"\r{text}", end="", file=sys.stderr, flush=True)
                elif self.enabled:
                    print(text, file=sys.stderr, flush=True)
            elif line.startswith("result"):
                self.result_line = line


def run_processes(
    scenario: Scenario, out: Path, quiet: bool = False, env=None, domain: RunDomain | None = None
) -> int:
    """Run the scenario's processes on a DDS domain of their own: ``domain`` if the caller
    chose it already, else ROS_DOMAIN_ID of ``env`` (default ``os.environ``) if set, else a
    free id reserved for the run (:func:`tankcar_cosim.domains.choose_run_domain`); the id
    is printed, and released at the end."""
    env = dict(os.environ if env is None else env)
    if domain is None:
        domain = choose_run_domain(env)
    env["ROS_DOMAIN_ID"] = str(domain.domain_id)
    if not quiet or domain.shared_with_other_run:
        print(f"tankcar run: {domain.describe()}", file=sys.stderr)
    segments = ShmSegments()  # what SIGKILLed nodes leave in /dev/shm is removed at the end
    try:
        return _run_processes(scenario, out, quiet, env, segments)
    finally:
        segments.stop()
        removed = segments.remove_unused()
        if removed and not quiet:
            print(
                f"tankcar run: removed {len(removed)} shared-memory file(s) of ended nodes "
                f"from /dev/shm",
                file=sys.stderr,
            )
        domain.release()


def _run_processes(
    scenario: Scenario, out: Path, quiet: bool, env: dict[str, str], segments: ShmSegments
) -> int:
    resolved = out / "scenario.yaml"
    logs = out / "logs"
    logs.mkdir(exist_ok=True)
    run_id = uuid.uuid4().hex
    previous_term = signal.getsignal(signal.SIGTERM)

    def on_term(_signum, _frame):
        raise _Terminated()

    signal.signal(signal.SIGTERM, on_term)
    log_files = []
    try:
        with tempfile.TemporaryDirectory(prefix="tankcar_run_") as tmp, ProcessGroupSet() as group:
            commands = process_commands(scenario, out, resolved, Path(tmp), run_id)
            segments.watch(lambda: [p.pid for p in list(group.processes.values())])
            for name, command in commands.items():
                log = open(logs / f"{name}.log", "wb")  # noqa: SIM115 - closed in finally
                log_files.append(log)
                stdout = subprocess.PIPE if name == "coordinator" else log
                group.start(command, name=name, env=env, stdout=stdout, stderr=log)
            coordinator = group.processes["coordinator"]
            progress = _Progress(coordinator.stdout, not quiet)
            try:
                code = _wait_for_coordinator(
                    group, coordinator, logs, Path(tmp) / ABORT_REASON_FILE
                )
            except (KeyboardInterrupt, _Terminated) as interrupt:
                # the coordinator aborts the run (ABORT to every node) and exits
                os.killpg(coordinator.pid, signal.SIGINT)
                try:
                    coordinator.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    pass
                group.wait_all(timeout_s=10)
                print("\ntankcar run: interrupted; run aborted", file=sys.stderr)
                return EXIT_INTERRUPTED if isinstance(interrupt, KeyboardInterrupt) else 143
            progress.thread.join(timeout=2)
            aborted = code != 0 or not progress.result_line.startswith("result END")
            if not group.wait_all(timeout_s=ABORTED_RUN_GRACE_S if aborted else 15):
                stuck = [n for n, p in group.processes.items() if p.poll() is None]
                print(
                    f"\ntankcar run: still running after the end: {', '.join(stuck)} (terminated)",
                    file=sys.stderr,
                )
                if aborted:  # nobody left holds data of the run: SIGKILL sooner
                    group.terminate_timeout_s = min(group.terminate_timeout_s, 2.0)
                group.terminate_all()
            failures = {
                n: p.returncode for n, p in group.processes.items() if p.returncode not in (0, None)
            }
        if not quiet and progress.show:
            print(file=sys.stderr)
        result = progress.result_line[len("result ") :]
        cause = ""
        if " cause=" in f" {result}":
            cause = result.split("cause=", 1)[1].split()[0]
            result = result.replace(f"cause={cause} ", "")
        if result:
            print(f"tankcar run: {result}", file=sys.stderr)
        elif code != 0:
            print(
                f"tankcar run: the coordinator failed (status {code}):\n"
                f"{_log_tail(logs / 'coordinator.log')}",
                file=sys.stderr,
            )
        if cause == "configuration":
            print(
                f"tankcar run: configuration error (exit {EXIT_BAD_SCENARIO}); logs in {logs}",
                file=sys.stderr,
            )
            return EXIT_BAD_SCENARIO
        if code != 0 or failures:
            detail = ", ".join(f"{n} exit {c}" for n, c in failures.items())
            print(f"tankcar run: failed ({detail}); logs in {logs}", file=sys.stderr)
            return EXIT_FAILED
        return EXIT_OK
    finally:
        signal.signal(signal.SIGTERM, previous_term)
        for log in log_files:
            log.close()


def _log_tail(path: Path, lines: int = 5) -> str:
    try:
        text = path.read_text(errors="replace").strip().splitlines()
    except OSError:
        return ""
    return "\n".join("    " + line for line in text[-lines:])


def _exit_text(code: int) -> str:
    if code < 0:
        try:
            return f"was killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"was killed by signal {-code}"
    return f"exited with status {code}"


def _wait_for_coordinator(
    group: ProcessGroupSet, coordinator, logs: Path, reason_file: Path
) -> int:
    """Wait for the coordinator; a node that dies first is named at once (with its log),
    and the coordinator is told (``reason_file`` names the node, then SIGTERM: it aborts
    the run with that reason) instead of timing out."""
    reported = set()
    while True:
        try:
            return coordinator.wait(timeout=0.2)
        except subprocess.TimeoutExpired:
            pass
        for name, process in group.processes.items():
            code = process.poll()
            if name == "coordinator" or code in (None, EXIT_OK, EXIT_ABORTED) or name in reported:
                continue  # exit 2: aborted because of another node, the coordinator knows
            reported.add(name)
            print(
                f"\ntankcar run: {name} {_exit_text(code)} during the run "
                f"(log {logs / (name + '.log')}):\n{_log_tail(logs / (name + '.log'))}",
                file=sys.stderr,
            )
            if len(reported) == 1:  # the first death is the cause; the rest follow from it
                who = "the recorder" if name == "recorder" else f"participant {name}"
                reason_file.write_text(f"{who} {_exit_text(code)}")
            os.killpg(coordinator.pid, signal.SIGTERM)


# --- command line --------------------------------------------------------------------------


def run_command(args: argparse.Namespace) -> int:
    try:
        overrides = (args.set or []) + (["run.visual_rate_hz=0"] if args.no_visual else [])
        scenario = load_scenario(args.scenario, overrides)
        out = Path(args.out) if args.out else default_out(scenario)
        # the domain first: a bad ROS_DOMAIN_ID (or none free) fails before anything exists
        domain = None if args.in_process else choose_run_domain(dict(os.environ))
        try:
            prepare_out(out)
            resolved = out / "scenario.yaml"
            resolved.write_text(scenario.resolved_yaml())
            if not args.quiet:
                print(
                    f"tankcar run: {scenario.name} -> {out} ({scenario.coupling_text()})",
                    file=sys.stderr,
                )
            if args.in_process:
                return run_in_process(scenario, out, quiet=args.quiet)
            return run_processes(scenario, out, quiet=args.quiet, domain=domain)
        finally:
            if domain is not None:
                domain.release()  # (run_processes released it already; idempotent)
    except (ScenarioError, ConfigurationError, ExecutableNotFoundError, DomainIdError) as error:
        print(f"tankcar run: {error}", file=sys.stderr)
        return EXIT_BAD_SCENARIO
    except DomainIdsExhaustedError as error:
        print(f"tankcar run: {error}", file=sys.stderr)
        return EXIT_FAILED


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "run",
        help="run a scenario (co-simulation), recording a bag",
        description="Run a scenario: coordinator, recorder and participants in lockstep.",
    )
    parser.add_argument("scenario", help="scenario YAML file (format 1, docs/cosim.md)")
    parser.add_argument("--out", help="bag folder to create (default bags/<name>_<time>)")
    parser.add_argument(
        "--set",
        action="append",
        metavar="KEY=VALUE",
        help="override a scenario value, e.g. --set cargo.fill_ratio=0.6 (repeatable)",
    )
    parser.add_argument(
        "--in-process",
        action="store_true",
        help="run every participant in this process (no DDS); same bag",
    )
    parser.add_argument(
        "--no-visual",
        action="store_true",
        help="record no visual channel (same as --set run.visual_rate_hz=0)",
    )
    parser.add_argument("--quiet", action="store_true", help="no progress output")
    parser.set_defaults(func=run_command)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="tankcar")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["run", *(sys.argv[1:] if argv is None else argv)])
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
