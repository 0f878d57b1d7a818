"""Frame invariance of the wheel forces (issue 15, docs/vehicle_on_track.md "Invariance").

The loaded car through the first curvature step (0 -> 1/300) of the 300-1/11 crossover at
17 m/s, started on tangent with the front wheelset 1 m before the step (approach shortened to
12 m), with F following the moving average of the route over different windows, at several
sub-steps. Prints, as fractions of the peak of Q resp. |Y| over the eight wheels and over the
evaluated interval (the record runs on past it, so that the zero-phase filter's values in it
come from the record and not from its end padding):

- per sub-step, the differences of every window's run against the reference window's
  (filtered (20 Hz, 4th order, zero phase) histories, raw rms, raw per-wheel extremes, raw
  single samples);
- per window, the differences between successive sub-steps (h against h/2, same frame):
  the model's own discretisation error at h;
- per run, the biggest raw wheel-load jump within one macro step while the car body point
  crosses the step (fraction of the static load, and which wheel) and the samples at which a
  side bearing closes (its normal force from zero to positive).

    python src/tankcar_vehicle/benchmarks/investigate_frame_invariance.py \
        [--substeps 1e-4 5e-5 2.5e-5 1.25e-5] [--windows 9.13 5.0 2.5] [--duration 0.9] \
        [--evaluated 0.75] [--side-bearing-gap 4.0] [--macro-step 2e-3]
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import yaml
from scipy.signal import butter, sosfiltfilt

from tankcar_track.core import TrackCore
from tankcar_track.scenario import resolve_scenario_path
from tankcar_vehicle.drive import drive
from tankcar_vehicle.on_track import TankCarOnTrack

APPROACH_M = 12.0
MACRO_STEP_S = 2e-3
WHEELS = ("w1l", "w1r", "w2l", "w2r", "w3l", "w3r", "w4l", "w4r")


def run(
    duration_s: float, window_m: float, substep_s: float, gap_mm: float, macro_step_s: float
) -> dict:
    document = yaml.safe_load(resolve_scenario_path("switch_300_1_11").read_text())
    section = dict(document["track"])
    section["route"] = [dict(section["route"][0], length=APPROACH_M)] + section["route"][1:]
    car = TankCarOnTrack.from_dict(
        {
            "vehicle": "tankcar_loaded",
            "substep_s": substep_s,
            "frame_window": window_m,
            "overrides": {"side_bearing": {"gap_mm": gap_mm}},
        }
    )
    rows = []

    def observe(k, c):
        wheel_rail = c.wheel_rail()
        contacts = c.vehicle.contact_forces()
        bearings = [i for i, g in enumerate(contacts["groups"]) if g.startswith("side_bearing/")]
        rows.append(
            (
                c.frame.values["s"].copy(),
                wheel_rail["vertical_force"],
                wheel_rail["lateral_force"],
                contacts["normal_force"][bearings].copy(),
            )
        )

    start = time.process_time()
    drive(car, TrackCore.from_dict(section), duration_s, macro_step_s, observe=observe)
    contacts = car.vehicle.contact_forces()
    labels = [
        label
        for label, group in zip(contacts["labels"], contacts["groups"], strict=True)
        if group.startswith("side_bearing/")
    ]
    return dict(
        s=np.array([r[0] for r in rows]),
        vertical=np.array([r[1] for r in rows]),
        lateral=np.array([r[2] for r in rows]),
        bearing=np.array([r[3] for r in rows]),
        bearing_labels=labels,
        static=np.asarray(car.static_wheel_load, float),
        dt=macro_step_s,
        cpu=time.process_time() - start,
    )


def low_pass(values: np.ndarray, dt: float) -> np.ndarray:
    sos = butter(4, 20.0, fs=1.0 / dt, output="sos")
    return sosfiltfilt(sos, values, axis=0)


def differences(reference: dict, other: dict, n: int) -> dict:
    """Differences over the first n samples (filtered over the whole record first)."""
    out = {}
    for name in ("vertical", "lateral"):
        a, b = reference[name], other[name]
        peak = np.abs(a[:n]).max()
        label = "Q" if name == "vertical" else "Y"
        out[f"{label} filtered, max over samples"] = (
            np.abs(low_pass(a, reference["dt"])[:n] - low_pass(b, other["dt"])[:n]).max() / peak
        )
        a, b = a[:n], b[:n]
        out[f"{label} raw, rms"] = np.sqrt(np.mean((a - b) ** 2)) / peak
        out[f"{label} raw per-wheel max/min"] = (
            max(np.abs(f(a, axis=0) - f(b, axis=0)).max() for f in (np.max, np.min)) / peak
        )
        out[f"{label} raw, max over samples"] = np.abs(a - b).max() / peak
    return out


def crossing_jump(result: dict) -> tuple[float, str, int]:
    s = result["s"]
    ratio = result["vertical"] / result["static"] - 1.0
    jump = np.abs(np.diff(ratio, axis=0))
    k = int(np.argmax(s[:, 4] >= APPROACH_M))
    window = jump[k - 2 : k + 2]
    row, wheel = np.unravel_index(window.argmax(), window.shape)
    return float(window.max()), WHEELS[wheel], k - 2 + int(row)


def closures(result: dict) -> list[tuple[str, int]]:
    closed = result["bearing"] > 0.0
    events = np.argwhere(closed[1:] & ~closed[:-1])
    return [(result["bearing_labels"][j], int(k) + 1) for k, j in events]


def table(rows: dict) -> None:
    keys = list(next(iter(rows.values())))
    print("| quantity (fraction of the peak) | " + " | ".join(rows) + " |")
    print("|---|" + "---|" * len(rows))
    for key in keys:
        print(f"| {key} | " + " | ".join(f"{rows[c][key] * 100:.2f} %" for c in rows) + " |")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--substeps", type=float, nargs="+", default=[1e-4, 5e-5, 2.5e-5, 1.25e-5])
    parser.add_argument("--windows", type=float, nargs="+", default=[9.13, 5.0, 2.5], help="[m]")
    parser.add_argument("--duration", type=float, default=0.9, help="simulated time [s]")
    parser.add_argument("--evaluated", type=float, default=0.75, help="compared interval [s]")
    parser.add_argument("--side-bearing-gap", type=float, default=4.0, help="[mm]")
    parser.add_argument("--macro-step", type=float, default=MACRO_STEP_S, help="[s]")
    args = parser.parse_args(argv)
    if args.evaluated > args.duration - 0.1:
        parser.error("--evaluated must end at least 0.1 s before --duration")
    n = round(args.evaluated / args.macro_step)
    results = {}
    for h in args.substeps:
        for w in args.windows:
            results[h, w] = run(args.duration, w, h, args.side_bearing_gap, args.macro_step)
    reference_window = args.windows[0]
    first = results[args.substeps[0], reference_window]
    print(
        f"{args.duration:g} s simulated per run (macro step {args.macro_step * 1e3:g} ms), compared"
        f" over {args.evaluated:g} s; side bearing"
        f" gap {args.side_bearing_gap:g} mm; peak Q {np.abs(first['vertical'][:n]).max() / 1e3:.1f}"
        f" kN, peak |Y| {np.abs(first['lateral'][:n]).max() / 1e3:.1f} kN; CPU per run "
        + ", ".join(f"{h:g} s: {results[h, reference_window]['cpu']:.1f} s" for h in args.substeps)
    )
    print(f"\nframes against the {reference_window:g} m window, same sub-step:")
    table(
        {
            f"{w:g} m, h {h:g} s": differences(results[h, reference_window], results[h, w], n)
            for h in args.substeps
            for w in args.windows[1:]
        }
    )
    print("\nsub-step h against h/2, same frame (the discretisation error at h):")
    table(
        {
            f"{w:g} m, h {h:g} s": differences(results[h2, w], results[h, w], n)
            for w in args.windows
            for h, h2 in zip(args.substeps, args.substeps[1:], strict=False)
        }
    )
    print("\nbiggest raw wheel-load jump within one macro step while the car body point crosses")
    print("the step (fraction of the static load, wheel, sample); side bearing closures (sample):")
    for (h, w), result in results.items():
        size, wheel, k = crossing_jump(result)
        print(f"  {w:g} m, h {h:g} s: {size:.4f} {wheel} at {k}; closures {closures(result)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
