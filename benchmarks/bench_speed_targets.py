"""The speed targets of the project, each against the reference configuration, in one run.

Run: ``. scripts/env.sh && python benchmarks/bench_speed_targets.py [--duration 3] [--skip-ros]``
(``make bench`` runs it with every other benchmark).

Measures, one after the other in this invocation (so the ratios share the machine's state):

1. the loaded car alone on the 300-1/11 crossover: ``tankcar vehicle bench --duration D
   --compare-reference`` (warm code; its last line ``real-time factor: X``), target 20;
2. the coupled run of ``src/tankcar_track/scenarios/switch_300_1_11.yaml`` in one process
   (``tankcar run ... --in-process``; simulated time over the runner's wall time), target 15;
3. the same over ROS (three nodes, recorder; simulated time over the ``stepping_wall_s`` of
   the END line), target 10;

each with the scenario's default settings and with the reference configuration (today's
integrator at 0.1 ms, a 1 ms macro step, the cargo coupled at every macro step)::

    --set vehicle.integrator=symplectic_euler --set vehicle.substep_s=0.0001
    --set run.macro_step_ms=1 --set run.coupling_step_ms.cargo=1

and prints one table: real-time factor of the default, of the reference, their ratio, the
target and whether it is met. Wall-clock figures: on a shared machine they move with the
load, which the table prints beside them; compare ratios, not single figures across runs.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "src/tankcar_track/scenarios/switch_300_1_11.yaml"
REFERENCE = (
    "vehicle.integrator=symplectic_euler",
    "vehicle.substep_s=0.0001",
    "run.macro_step_ms=1",
    "run.coupling_step_ms.cargo=1",
)
TARGETS = {"vehicle alone": 20.0, "coupled, in-process": 15.0, "coupled, ROS": 10.0}


class BenchError(RuntimeError):
    """A measured command failed or printed no figure."""


def _run(command: list[str]) -> str:
    done = subprocess.run(command, capture_output=True, text=True, cwd=REPO)
    output = done.stdout + done.stderr
    if done.returncode != 0:
        raise BenchError(f"{' '.join(command)} failed ({done.returncode}):\n{output[-2000:]}")
    return output


def vehicle_alone(duration_s: float) -> tuple[float, float]:
    """(default, reference) real-time factors of ``tankcar vehicle bench``."""
    output = _run(
        ["tankcar", "vehicle", "bench", "--duration", str(duration_s), "--compare-reference"]
    )
    factors = [float(x) for x in re.findall(r"^real-time factor: ([0-9.]+)", output, re.M)]
    if len(factors) < 2:
        raise BenchError(f"tankcar vehicle bench printed no reference and default:\n{output}")
    return factors[-1], factors[0]


def coupled(duration_s: float, in_process: bool, reference: bool) -> float:
    """Real-time factor of one ``tankcar run`` of the crossover."""
    with tempfile.TemporaryDirectory(prefix="tankcar_bench_") as tmp:
        command = [
            "tankcar",
            "run",
            str(SCENARIO),
            "--out",
            str(Path(tmp) / "bag"),
            "--set",
            f"run.end_time_s={duration_s}",
        ]
        for setting in REFERENCE if reference else ():
            command += ["--set", setting]
        if in_process:
            command.append("--in-process")
        output = _run(command)
    if in_process:
        found = re.search(r"([0-9.]+) s simulated in ([0-9.]+) s", output)
        if found is None:
            raise BenchError(f"no 'simulated in' line from the in-process run:\n{output}")
        return float(found.group(1)) / float(found.group(2))
    found = re.search(r"stepping_wall_s=([0-9.]+)", output)
    if found is None:
        raise BenchError(f"no stepping_wall_s in the END line of the ROS run:\n{output}")
    return duration_s / float(found.group(1))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0, help="simulated s per run")
    parser.add_argument(
        "--vehicle-duration", type=float, default=5.0, help="simulated s, vehicle alone"
    )
    parser.add_argument("--skip-ros", action="store_true", help="no three-node ROS run")
    args = parser.parse_args()
    rows = []
    try:
        rows.append(("vehicle alone", *vehicle_alone(args.vehicle_duration)))
        rows.append(
            (
                "coupled, in-process",
                coupled(args.duration, True, False),
                coupled(args.duration, True, True),
            )
        )
        if not args.skip_ros:
            rows.append(
                (
                    "coupled, ROS",
                    coupled(args.duration, False, False),
                    coupled(args.duration, False, True),
                )
            )
    except BenchError as error:
        print(f"bench_speed_targets: {error}", file=sys.stderr)
        return 1
    print(
        f"machine: {platform.machine()}, {os.cpu_count()} cores, Python "
        f"{platform.python_version()}, 1-min load at the end {os.getloadavg()[0]:.2f}"
    )
    print("| case | default RTF | reference RTF | default / reference | target | met |")
    print("|---|---|---|---|---|---|")
    for name, default, reference in rows:
        target = TARGETS[name]
        met = "yes" if default >= target else "no"
        print(
            f"| {name} | {default:.3f} | {reference:.3f} | {default / reference:.2f} | "
            f">= {target:g} | {met} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
