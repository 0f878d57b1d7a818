"""Where an in-process coupled run spends its CPU time: microseconds per macro step by part.

Run (after ``. scripts/env.sh``; the scenario and ``--set`` as for ``tankcar run``)::

    python src/tankcar_cosim/benchmarks/bench_inprocess_breakdown.py \
        src/tankcar_track/scenarios/switch_300_1_11.yaml --set run.end_time_s=2

It runs ``tankcar run --in-process`` (``run_cli.run_in_process``, bag written to a temporary
folder) with every participant's ``do_step``, the vehicle's compiled sub-step loop
(``tankcar_vehicle.track_kernel.integrate_on_track``, when present), the bag sink's
``write`` and the visual channel wrapped by timers of this thread's CPU time
(``time.thread_time_ns``), and prints CPU microseconds per macro step for

- ``track``, ``vehicle``, ``cargo``: the participants' ``do_step`` (the vehicle's split into
  its compiled sub-step loop and the rest, its Python glue);
- ``bag sink``: records checked, encoded and written (visual channel apart);
- ``visual channel``: the visual messages computed and written;
- ``runtime``: the runner's own loop (inputs, output checks, StepCommand/StepDone records),
  the stepping loop's CPU time less all of the above;
- ``total``: the stepping loop (``InProcessRunner.run``), and its wall time.

Only public entry points and module attributes are wrapped, so the same script measures an
older checkout too (source that checkout's ``scripts/env.sh`` and run this file by path):
that is how before/after figures are taken in one invocation (``--repeat`` alternates
nothing by itself; run the two environments in turn). Timer calls cost ~1 us each, a few
per step, included in the part they wrap.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path


class _Timer:
    """CPU time of the calls it wraps; a call inside another one it times counts once."""

    def __init__(self):
        self.cpu_ns = 0
        self.calls = 0
        self._depth = 0

    def wrap(self, function):
        def timed(*args, **kwargs):
            self._depth += 1
            start = time.thread_time_ns()
            try:
                return function(*args, **kwargs)
            finally:
                self._depth -= 1
                if self._depth == 0:
                    self.cpu_ns += time.thread_time_ns() - start
                    self.calls += 1

        return timed


def measure(scenario_path: str, overrides: list[str]) -> dict[str, float]:
    """CPU us per macro step of each part of one in-process run (see the module docstring)."""
    from tankcar_cosim import inprocess, run_cli
    from tankcar_cosim.inprocess_bag import BagSink
    from tankcar_cosim.scenario import load_scenario

    timers = {
        name: _Timer()
        for name in ("track", "vehicle", "vehicle kernel", "cargo", "sink", "visual", "run")
    }
    wall = {"run": 0}
    original_init = inprocess.InProcessRunner.__init__
    original_run = inprocess.InProcessRunner.run

    def init(self, participants, *args, **kwargs):
        for participant in participants:
            name = participant.name if participant.name in timers else None
            if name is not None:
                participant.do_step = timers[name].wrap(participant.do_step)
        sink = kwargs.get("sink")
        if sink is not None:  # before the runner takes its methods
            sink.write = timers["sink"].wrap(sink.write)
            if hasattr(sink, "write_checked"):
                sink.write_checked = timers["sink"].wrap(sink.write_checked)
            if getattr(sink, "visual", None) is not None:
                sink.visual.take = timers["visual"].wrap(sink.visual.take)
                sink.visual.complete = timers["visual"].wrap(sink.visual.complete)
        original_init(self, participants, *args, **kwargs)

    def run(self):
        start = time.perf_counter_ns()
        try:
            return timers["run"].wrap(original_run)(self)
        finally:
            wall["run"] = time.perf_counter_ns() - start

    inprocess.InProcessRunner.__init__ = init
    inprocess.InProcessRunner.run = run
    kernel_module = None
    try:
        from tankcar_vehicle import track_kernel as kernel_module

        original_kernel = kernel_module.integrate_on_track
        kernel_module.integrate_on_track = timers["vehicle kernel"].wrap(original_kernel)
    except (ImportError, AttributeError):
        kernel_module = None
    try:
        scenario = load_scenario(scenario_path, overrides)
        with tempfile.TemporaryDirectory(prefix="tankcar_breakdown_") as tmp:
            code = run_cli.run_in_process(scenario, Path(tmp) / "bag", quiet=True)
        if code != 0:
            raise RuntimeError(f"the in-process run failed (exit {code})")
    finally:
        inprocess.InProcessRunner.__init__ = original_init
        inprocess.InProcessRunner.run = original_run
        if kernel_module is not None:
            kernel_module.integrate_on_track = original_kernel
    del BagSink
    steps = max(1, timers["vehicle"].calls or timers["track"].calls)
    per_step = {name: timer.cpu_ns / steps / 1e3 for name, timer in timers.items()}
    # the visual channel runs inside sink.write: report the sink without it
    per_step["sink"] -= per_step["visual"]
    parts = ("track", "vehicle", "cargo", "sink", "visual")
    per_step["runtime"] = per_step["run"] - sum(per_step[p] for p in parts)
    per_step["vehicle glue"] = per_step["vehicle"] - per_step["vehicle kernel"]
    per_step["steps"] = steps
    per_step["wall per step"] = wall["run"] / steps / 1e3
    per_step["real-time factor"] = scenario.macro_step_ns * steps / wall["run"]
    return per_step


ROWS = (
    ("track", "track"),
    ("vehicle kernel", "vehicle: compiled sub-steps"),
    ("vehicle glue", "vehicle: the rest of do_step"),
    ("cargo", "cargo"),
    ("sink", "bag sink (check, encode, write)"),
    ("visual", "visual channel"),
    ("runtime", "runtime (runner loop)"),
    ("run", "total CPU"),
    ("wall per step", "total wall"),
)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    args = parser.parse_args(argv)
    figures = measure(args.scenario, args.set)
    print(f"{figures['steps']} macro steps; CPU us per macro step (this thread)")
    print("| part | us per macro step |")
    print("|---|---|")
    for key, label in ROWS:
        print(f"| {label} | {figures[key]:.1f} |")
    print(f"real-time factor: {figures['real-time factor']:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
