"""Benchmark of `tankcar metrics` on a synthetic bag of a realistic size.

    (from the repository root) . scripts/env.sh && \
        PYTHONPATH=src/tankcar_analysis:src/tankcar_cosim python \
        src/tankcar_analysis/benchmarks/bench_metrics.py [--steps 15000]

Default 15 000 steps = 30 s of simulated time at the 2 ms macro step (a switch run), with
wheel-rail contacts, vehicle state and slosh wrench recorded every step (3 x 15 000 messages).
Prints the wall time of each stage and ratios against baselines measured in the same run:

- bag reading (decode + align) against iterating the raw MCAP records without decoding them
  (the I/O floor), and against the same reading with per-message mcap_ros2 decoding instead
  of the numpy fixed-prefix decoding (tankcar_cosim.cdr.columns);
- the vectorized measures + all shipped criteria sets against a plain per-sample Python loop
  computing only Y/Q, unloading ratio and Weinstock ratio (the simple baseline).
"""

from __future__ import annotations

import argparse
import math
import tempfile
import time
from pathlib import Path

import numpy as np
from mcap.records import Message
from mcap.stream_reader import StreamReader

from tankcar_analysis import bag_series
from tankcar_analysis.criteria import available_criteria_sets, evaluate, load_criteria_set
from tankcar_analysis.plots import plot_run
from tankcar_analysis.run_data import load_run
from tankcar_analysis.run_measures import RunMeasures
from tankcar_analysis.summary import write_timeseries_csv
from tankcar_analysis.synthetic import uniform_run, write_run_bag


def synthetic_switch_like_run(steps: int):
    """Oscillating lateral forces, unloading and flange contacts on every wheel."""
    run = uniform_run(steps, speed=17.0)
    t = run.time_s
    phase = np.arange(8) * 0.3
    wave = np.sin(2 * np.pi * 0.6 * t[:, None] + phase[None, :])
    q0 = run.static_vertical_force
    run.vertical_force[:] = q0 * (1.0 - 0.5 * wave)
    run.lateral_force[:] = 25e3 * wave
    run.flange_contact[:] = wave > 0.7
    run.contact_angle[:] = np.where(run.flange_contact, math.radians(65.0), 0.05)
    run.car_body_roll[:] = 0.02 * np.sin(2 * np.pi * 0.5 * t)
    run.slosh_lateral_force[:] = 60e3 * np.sin(2 * np.pi * 0.47 * t)
    return run


def loop_baseline(run) -> float:
    """Per-sample Python loop: Y/Q, unloading and Weinstock, the textbook way."""
    worst = 0.0
    y, q, q0 = run.lateral_force.tolist(), run.vertical_force.tolist(), run.static_vertical_force
    q0 = q0.tolist()
    angle, flange = run.contact_angle.tolist(), run.flange_contact.tolist()
    for i in range(run.sample_count):
        for j in range(4):
            ratios = []
            for w in (2 * j, 2 * j + 1):
                ratios.append(abs(y[i][w] / q[i][w]) if q[i][w] > 0.01 * q0[i][w] else math.nan)
                worst = min(worst, (q[i][w] - q0[i][w]) / q0[i][w])
            side = 2 * j + (1 if flange[i][2 * j + 1] else 0)
            if flange[i][2 * j] or flange[i][2 * j + 1]:
                tan_b = math.tan(angle[i][side])
                denominator = (tan_b - 0.25) / (1 + 0.25 * tan_b) + 0.25
                worst = max(worst, (ratios[0] + ratios[1]) / denominator)
    return worst


def timed(function, *args, repeat=3):
    best = math.inf
    for _ in range(repeat):
        start = time.perf_counter()
        result = function(*args)
        best = min(best, time.perf_counter() - start)
    return best, result


def raw_iteration(bag: Path) -> int:
    """Every record of the bag, linearly, nothing decoded (what load_run's scan does)."""
    count = 0
    for file in sorted(bag.glob("*.mcap")):
        with open(file, "rb") as stream:
            for record in StreamReader(stream, skip_magic=False).records:
                count += isinstance(record, Message)
    return count


def load_run_reference_decoding(bag: Path):
    """load_run with the numpy fast path switched off: mcap_ros2 decodes message by message."""
    original = bag_series._columns_fast
    bag_series._columns_fast = lambda reader, payloads, names: None
    try:
        return load_run(bag)
    finally:
        bag_series._columns_fast = original


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=15000)
    args = parser.parse_args()
    run = synthetic_switch_like_run(args.steps)
    criteria_sets = [load_criteria_set(name) for name in available_criteria_sets()]
    with tempfile.TemporaryDirectory() as tmp:
        start = time.perf_counter()
        bag = write_run_bag(Path(tmp) / "bench", run)
        write_s = time.perf_counter() - start
        raw_s, messages = timed(raw_iteration, bag)
        read_s, loaded = timed(load_run, bag, repeat=3)
        reference_s, _ = timed(load_run_reference_decoding, bag, repeat=1)

        def vectorized():
            measures = RunMeasures.compute(loaded)
            for criteria_set in criteria_sets:
                evaluate(loaded, criteria_set)
            return measures

        measures_s, measures = timed(vectorized)
        loop_s, _ = timed(loop_baseline, loaded, repeat=1)
        csv_s, _ = timed(write_timeseries_csv, measures, Path(tmp) / "t.csv", repeat=1)
        plot_s, paths = timed(plot_run, measures, Path(tmp), repeat=1)
    simulated_s = args.steps * 0.002
    print(f"steps: {args.steps} ({simulated_s:.0f} s simulated at 2 ms), messages: {messages}")
    print(f"write synthetic bag (not part of metrics):   {write_s:8.3f} s")
    print(f"baseline raw MCAP iteration, no decoding:    {raw_s:8.3f} s")
    print(f"baseline load_run, per-message decoding:     {reference_s:8.3f} s")
    print(
        f"load_run (numpy CDR decode + align):         {read_s:8.3f} s"
        f"   ratio to raw iteration {read_s / raw_s:5.2f},"
        f" speed-up over per-message {reference_s / read_s:5.1f}"
    )
    print(f"measures + {len(criteria_sets)} criteria sets (vectorized):    {measures_s:8.3f} s")
    print(
        f"baseline per-sample loop (Y/Q, unl., W only):{loop_s:8.3f} s"
        f"   loop / vectorized {loop_s / measures_s:6.1f}"
    )
    print(f"CSV time series:                             {csv_s:8.3f} s")
    print(f"{len(paths)} PNG plots:                                {plot_s:8.3f} s")
    total = read_s + measures_s + csv_s + plot_s
    print(
        f"total metrics for one bag:                   {total:8.3f} s"
        f"   ({simulated_s / total:.1f} x faster than simulated time)"
    )


if __name__ == "__main__":
    main()
