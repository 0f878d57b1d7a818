"""The coupled run's speed in this checkout against another one, measured in turn in one run.

Run: ``python benchmarks/bench_compare_checkouts.py OTHER_ROOT [--duration 2] [--rounds 2]
[--skip-ros] [--breakdown]`` (no environment needed: each measurement sources the
``scripts/env.sh`` of its checkout in a fresh shell; OTHER_ROOT is a built checkout, e.g.
``git worktree add --detach ../tankcar-base main`` + ``make setup`` there, a path beside
this checkout).

Each round measures, for the other checkout then this one: the crossover
``src/tankcar_track/scenarios/switch_300_1_11.yaml`` with its default settings for
``--duration`` simulated seconds in one process (``tankcar run --in-process``: simulated
time over the runner's wall time) and over ROS (three nodes and the recorder: simulated
time over the ``stepping_wall_s`` of the END line). ``--breakdown`` adds this checkout's
``src/tankcar_cosim/benchmarks/bench_inprocess_breakdown.py`` run in both checkouts'
environments (CPU us per macro step by part; it wraps public entry points only). It prints
every figure and the median ratio this / other per case. On a shared machine single
figures move with the load: compare the ratios.
"""

from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]
SCENARIO = "src/tankcar_track/scenarios/switch_300_1_11.yaml"
BREAKDOWN = HERE / "src/tankcar_cosim/benchmarks/bench_inprocess_breakdown.py"


def _shell(root: Path, command: str) -> str:
    done = subprocess.run(
        ["bash", "-c", f". scripts/env.sh >/dev/null && {command}"],
        cwd=root,
        capture_output=True,
        text=True,
    )
    output = done.stdout + done.stderr
    if done.returncode != 0:
        raise RuntimeError(f"{root}: {command} failed ({done.returncode}):\n{output[-2000:]}")
    return output


def real_time_factor(root: Path, duration_s: float, in_process: bool) -> float:
    with tempfile.TemporaryDirectory(prefix="tankcar_compare_") as tmp:
        command = f"tankcar run {SCENARIO} --out {tmp}/bag --set run.end_time_s={duration_s}"
        output = _shell(root, command + (" --in-process" if in_process else ""))
    if in_process:
        found = re.search(r"([0-9.]+) s simulated in ([0-9.]+) s", output)
        return float(found.group(1)) / float(found.group(2))
    found = re.search(r"stepping_wall_s=([0-9.]+)", output)
    return duration_s / float(found.group(1))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("other", type=Path, help="root of the other (built) checkout")
    parser.add_argument("--duration", type=float, default=2.0, help="simulated s per run")
    parser.add_argument("--rounds", type=int, default=2)
    parser.add_argument("--skip-ros", action="store_true")
    parser.add_argument("--breakdown", action="store_true")
    args = parser.parse_args()
    roots = {"other": args.other.resolve(), "this": HERE}
    cases = ["in-process"] + ([] if args.skip_ros else ["ROS"])
    figures = {(case, name): [] for case in cases for name in roots}
    for round_index in range(args.rounds):
        for case in cases:
            for name, root in roots.items():
                factor = real_time_factor(root, args.duration, case == "in-process")
                figures[case, name].append(factor)
                print(f"round {round_index + 1} {case:10s} {name:5s} RTF {factor:.3f}", flush=True)
    if args.breakdown:
        for name, root in roots.items():
            print(f"--- breakdown, {name} checkout ({root})")
            print(
                _shell(
                    root,
                    f"python {BREAKDOWN} {SCENARIO} --set run.end_time_s={args.duration}",
                ).strip()
            )
    print(f"machine: {os.cpu_count()} cores, 1-min load at the end {os.getloadavg()[0]:.2f}")
    print("| case | other RTF (each round) | this RTF (each round) | median this / other |")
    print("|---|---|---|---|")
    for case in cases:
        other, this = figures[case, "other"], figures[case, "this"]
        ratio = statistics.median(t / o for t, o in zip(this, other, strict=True))
        print(
            f"| {case} | {', '.join(f'{x:.3f}' for x in other)} | "
            f"{', '.join(f'{x:.3f}' for x in this)} | {ratio:.2f} |"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
