"""Macro step and coupling accuracy (SPEC 4.4; docs/cosim.md "Macro step and coupling accuracy").

The run of the SPEC 4.4 tests (test_vehicle_track_running.py): the loaded car with water at
74 % (multimodal_yaw) through the first turnout of the 300-1/11 crossover (20 m approach),
17 m/s, in-process lockstep (track -> vehicle -> cargo), at several macro steps, and at the
finest macro step with the cargo coupled every N macro steps. Prints per run the peak
|car body roll| and the peak unloading (Q0 - Q)/Q0 of the wheel loads low-passed at 20 Hz
(4th order, zero phase) from the record's own samples, both relative to the first run, and,
for the runs finer than the coarsest macro step, the peak unloading from every n-th sample
only (the record a coarser macro step would have) at every sampling offset.

    python src/tankcar_vehicle/benchmarks/investigate_macro_step_coupling.py \
        [--macro-steps-ms 0.5 1 2 5] [--duration 4.0] [--cargo-macro-ms 1] [--cargo-every 5]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from scipy.signal import butter, sosfiltfilt

from tankcar_cosim.inprocess import InProcessRunner
from tankcar_cosim.participant import scenario_participants
from tankcar_cosim.scenario import load_scenario
from tankcar_track.scenario import resolve_scenario_path

#: The first turnout with a 20 m approach: the car starts on tangent.
APPROACH_OVERRIDE = "track.route.0.length=20.0"


def crossover_participants() -> list:
    """Track, vehicle and cargo of switch_300_1_11.yaml, approach shortened."""
    scenario = load_scenario(resolve_scenario_path("switch_300_1_11"), [APPROACH_OVERRIDE])
    return scenario_participants(scenario)


def run(macro_step_ms: float, duration_s: float, cargo_every: int = 1) -> dict:
    participants = crossover_participants()
    macro_step_ns = round(macro_step_ms * 1e6)
    steps = round(duration_s * 1e9 / macro_step_ns)
    start = time.process_time()
    result = InProcessRunner(
        participants,
        macro_step_ns,
        steps * macro_step_ns,
        keep_history=True,
        coupling_steps={"cargo": cargo_every},
    ).run()
    contacts = result.history["/tankcar/wheel_rail"]
    return dict(
        dt=macro_step_ns * 1e-9,
        roll=np.array([r.car_body_roll for r in result.history["/tankcar/vehicle_state"]]),
        loads=np.array([c.vertical_force for c in contacts]),
        static=np.asarray(contacts[0].static_vertical_force, float),
        cpu=time.process_time() - start,
    )


def peak_unloading(result: dict, every: int = 1, offset: int = 0) -> float:
    """Peak (Q0 - Q)/Q0 [4.18] of the 20 Hz low-passed loads of every ``every``-th sample."""
    loads = result["loads"][offset::every]
    sos = butter(4, 20.0, fs=1.0 / (result["dt"] * every), output="sos")
    return float(((result["static"] - sosfiltfilt(sos, loads, axis=0)) / result["static"]).max())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--macro-steps-ms", type=float, nargs="+", default=[0.5, 1.0, 2.0, 5.0])
    parser.add_argument("--duration", type=float, default=4.0, help="simulated time [s]")
    parser.add_argument("--cargo-macro-ms", type=float, default=1.0, help="extra run's macro step")
    parser.add_argument(
        "--cargo-every", type=int, default=5, help="extra run's cargo coupling step (macro steps)"
    )
    args = parser.parse_args(argv)
    steps = sorted(args.macro_steps_ms)
    cases = [(f"{m:g} ms", m, 1) for m in steps]
    if args.cargo_every > 1:
        m = args.cargo_macro_ms
        cases.append((f"{m:g} ms, cargo every {m * args.cargo_every:g} ms", m, args.cargo_every))
    results = {label: run(m, args.duration, n) for label, m, n in cases}
    reference = results[cases[0][0]]
    roll_0, unloading_0 = np.abs(reference["roll"]).max(), peak_unloading(reference)
    coarsest = steps[-1]
    print(f"reference {cases[0][0]}: peak roll {roll_0 * 1e3:.3f} mrad, peak unloading")
    print(f"{unloading_0:.4f}; relative differences; last column: every {coarsest:g} ms sample")
    print(f"| run | peak roll | peak unloading | every {coarsest:g} ms sample, offsets | CPU s |")
    print("|---|---|---|---|---|")
    for (label, m, _), result in zip(cases, results.values(), strict=True):
        roll = np.abs(result["roll"]).max()
        unloading = peak_unloading(result)
        every = round(coarsest / m)
        coarse = ""
        if every > 1 and abs(every * m - coarsest) < 1e-9:
            coarse = ", ".join(f"{peak_unloading(result, every, o):.4f}" for o in range(every))
        print(
            f"| {label} | {100 * (roll / roll_0 - 1):+.2f} % | {unloading:.4f} "
            f"({100 * (unloading / unloading_0 - 1):+.2f} %) | {coarse} | {result['cpu']:.1f} |"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
