"""``tankcar bag info|reindex|play|open-loop BAG``.

- ``info``: topics, types, message counts, duration and the recorded RunInfo; says when
  the file was cut (writer killed) and how to repair it.
- ``reindex``: rebuilds metadata.yaml and, when the MCAP file has no summary (writer
  killed), rewrites it from its complete chunks (:mod:`tankcar_cosim.bag.reindex`).
- ``play``: starts the player node (topics, rate factor or as fast as possible; waits for
  subscribers on any played topic or on named ones) and prints what it played.
- ``open-loop``: re-runs the cargo of a recorded run against the recorded TankMotion
  (:class:`tankcar_cosim.replay.BagReplayParticipant` + the cargo participant of the
  recorded scenario, or the one of ``--scenario``), recording a new bag with its
  SloshWrench; ``--set`` overrides the open-loop scenario (e.g. cargo.model=pendulum).
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import yaml

from tankcar_cosim.bag.reader import BagReader, BagReadError
from tankcar_cosim.bag.reindex import REINDEX_KEY
from tankcar_cosim.bag.writer import BAG_STATE_KEY
from tankcar_cosim.topics import TANK_MOTION_TOPIC

#: exit status of a bag command given something that is not a readable bag
EXIT_BAD_INPUT = 2


def info_command(args: argparse.Namespace) -> int:
    try:
        reader = BagReader(args.bag)
    except BagReadError as error:
        print(f"tankcar bag info: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    counts = reader.message_counts()
    print(f"bag:       {reader.path}")
    print(
        f"file:      {reader.mcap_path.name}"
        + ("  (TRUNCATED: writer killed)" if reader.truncated else "")
    )
    if reader.truncated:
        print(
            f"           no summary ({reader.truncation_error}); read up to its last complete "
            f"chunk. `tankcar bag reindex {reader.path}` rewrites it as a complete bag."
        )
    custom = (reader.metadata or {}).get("custom_data") or {}
    if custom.get(BAG_STATE_KEY) == "recording":
        print("metadata:  written while recording: the writer never closed this bag")
    if custom.get(REINDEX_KEY):
        print(f"metadata:  rebuilt by tankcar bag reindex: {custom[REINDEX_KEY]}")
    print(f"duration:  {reader.duration_ns * 1e-9:.6f} s (simulated)")
    print(f"messages:  {sum(counts.values())}")
    print("topics:")
    width = max((len(t) for t in counts), default=10)
    for topic, type_name in sorted(reader.topics().items()):
        print(f"  {topic:<{width}}  {counts[topic]:>8}  {type_name}")
    info = reader.run_info()
    if info is None:
        print("run info:  none recorded")
        return 0
    print("run info:")
    print(f"  run_id:          {info.run_id}")
    print(f"  scenario:        {info.scenario_name}")
    print(f"  macro step:      {info.macro_step_ns} ns")
    coupling = coupling_steps_of(info.scenario_yaml)
    if coupling:
        steps = ", ".join(f"{name} {step_ms:g} ms" for name, step_ms in coupling.items())
        print(f"  coupling steps:  {steps}")
    end = f"{info.end_time_ns} ns" if info.end_time_ns else "set by the track"
    print(f"  planned end:     {end}")
    print(f"  seed:            {info.seed}")
    print(f"  host:            {info.host}")
    print(f"  participants:    {', '.join(info.participant_names)}")
    print(f"  versions:        {', '.join(info.versions)}")
    return 0


def coupling_steps_of(scenario_yaml: str) -> dict[str, float]:
    """run.coupling_step_ms of the resolved scenario RunInfo carries ({} if none or not
    readable: a bag of an older runtime, or a RunInfo written by hand)."""
    import yaml

    try:
        document = yaml.safe_load(scenario_yaml or "") or {}
        steps = (document.get("run") or {}).get("coupling_step_ms") or {}
        return {str(name): float(value) for name, value in dict(steps).items()}
    except (yaml.YAMLError, AttributeError, TypeError, ValueError):
        return {}


def reindex_command(args: argparse.Namespace) -> int:
    from tankcar_cosim.bag.reindex import ReindexError, reindex

    try:
        result = reindex(args.bag)
    except (ReindexError, BagReadError, OSError) as error:
        print(f"tankcar bag reindex: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    print(result.summary())
    print(f"metadata:  {result.mcap_path.parent / 'metadata.yaml'} rebuilt")
    return 0


def play_command(args: argparse.Namespace) -> int:
    from tankcar_cosim.launch import executable_path
    from tankcar_cosim.processes import ProcessGroupSet

    command = [
        str(executable_path("tankcar_cosim", "player")),
        "--ros-args",
        "-p",
        f"bag:={args.bag}",
    ]
    command += ["-p", f"rate:={float(args.rate)}", "-p", f"clock:={str(not args.no_clock).lower()}"]
    if args.topics:
        command += ["-p", f"topics:=[{','.join(args.topics)}]"]
    if args.wait_subscribers:
        command += ["-p", f"wait_subscribers:={args.wait_subscribers}"]
    if args.wait_topics:
        command += ["-p", f"wait_topics:=[{','.join(args.wait_topics)}]"]
    with ProcessGroupSet() as group:
        player = group.start(command, name="player")
        try:
            return player.wait()
        except KeyboardInterrupt:
            return 130


def open_loop_scenario(bag: str, scenario_file: str | None) -> dict:
    """The open-loop scenario: replay of the bag's TankMotion + the cargo participant."""
    reader = BagReader(bag)
    if scenario_file:
        recorded = yaml.safe_load(Path(scenario_file).read_text())
    else:
        info = reader.run_info()
        if info is None or not info.scenario_yaml:
            raise BagReadError(f"bag {bag} has no recorded scenario; give --scenario")
        recorded = yaml.safe_load(info.scenario_yaml)
    if "cargo" not in recorded:
        raise BagReadError("the scenario has no 'cargo' section")
    cargo_entry = {"name": "cargo"}
    for entry in recorded.get("participants") or []:
        if entry.get("name") == "cargo":
            cargo_entry = dict(entry)
    run = dict(recorded.get("run") or {})
    run.pop("end_time_s", None)  # the replay ends the run at the end of the bag
    return {
        "format": 1,
        "name": f"{recorded.get('name', 'run')}_open_loop",
        "description": f"open-loop cargo run against the TankMotion of {bag}",
        "run": run,
        "participants": [
            {
                "name": "replay",
                "package": "tankcar_cosim",
                "executable": "participant_node",
                "class": "tankcar_cosim.replay:BagReplayParticipant",
                "parameters": {
                    "bag": str(Path(bag).resolve()),
                    "topics": [TANK_MOTION_TOPIC],
                    "offsets": [1],
                },
                "config_section": None,
            },
            cargo_entry,
        ],
        "cargo": recorded["cargo"],
    }


def open_loop_command(args: argparse.Namespace) -> int:
    from tankcar_cosim import run_cli

    try:
        document = open_loop_scenario(args.bag, args.scenario)
    except (BagReadError, OSError, yaml.YAMLError) as error:
        print(f"tankcar bag open-loop: {error}", file=sys.stderr)
        return 2
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"{document['name']}.yaml"
        path.write_text(yaml.safe_dump(document, sort_keys=False))
        run_args = argparse.Namespace(
            scenario=str(path),
            out=args.out,
            set=args.set,
            in_process=args.in_process,
            quiet=False,
            no_visual=False,
        )
        return run_cli.run_command(run_args)


def register(subparsers) -> None:
    parser = subparsers.add_parser("bag", help="inspect and replay recorded bags")
    commands = parser.add_subparsers(dest="bag_command", metavar="BAG_COMMAND", required=True)
    info = commands.add_parser("info", help="topics, counts, duration and RunInfo of a bag")
    info.add_argument("bag", help="bag folder or .mcap file")
    info.set_defaults(func=info_command)
    reindex = commands.add_parser(
        "reindex",
        help="rebuild metadata.yaml; make the bag of a killed recorder a complete bag",
        description="Rebuild BAG/metadata.yaml from its MCAP file (as `ros2 bag reindex`). A "
        "file without summary (its writer was killed) is first rewritten from its complete "
        "chunks: same messages, times and sequence numbers; the partial last chunk is lost. "
        "Exit 0 done, 2 not a bag.",
    )
    reindex.add_argument("bag", help="bag folder")
    reindex.set_defaults(func=reindex_command)
    play = commands.add_parser("play", help="replay a bag with /clock")
    play.add_argument("bag")
    play.add_argument("--topics", nargs="+", help="topics to replay (default: all data topics)")
    play.add_argument("--rate", type=float, default=1.0, help="rate factor; 0: as fast as possible")
    play.add_argument("--no-clock", action="store_true", help="do not publish /clock")
    play.add_argument(
        "--wait-subscribers",
        type=int,
        default=0,
        metavar="N",
        help="play once any played topic has N subscribers (with --wait-topics: each of those)",
    )
    play.add_argument(
        "--wait-topics",
        nargs="+",
        metavar="TOPIC",
        help="play once each of these topics has --wait-subscribers (default 1) subscribers",
    )
    play.set_defaults(func=play_command)
    loop = commands.add_parser(
        "open-loop", help="run a cargo model against the recorded TankMotion of a bag"
    )
    loop.add_argument("bag")
    loop.add_argument("--out", help="bag folder of the open-loop run")
    loop.add_argument("--scenario", help="scenario giving the cargo section (default: recorded)")
    loop.add_argument("--set", action="append", metavar="KEY=VALUE", help="override (cargo.*)")
    loop.add_argument("--in-process", action="store_true", help="no DDS")
    loop.set_defaults(func=open_loop_command)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="tankcar")
    register(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(["bag", *(sys.argv[1:] if argv is None else argv)])
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
