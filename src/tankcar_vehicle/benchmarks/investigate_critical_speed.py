"""Why the empty wagon's critical speed is below the study's: targeted survival runs.

    (from the repository root) PYTHONPATH=src/tankcar_vehicle:src/tankcar_cosim:src/tankcar_track \
        .venv/bin/python src/tankcar_vehicle/benchmarks/investigate_critical_speed.py \
        snapshots --dir DIR
    ... investigate_critical_speed.py survive --dir DIR --speed 13 [--vary adapter_mu=0.5 ...]

Method (docs/vehicle_validation.md). The empty wagon of the hunting study (SPEC 2.6, 7: 1/40,
mu 0.25, 8.65 m, FASTSIM 10 x 20) is kicked by a 5 mm / 9 m half-sine at 26 m/s, held there
until it hunts on the flanges, then decelerated at 0.5 m/s^2; ``snapshots`` pickles the whole
state (car, track) at every whole speed on the way down. ``survive`` starts from a snapshot
(``--start``; default the lowest one at or above the asked speed), switches the car to the
asked constant speed (the frame's speed jumps, every wheelset's spin is shifted by dV / r0 so
that the relative motion is unchanged), optionally changes ONE model parameter in memory
(never the shipped files), and runs ``--duration`` seconds. The cycle survives if the
leading wheelset's amplitude (max |y| over the last second) stays above 2 mm without falling
by more than 5 % over the last 2 s, and dies if it falls below 0.5 mm (else: "decaying"); the
critical (saddle-node) speed of a variant lies between the highest speed
where its cycle dies and the lowest where it survives.

Caution: at 0.5 m/s^2 the car leaves the flange-bounded cycle below about 17 m/s (the
amplitude lags behind), so snapshots below 17 m/s are NOT on the cycle; start lower speeds from
the 17 m/s snapshot (``--start 17``), as docs/vehicle_validation.md does.

Variations (``--vary NAME=VALUE``, repeatable):
- ``adapter_mu``, ``wedge_column_mu``, ``wedge_slope_mu``, ``centre_plate_mu``,
  ``side_bearing_mu``: scale both friction coefficients (static, kinetic) of that contact
  group by VALUE;
- ``adapter_clearance_mm``, ``adapter_clearance_x_mm``, ``adapter_clearance_y_mm``: move the
  adapter stops to that clearance (both directions, or the longitudinal / lateral ones only);
- ``side_bearing_gap_mm``: move the side-bearing planes to that gap;
- ``wheelrail_mu``: tread and flange friction; ``fastsim``: FASTSIM on the grid CELLSxSTRIPS
  (e.g. 10x10); ``fastrip``: FaStrip on the grid CELLSxSTRIPS (e.g. 10x6);
- ``adapter_crown_stiffness``: scale the normal and stick stiffness and damping of the
  four crown-pad points of every adapter by VALUE (0.25: Table 2.3's adapter Kc, Cc shared
  by the four points instead of on each); ``adapter_crown_normal`` /
  ``adapter_crown_stick``: the normal (Kc, Cc) or the stick (kt, ct) element only;
- ``substep_s``: the integrator's sub-step.
"""

from __future__ import annotations

import argparse
import math
import pickle
import platform
import time
from pathlib import Path

import numpy as np

from tankcar_track.core import TrackCore
from tankcar_vehicle.on_track import TankCarOnTrack
from tankcar_vehicle.wheelrail import WheelRailContact

MACRO_STEP_NS = 2_000_000
EMPTY_WAGON = {
    "vehicle": "tankcar_empty",
    "overrides": {"geometry": {"bogie_centre_distance_m": 8.65}},  # hunting study, SPEC 2.1
    "rail_inclination": "1/40",
    "friction": 0.25,
    "wheelrail": {"creep_law": "fastsim", "fastsim_strips": 20},  # FASTSIM 10 x 20 (SPEC 2.6)
}
#: contact-group prefixes of the ContactSet (model.py, elements/*.py)
GROUPS = {
    "adapter_mu": "adapter/",
    "wedge_column_mu": "wedge_side_frame/",
    "wedge_slope_mu": "wedge_bolster/",
    "centre_plate_mu": "centre_plate/",
    "side_bearing_mu": "side_bearing/",
}


#: which arrays of the adapter crown points each ``adapter_crown_*`` variation scales
ADAPTER_CROWN = {
    "adapter_crown_stiffness": ("stiffness", "damping", "stick_stiffness", "stick_damping"),
    "adapter_crown_normal": ("stiffness", "damping"),
    "adapter_crown_stick": ("stick_stiffness", "stick_damping"),
}


class ConstantFrom:
    """Speed programme continuing a run at a constant speed from time t1 and distance s1
    (duck-types tankcar_track.speed_programme.SpeedProgramme for TrackCore)."""

    end_time = None
    end_distance = None

    def __init__(self, t1: float, s1: float, speed: float):
        self.t1, self.s1, self.speed = t1, s1, speed

    def state(self, t: float):
        from tankcar_track.speed_programme import SpeedState

        return SpeedState(self.s1 + self.speed * (t - self.t1), self.speed, 0.0)


def leading_lateral(car) -> float:
    return float(car.wheel_rail()["wheelset_lateral_displacement"][0])


def run_steps(car, track, k0: int, steps: int, record=None) -> int:
    for k in range(k0, k0 + steps):
        inputs = track.do_step(k, k * MACRO_STEP_NS, MACRO_STEP_NS, None)
        car.do_step(MACRO_STEP_NS * 1e-9, inputs, None)
        if record is not None:
            record.append((car.frame.speed, leading_lateral(car)))
    return k0 + steps


def snapshots(directory: Path, top: float, bottom: float, hold: float, rate: float) -> None:
    directory.mkdir(parents=True, exist_ok=True)
    track_config = {
        "gauge": 1.435,
        "car": {"bogie_centre_distance": 8.65, "wheel_base": 1.85},
        "route": [{"type": "tangent", "length": 6000.0}],
        "irregularities": [
            {"type": "single", "direction": "lateral", "rails": "both", "shape": "half_sine",
             "amplitude_mm": 5.0, "wavelength": 9.0, "position": 15.0}
        ],
        "speed": {"type": "deceleration", "initial_speed": top, "final_speed": bottom,
                  "deceleration": rate, "hold_time": hold},
    }  # fmt: skip
    car = TankCarOnTrack.from_dict(EMPTY_WAGON)
    car.initialize()
    track = TrackCore.from_dict(track_config)
    track.initialize(0)
    k, rows = 0, []
    targets = list(np.arange(math.floor(top) - 1, bottom - 1e-9, -1.0))
    wall = time.perf_counter()
    end = hold + (top - bottom) / rate + 0.5  # the programme reaches the bottom at end - 0.5
    while k * MACRO_STEP_NS * 1e-9 < end and targets:
        k = run_steps(car, track, k, 50, rows)
        speed = car.frame.speed
        if speed <= targets[0] + 1e-9:
            amplitude = np.abs(np.array(rows[-250:])[:, 1]).max()
            path = directory / f"empty_{targets[0]:.0f}.pkl"
            path.write_bytes(pickle.dumps({"car": car, "track": track, "k": k, "speed": speed}))
            print(
                f"t {k * 2e-3:6.2f} s, speed {speed:5.2f} m/s: amplitude {1e3 * amplitude:.2f} mm "
                f"-> {path.name} (wall {time.perf_counter() - wall:.0f} s)",
                flush=True,
            )
            targets.pop(0)


def apply_variation(car, name: str, value: str) -> None:
    contacts = car.system.contacts
    labels = np.array(contacts.labels)
    groups = contacts.group_of.astype(str)
    if name in GROUPS:
        mask = np.char.startswith(groups, GROUPS[name])
        contacts.mu_static[mask] *= float(value)
        contacts.mu_kinetic[mask] *= float(value)
    elif name.startswith("adapter_clearance"):
        axes = {"adapter_clearance_mm": "xy", "adapter_clearance_x_mm": "x"}.get(name, "y")
        clearance = car.vehicle.params.quantity("adapter.clearance_longitudinal_mm")
        lateral = car.vehicle.params.quantity("adapter.clearance_lateral_mm")
        for axis in axes:
            old = clearance if axis == "x" else lateral
            mask = np.array([f"/stop{axis}" in label for label in labels])
            # the jaw point sits the clearance outside the face along the plane normal
            contacts.point_local[mask] -= (old - float(value) * 1e-3) * contacts.normal_local[mask]
    elif name == "side_bearing_gap_mm":
        mask = np.char.startswith(groups, "side_bearing/")
        old = car.vehicle.params.quantity("side_bearing.gap_mm")
        contacts.plane_local[mask, 2] += old - float(value) * 1e-3
    elif name in ("wheelrail_mu", "fastsim", "fastrip"):
        params = dict(car.contact.params.__dict__)
        if name == "wheelrail_mu":
            params["friction_tread"] = params["friction_flange"] = float(value)
        else:
            cells, strips = (int(n) for n in value.lower().split("x"))
            params["creep_law"] = name
            params[f"{name}_cells"], params[f"{name}_strips"] = cells, strips
        contact = WheelRailContact(params)
        car.contact = car.coupling.contact = contact
    elif name in ADAPTER_CROWN:
        # the four crown-pad points of every adapter (0.25 on both elements: Table 2.3's Kc,
        # Cc shared by the four points, the "pair" basis)
        mask = np.char.startswith(groups, "adapter/") & (np.char.find(labels, "/crown") >= 0)
        for array in ADAPTER_CROWN[name]:
            getattr(contacts, array)[mask] *= float(value)
    elif name == "substep_s":
        car.vehicle.integrator.substep = float(value)
    else:
        raise SystemExit(f"unknown variation {name!r}")


def survive(
    directory: Path, speed: float, duration: float, variations: list[str], start=None
) -> dict:
    available = sorted(float(p.stem.split("_")[1]) for p in directory.glob("empty_*.pkl"))
    above = [v for v in available if v >= speed - 1e-9]
    if start is not None:
        above = [v for v in available if abs(v - start) < 1e-9]
    if not above:
        raise SystemExit(f"no snapshot at or above {speed} m/s (or at --start) in {directory}")
    source = min(above)
    state = pickle.loads((directory / f"empty_{source:.0f}.pkl").read_bytes())
    car, track, k = state["car"], state["track"], state["k"]
    t1 = k * MACRO_STEP_NS * 1e-9
    s1 = track.body_distance(k * MACRO_STEP_NS) - track.config.start_distance
    old_speed = track.programme.state(t1).speed
    track.programme = ConstantFrom(t1, s1, speed)
    ws = car.wheelset_index
    car.vehicle.integrator.u.reshape(-1, 6)[ws, 4] += (speed - old_speed) / car.rolling_radius
    for item in variations:
        name, _, value = item.partition("=")
        apply_variation(car, name, value)
    rows: list = []
    wall = time.perf_counter()
    run_steps(car, track, k, round(duration / 2e-3), rows)
    wall = time.perf_counter() - wall
    lateral = np.array(rows)[:, 1]
    per_second = [np.abs(lateral[i : i + 500]).max() for i in range(0, lateral.size, 500)]
    late, trend = per_second[-1], per_second[-1] / max(per_second[-3], 1e-12)
    if late < 0.5e-3:
        verdict = "dies"
    elif late > 2e-3 and trend > 0.95:
        verdict = "survives"
    else:
        verdict = f"decaying ({100 * (1 - trend):.0f} % over the last 2 s)"
    line = " ".join(f"{1e3 * a:.2f}" for a in per_second)
    print(
        f"speed {speed:5.2f} m/s (snapshot {source:.0f}) vary {variations or ['none']}: "
        f"max |y1| per second [mm] {line} -> {verdict}  (wall {wall:.0f} s)",
        flush=True,
    )
    return {"speed": speed, "amplitudes": per_second, "verdict": verdict}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    snap = sub.add_parser("snapshots")
    snap.add_argument("--dir", type=Path, required=True)
    snap.add_argument("--top", type=float, default=26.0)
    snap.add_argument("--bottom", type=float, default=10.0)
    snap.add_argument("--hold", type=float, default=5.0)
    snap.add_argument("--rate", type=float, default=0.5)
    surv = sub.add_parser("survive")
    surv.add_argument("--dir", type=Path, required=True)
    surv.add_argument("--speed", type=float, nargs="+", required=True)
    surv.add_argument("--duration", type=float, default=8.0)
    surv.add_argument("--vary", action="append", default=[])
    surv.add_argument(
        "--start",
        type=float,
        help="snapshot speed to start from (default: the lowest snapshot at or above the speed)",
    )
    args = parser.parse_args(argv)
    print(f"machine: {platform.machine()}, Python {platform.python_version()}", flush=True)
    if args.command == "snapshots":
        snapshots(args.dir, args.top, args.bottom, args.hold, args.rate)
    else:
        for speed in args.speed:
            survive(args.dir, speed, args.duration, args.vary, args.start)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
