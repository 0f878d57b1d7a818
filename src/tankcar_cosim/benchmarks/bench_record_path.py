"""CPU time of the in-process record path and of the track's step, per macro step.

Run (after ``. scripts/env.sh``)::

    python src/tankcar_cosim/benchmarks/bench_record_path.py [--steps 100] [--rounds 7]

Records a short in-process run of ``src/tankcar_track/scenarios/switch_300_1_11.yaml``
(``--steps`` macro steps), then replays its records, in the runner's
order, through a fresh :class:`tankcar_cosim.inprocess_bag.BagSink` the way the runner
hands them over: the participants' outputs checked (``check_record``, the runner's
``check_outputs``), then every record to the sink (``write_checked`` where the sink has
it, else ``write``), with the visual channel off and at 25 Hz. Timed from the STEP 2
command on (the topics are added, the route drawn and the first frame written before), best of
``--rounds``; and the track participant's ``do_step`` over 1000 steps. Thread CPU time,
microseconds per macro step. Only public entry points are used, so the same file measures
an older checkout too (source its ``scripts/env.sh`` and run this file by path): that is
how the before/after figures of docs/cosim.md "Performance" are taken, in turn.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

SCENARIO = "src/tankcar_track/scenarios/switch_300_1_11.yaml"
REPO = Path(__file__).resolve().parents[3]
OUTPUTS = {
    "/tankcar/track_input",
    "/tankcar/tank_motion",
    "/tankcar/wheel_rail",
    "/tankcar/vehicle_state",
    "/tankcar/slosh_wrench",
    "/tankcar/cargo_properties",
}
LATCHED = {"/tankcar/cargo_properties", "/tankcar/run_info"}


def record_run(steps: int) -> list[tuple[str, object]]:
    """(topic, record) of a short in-process run, in the order the runner emitted them."""
    from tankcar_cosim import inprocess, run_cli
    from tankcar_cosim.scenario import load_scenario

    emitted: list[tuple[str, object]] = []
    original = inprocess.InProcessRunner._emit

    def emit(self, topic, record, *args, **kwargs):
        emitted.append((topic, record))
        return original(self, topic, record, *args, **kwargs)

    inprocess.InProcessRunner._emit = emit
    try:
        scenario = load_scenario(REPO / SCENARIO, [f"run.end_time_s={steps * 0.002}"])
        with tempfile.TemporaryDirectory(prefix="tankcar_record_path_") as tmp:
            if run_cli.run_in_process(scenario, Path(tmp) / "bag", quiet=True) != 0:
                raise RuntimeError("the in-process run failed")
    finally:
        inprocess.InProcessRunner._emit = original
    return emitted


def replay(records, visual_rate_hz: float) -> float:
    """us per macro step of the record path from STEP 1 on (module docstring)."""
    from tankcar_cosim.bag.writer import BagWriter
    from tankcar_cosim.inprocess_bag import BagSink
    from tankcar_cosim.messages import check_record

    with tempfile.TemporaryDirectory(prefix="tankcar_record_path_") as tmp:
        sink = BagSink(BagWriter(Path(tmp) / "bag"), visual_rate_hz=visual_rate_hz)
        checked = getattr(sink, "write_checked", None)
        commands, start, timed = 0, None, -1
        for topic, record in records:
            if topic == "/tankcar/step":
                commands += 1
                timed += start is not None
                if commands == 4:  # INITIALIZE, STEP 0, 1 (whose command completes step 0:
                    # route and first frame), then from STEP 2 on: timed
                    start = time.thread_time_ns()
            latched = topic in LATCHED
            if topic in OUTPUTS:
                check_record(record, topic)
            if checked is not None and topic != "/tankcar/run_info":
                checked(topic, record, latched)
            else:
                sink.write(topic, record, latched)
        spent = time.thread_time_ns() - start
        sink.close()
        sink.writer.close()
    return spent / max(1, timed) / 1e3


def track_step_us(rounds: int) -> float:
    from tankcar_cosim.yaml_numbers import safe_load
    from tankcar_track.participant import TrackParticipant

    participant = TrackParticipant()
    participant.configure(safe_load((REPO / SCENARIO).read_text())["track"])
    best = None
    for _ in range(rounds):
        participant.initialize(0, {})
        start = time.thread_time_ns()
        for k in range(1, 1001):
            participant.do_step(k, k * 2_000_000, 2_000_000, {})
        spent = time.thread_time_ns() - start
        best = spent if best is None else min(best, spent)
    return best / 1000 / 1e3


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100)
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args()
    records = record_run(args.steps)
    for rate in (0.0, 25.0):
        best = min(replay(records, rate) for _ in range(args.rounds))
        print(f"record path (output checks + bag sink), visual {rate:g} Hz: {best:.1f} us/step")
    print(f"track do_step: {track_step_us(args.rounds):.1f} us/step")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
