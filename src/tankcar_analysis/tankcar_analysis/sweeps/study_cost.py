"""The full study's cost, measured.

``python -m tankcar_analysis.sweeps.study_cost measure|estimate``.

``measure STUDY.yaml...`` runs one representative case of each (full study) sweep file for a
short simulated time, twice, in this process (the sweeps' ``in-process`` mode, bag written as
a sweep run writes it), and records the CPU time of both runs (``time.process_time``: all
threads of this process, so a busy machine slows the wall clock but hardly the figure).
From the two runs of simulated length T1 < T2 and CPU times c1, c2::

    rate  = (c2 - c1) / (T2 - T1)          CPU seconds per simulated second
    setup = c1 - rate T1                   CPU seconds per run before the first step

(setup: participants' configuration, the static equilibrium). A warm-up run of WARM_UP_S
first takes the one-off costs of a fresh process out of both: imports, numba caches, the
contact tables and the cargo's mode solution, which the process keeps (lru caches) for the
next runs, as a sweep worker does; its CPU time is recorded as ``first_run_cpu_s``. The
representative case is the study's heaviest: the liquid model with yaw sections
(multimodal_yaw) where the study varies the cargo model, a search at the middle of its
bracket; the estimate is therefore an upper bound for the other cargo models.

The rows go to a CSV (default ``docs/results/study_cost.csv``; a study already in it is
replaced), with the commit, machine, load and date of the measurement. ``estimate`` prints,
from that CSV, each study file's estimated CPU time on one worker::

    cost = first run + runs x setup + simulated time x rate

runs and simulated time as :func:`tankcar_analysis.sweeps.report.study_estimate` counts them
(grid/cases runs plus 2 + ceil(log2(width / tolerance)) per search instance, each run's
simulated time from its scenario); the first run's cost once (one worker: one fresh
process). Not in it: the mode solution of each further fill ratio, which a worker pays at
its first run of that fill (at most the first run's cost per fill and worker).
``measure`` prints the same table when it is done. The results document (docs/results.md)
prints this table from the same CSV.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import os
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from ..errors import AnalysisError

COLUMNS = (
    "study_file",
    "study",
    "case",
    "first_run_cpu_s",
    "short_simulated_s",
    "long_simulated_s",
    "short_cpu_s",
    "long_cpu_s",
    "short_wall_s",
    "long_wall_s",
    "setup_cpu_s",
    "cpu_per_simulated_s",
    "load_average_1min",
    "commit",
    "machine",
    "measured_utc",
)
SHORT_S, LONG_S, WARM_UP_S = 0.5, 2.0, 0.02
HEAVIEST_MODEL = "multimodal_yaw"
DEFAULT_COST_FILE = Path("docs/results/study_cost.csv")


class CostError(AnalysisError):
    """A study file cannot be measured or the cost file cannot be read."""


def representative_point(spec) -> dict[str, Any]:
    """The overrides of the study's heaviest case (module docstring)."""
    candidates = []
    for search in spec.searches:
        middle = 0.5 * (search.lower + search.upper)
        for outer in search.outer_points() or [{}]:
            candidates.append({**outer, search.parameter: middle})
    candidates += spec.run_points()
    if not candidates:
        raise CostError(f"{spec.path}: no run to measure")
    heaviest = [c for c in candidates if c.get("cargo.model") == HEAVIEST_MODEL]
    return (heaviest or candidates)[0]


def _timed_run(spec, point: dict[str, Any], end_time_s: float, folder: Path) -> dict[str, float]:
    from tankcar_cosim.run_cli import EXIT_OK, run_in_process
    from tankcar_cosim.scenario import load_scenario

    from .file import override_strings

    overrides = {**spec.overrides, **point, "run.end_time_s": end_time_s}
    scenario = load_scenario(spec.scenario_path, override_strings(overrides))
    bag = folder / f"bag_{end_time_s:g}"
    cpu, wall = time.process_time(), time.monotonic()
    code = run_in_process(scenario, bag, quiet=True)
    cpu, wall = time.process_time() - cpu, time.monotonic() - wall
    if code != EXIT_OK:
        raise CostError(f"{spec.path}: the run of {end_time_s} s failed (exit {code})")
    return {"cpu_s": cpu, "wall_s": wall, "simulated_s": end_time_s}


def measure_study(path: Path, short_s: float = SHORT_S, long_s: float = LONG_S) -> dict:
    """One cost row of a study file (module docstring)."""
    from .engine import source_state
    from .file import load_sweep

    if not 0 < short_s < long_s:
        raise CostError(f"durations must satisfy 0 < short < long, got {short_s}, {long_s}")
    spec = load_sweep(path)
    point = representative_point(spec)
    with tempfile.TemporaryDirectory(prefix="tankcar_cost_") as folder:
        first = _timed_run(spec, point, WARM_UP_S, Path(folder))
        short = _timed_run(spec, point, short_s, Path(folder))
        long = _timed_run(spec, point, long_s, Path(folder))
    rate = (long["cpu_s"] - short["cpu_s"]) / (long_s - short_s)
    setup = max(short["cpu_s"] - rate * short_s, 0.0)
    root = _repository_root()
    state = source_state(Path(__file__).resolve().parent)
    commit = state.get("commit") or "not recorded"
    if state.get("tracked_files_changed"):
        commit += f" (+{state['tracked_files_changed']} changed files)"
    return {
        "study_file": _relative(Path(path), root),
        "study": spec.name,
        "case": " ".join(f"{k}={v}" for k, v in point.items()),
        "first_run_cpu_s": f"{first['cpu_s']:.3f}",
        "short_simulated_s": repr(short_s),
        "long_simulated_s": repr(long_s),
        "short_cpu_s": f"{short['cpu_s']:.3f}",
        "long_cpu_s": f"{long['cpu_s']:.3f}",
        "short_wall_s": f"{short['wall_s']:.3f}",
        "long_wall_s": f"{long['wall_s']:.3f}",
        "setup_cpu_s": f"{setup:.3f}",
        "cpu_per_simulated_s": f"{rate:.3f}",
        "load_average_1min": f"{os.getloadavg()[0]:.2f}",
        "commit": commit,
        "machine": f"{platform.system()} {platform.machine()}, {os.cpu_count()} CPUs, "
        f"Python {platform.python_version()}",
        "measured_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
    }


def _repository_root() -> Path | None:
    from .report import repository_root

    return repository_root()


def _relative(path: Path, root: Path | None) -> str:
    path = path.resolve()
    if root is not None and path.is_relative_to(root):
        return str(path.relative_to(root))
    return str(path)


def read_costs(path: str | Path) -> list[dict[str, str]]:
    path = Path(path)
    if not path.is_file():
        return []
    with open(path, newline="") as handle:
        rows = list(csv.DictReader(handle))
    for index, row in enumerate(rows):
        missing = [c for c in COLUMNS if c not in row]
        if missing:
            raise CostError(f"{path}: row {index + 1}: no column {missing[0]}")
        for column in ("first_run_cpu_s", "setup_cpu_s", "cpu_per_simulated_s"):
            try:
                float(row[column])
            except ValueError:
                raise CostError(
                    f"{path}: row {index + 1}: {column} is not a number ({row[column]!r})"
                ) from None
    return rows


def write_costs(rows: list[dict[str, str]], path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    with open(partial, "w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=COLUMNS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    partial.replace(path)
    return path


def estimates(costs: list[dict[str, str]], root: Path | None) -> list[dict[str, Any]]:
    """Per cost row: the study file's runs, simulated time and estimated CPU time [s]."""
    from .report import study_estimate

    rows = []
    for cost in costs:
        path = Path(cost["study_file"])
        if not path.is_absolute() and root is not None:
            path = root / path
        counted = study_estimate(path)
        cpu = (
            float(cost["first_run_cpu_s"])
            + counted["runs"] * float(cost["setup_cpu_s"])
            + counted["simulated_s"] * float(cost["cpu_per_simulated_s"])
        )
        rows.append({**cost, **counted, "path": path, "cpu_s": cpu})
    return rows


def estimate_table(rows: list[dict[str, Any]]) -> str:
    lines = [
        f"{'study file':58} {'runs':>5} {'simulated s':>11} {'CPU s/sim s':>11} "
        f"{'setup CPU s':>11} {'first run':>9} {'CPU h':>8}"
    ]
    for row in rows:
        lines.append(
            f"{row['study_file']:58} {row['runs']:5d} {row['simulated_s']:11.0f} "
            f"{float(row['cpu_per_simulated_s']):11.2f} {float(row['setup_cpu_s']):11.1f} "
            f"{float(row['first_run_cpu_s']):9.1f} {row['cpu_s'] / 3600.0:8.2f}"
        )
    total = sum(r["cpu_s"] for r in rows) / 3600.0
    lines.append(f"{'total (one worker; N free cores divide it by N)':58} {'':>57}{total:8.2f}")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m tankcar_analysis.sweeps.study_cost",
        description="Measure and estimate the full study's cost (docs/sweeps.md).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    measure = sub.add_parser("measure", help="time one short case per study file")
    measure.add_argument("studies", nargs="+", metavar="STUDY.yaml")
    measure.add_argument("--out", default=str(DEFAULT_COST_FILE), help="cost CSV")
    measure.add_argument("--short", type=float, default=SHORT_S, help="T1 [s simulated]")
    measure.add_argument("--long", type=float, default=LONG_S, help="T2 [s simulated]")
    estimate = sub.add_parser("estimate", help="print the estimate from the cost CSV")
    estimate.add_argument("--costs", default=str(DEFAULT_COST_FILE), help="cost CSV")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    root = _repository_root()
    try:
        if args.command == "measure":
            rows = read_costs(args.out)
            for study in args.studies:
                row = measure_study(Path(study), args.short, args.long)
                print(
                    f"{row['study']}: {row['cpu_per_simulated_s']} CPU s per simulated s, "
                    f"setup {row['setup_cpu_s']} CPU s ({row['case']}; load "
                    f"{row['load_average_1min']})",
                    file=sys.stderr,
                )
                rows = [r for r in rows if r["study_file"] != row["study_file"]] + [row]
                write_costs(rows, args.out)
            costs = read_costs(args.out)
        else:
            costs = read_costs(args.costs)
            if not costs:
                print(f"study_cost: no cost rows in {args.costs} (run measure)", file=sys.stderr)
                return 2
        print(estimate_table(estimates(costs, root)))
    except AnalysisError as error:
        print(f"study_cost: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
