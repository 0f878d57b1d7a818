"""What sets the loaded car's roll ringing after the 300-1/11 crossover: variant runs.

    (from the repository root, after ``. scripts/env.sh``)
    python src/tankcar_vehicle/benchmarks/investigate_roll_ringing.py \
        [--variants base no_side_bearings ...] [--fill 0.6] [--cargo-mass-kg 46290] \
        [--speed 17] [--scenario switch_300_1_11.yaml] [--at DISTANCE] [--save DIR]

Each variant runs the loaded car (rigid cargo at ``--fill``: the vehicle file's frozen
cargo with ``--cargo-mass-kg``; the default is the water cargo that ``tankcar run ...
--set cargo.model=rigid --set cargo.fill_ratio=0.6`` declares through the cargo node,
density 1000 kg/m^3, 46 290 kg; SPEC 2.1's constant 58 550 kg is ``--cargo-mass-kg
58550``) through ``--scenario`` (default ``switch_300_1_11.yaml``) at ``--speed`` (default:
the scenario's speed programme) for ``--duration`` s, in process (``drive``, no ROS), and
prints the car body roll ringing over ``--window`` s after the last wheelset has passed
the last curvature step, or the car body point has passed ``--at`` (the measure of
``measure_roll_ringing.py``: successive extrema / crossings / spectral peak, peak to peak),
plus what the suspension does in that window:

- the largest relative roll car body - bolster of either bogie and the side bearings'
  closure angle (gap at rest / lateral position);
- the share of the window with a side bearing in contact and its largest load;
- the fewest seat points of a centre plate in contact (8 = seated all round; fewer: the
  plate lifts on one side);
- the share of the wedge, centre-plate seat and adapter crown contacts slipping;
- the periods between successive maxima and minima of the roll with their amplitudes
  (half the peak-to-peak of each cycle), to see whether the frequency follows the
  amplitude.

``--save DIR`` writes each run's record (time, distance, every body's 6 coordinates in its
local track frame, every contact's normal force and slip flag) to DIR/VARIANT.npz.

Variants (one change each, in memory; the shipped files are not touched):
- ``base``: the shipped files;
- ``no_side_bearings``: side-bearing gap 50 mm (they never touch);
- ``stick_x0.5`` / ``stick_x2``: centre plate torsional stick stiffness x0.5 / x2;
- ``rim_x0.1``: the four rim points of each plate at 0.1 Kc (softer lateral location);
- ``no_wedge_friction``: wedge friction off (bolster free on its springs);
- ``no_plate_friction``: centre-plate friction off;
- ``point``: ``centre_plate.stiffness_basis: point`` (Kc per seat point);
- ``plate_16in``: centre plate diameter 16 in (0.406 m) instead of SPEC 2.4's 14 in;
- ``point_mass_cargo``: the frozen cargo's own inertia set to zero (a point mass at the
  segment centroid);
- ``adapter_pair``: the adapter's Table 2.3 Kc, Cc shared by its four crown-pad points
  (Kc/4, Cc/4 each, stick stiffness with them) instead of Kc, Cc on each;
- ``adapter_pair_stick_x2``: ``adapter.stiffness_basis: pair`` with the crown points'
  stick at 670 MN/m per adapter (twice the default's 4 x 0.837 x 100 MN/m);
- ``plate_laterally_free``: the car body free to shift laterally on its plates (not a
  reading of SPEC: a mechanism probe): the plates' rim points 10 mm inside the bowl wall
  and the centre-plate friction off.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from tankcar_track.core import TrackCore
from tankcar_track.scenario import load_scenario, resolve_scenario_path
from tankcar_vehicle.drive import drive
from tankcar_vehicle.on_track import TankCarOnTrack

sys.path.insert(0, str(Path(__file__).resolve().parent))
from measure_roll_ringing import ringing  # noqa: E402

SCENARIO = "switch_300_1_11.yaml"
MACRO_STEP_S = 2e-3
VARIANTS = (
    "base",
    "no_side_bearings",
    "stick_x0.5",
    "stick_x2",
    "rim_x0.1",
    "no_wedge_friction",
    "no_plate_friction",
    "point",
    "plate_16in",
    "point_mass_cargo",
    "adapter_pair",
    "plate_laterally_free",
    "adapter_pair_stick_x2",
)


def build(variant: str, fill: float, cargo_mass: float) -> TankCarOnTrack:
    if variant not in VARIANTS:
        raise SystemExit(f"unknown variant {variant!r}; known: {', '.join(VARIANTS)}")
    overrides: dict = {"cargo": {"fill_ratio": fill, "mass_kg": cargo_mass}}
    if variant == "no_side_bearings":
        overrides["side_bearing"] = {"gap_mm": 50.0}
    elif variant.startswith("stick_x"):
        from tankcar_vehicle.params import VehicleParameters

        key = "stick_torsional_stiffness_kNm_per_rad"
        reference = VehicleParameters.from_config("tankcar_loaded").raw(f"centre_plate.{key}")
        overrides["centre_plate"] = {key: float(variant[7:]) * reference}
    elif variant == "point":
        overrides["centre_plate"] = {"stiffness_basis": "point"}
    elif variant == "plate_16in":
        overrides["centre_plate"] = {"diameter_m": 16 * 0.0254}
    elif variant == "adapter_pair_stick_x2":
        overrides["adapter"] = {"stiffness_basis": "pair", "stick_stiffness_MN_per_m": 670.0}
    car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded", "overrides": overrides})
    contacts = car.system.contacts
    labels = np.array(contacts.labels).astype(str)
    groups = np.asarray(contacts.group_of).astype(str)
    if variant == "rim_x0.1":
        rim = np.char.find(labels, "/rim") >= 0
        contacts.stiffness[rim] *= 0.1
        contacts.damping[rim] *= 0.1
    elif variant == "no_wedge_friction":
        contacts.set_friction(False, ["wedge"])
    elif variant == "no_plate_friction":
        contacts.set_friction(False, ["centre_plate"])
    elif variant == "adapter_pair":
        crown = np.char.startswith(groups, "adapter") & (np.char.find(labels, "/crown") >= 0)
        if crown.sum() != 32:
            raise SystemExit(f"expected 32 adapter crown points, found {crown.sum()}")
        for name in ("stiffness", "damping", "stick_stiffness", "stick_damping"):
            array = getattr(contacts, name, None)
            if array is not None:
                array[crown] *= 0.25
    elif variant == "plate_laterally_free":
        rim = np.char.startswith(groups, "centre_plate") & (np.char.find(labels, "/rim") >= 0)
        # rim points 10 mm inside the bowl wall (along the wall's inward normal)
        contacts.point_local[rim] += 0.010 * contacts.normal_local[rim]
        contacts.set_friction(False, ["centre_plate"])
    elif variant == "point_mass_cargo":
        from tankcar_vehicle.model import cargo_rigid_part

        params = car.vehicle.params
        part = cargo_rigid_part(params)
        axis = params.quantity("cargo.tank_axis_height_m", positive=True)
        car.set_cargo_rigid_part(part.mass, part.centre - [0.0, 0.0, axis], np.zeros((3, 3)))
    return car


def _scenario(scenario: str, speed: float | None):
    path = resolve_scenario_path(scenario)
    if speed is None:
        return path, TrackCore.from_scenario_file(path)
    data = yaml.safe_load(Path(path).read_text())
    data["track"]["speed"] = {"type": "constant", "speed": float(speed)}
    return path, TrackCore.from_scenario(data, source=str(path), base_dir=Path(path).parent)


def _last_step(track) -> float:
    route = track.route
    joints = zip(route.segments[:-1], route.segments[1:], strict=True)
    steps = [
        s
        for s, (a, b) in zip(route.breakpoints(), joints, strict=True)
        if not math.isclose(a.curvature_end, b.curvature_start, abs_tol=1e-12)
    ]
    if not steps:
        raise SystemExit("the route has no curvature step (use --at)")
    return steps[-1]


def cycles(t, x, half_width_s=0.15):
    """(time, period, amplitude) of each cycle between successive maxima (and minima).

    Amplitude: half the difference between the extremum ending the cycle and the opposite
    extremum inside it (the ringing's amplitude about its own trend)."""
    dt = float(np.median(np.diff(t)))
    w = max(1, int(round(half_width_s / dt)))
    result = []
    for sign in (1.0, -1.0):
        y = sign * x
        idx = [k for k in range(w, y.size - w) if y[k] == np.max(y[k - w : k + w + 1])]
        for a, b in zip(idx[:-1], idx[1:], strict=False):
            amplitude = 0.5 * (y[b] - y[a:b].min())
            result.append((t[b], t[b] - t[a], amplitude))
    return sorted(result)


def run(
    variant: str,
    fill: float,
    cargo_mass: float,
    duration: float = 10.5,
    scenario: str = SCENARIO,
    speed: float | None = None,
    at: float | None = None,
    window_s: float = 3.0,
    save: Path | None = None,
) -> dict:
    car = build(variant, fill, cargo_mass)
    path, track = _scenario(scenario, speed)
    system = car.system
    labels = np.array(system.contacts.labels).astype(str)
    groups = np.asarray(system.contacts.group_of).astype(str)
    side_bearing = np.char.startswith(groups, "side_bearing")
    wedge = np.char.startswith(groups, "wedge")
    seat = np.char.startswith(groups, "centre_plate") & (np.char.find(labels, "/seat") >= 0)
    crown = np.char.startswith(groups, "adapter") & (np.char.find(labels, "/crown") >= 0)
    seats = [seat & np.char.startswith(groups, f"centre_plate/bogie{b}") for b in (1, 2)]
    bolsters = [system.bodies.index(f"bogie{b}.bolster") for b in (1, 2)]
    times, distances, rolls, positions, normals, slips = [], [], [], [], [], []

    def observe(k, c):
        state = c.vehicle_state()
        integ = c.vehicle.integrator
        _, contact, _, _ = system.evaluate(integ.t, integ.q, integ.u, 0.0)
        times.append(integ.t)
        distances.append(state["distance"])
        rolls.append(state["car_body_roll"])
        positions.append(state["position"].reshape(-1, 6).copy())
        normals.append(np.asarray(contact["normal_force"], dtype=np.float32).copy())
        slips.append(system.contacts.slipping.copy())

    drive(car, track, duration, macro_step_s=MACRO_STEP_S, observe=observe)
    t, distance, roll = np.array(times), np.array(distances), np.array(rolls)
    position, normal, slipping = np.array(positions), np.array(normals), np.array(slips)
    if save is not None:
        save.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(
            save / f"{variant}.npz",
            t=t,
            distance=distance,
            roll=roll,
            position=position,
            normal_force=normal,
            slipping=slipping,
            labels=labels,
            groups=groups,
            bodies=np.array(system.bodies.names),
        )
    geometry = load_scenario(path).track.car
    if at is None:
        reference = _last_step(load_scenario(path).track) + 0.5 * (
            geometry.bogie_centre_distance + geometry.wheel_base
        )
    else:
        reference = at
    passed = np.flatnonzero(distance >= reference)
    if passed.size == 0:
        raise SystemExit(f"the run ends before {reference:.2f} m")
    start = t[passed[0]]
    peak, extrema, crossings, ptp = ringing(t, roll, start, window_s, 0.4)
    window = (t >= start) & (t <= start + window_s)
    relative = np.stack([position[:, 0, 3] - position[:, b, 3] for b in bolsters], axis=1)
    sb_contact = (normal[:, side_bearing] > 0).any(axis=1)
    seated = np.stack([(normal[:, s] > 0).sum(axis=1) for s in seats], axis=1)

    def share(mask):
        active = mask[None, :] & (normal > 0)
        counts = active.sum(axis=1)
        slipped = (slipping & active).sum(axis=1)
        ok = window & (counts > 0)
        return float(slipped[ok].sum() / max(1, counts[ok].sum()))

    xw = roll[window] - np.polyval(np.polyfit(t[window], roll[window], 1), t[window])
    params = car.vehicle.params if hasattr(car.vehicle, "params") else None
    gap = lateral = None
    if params is not None:
        gap = 1e-3 * float(params.raw("side_bearing.gap_mm"))
        lateral = float(params.raw("side_bearing.lateral_m"))
    return dict(
        variant=variant,
        start_s=float(start),
        extrema_hz=extrema,
        crossings_hz=crossings,
        spectrum_hz=peak,
        roll_ptp_deg=math.degrees(ptp),
        relative_roll_max_mrad=1e3 * float(np.abs(relative[window]).max()),
        closure_mrad=None if gap is None else 1e3 * gap / lateral,
        side_bearing_contact_share=float(sb_contact[window].mean()),
        side_bearing_max_kN=1e-3 * float(normal[window][:, side_bearing].max()),
        fewest_seat_points=int(seated[window].min()),
        wedge_slipping=share(wedge),
        plate_slipping=share(seat),
        adapter_slipping=share(crown),
        cycles=cycles(t[window], xw),
    )


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--variants", nargs="+", default=["base"], choices=VARIANTS)
    parser.add_argument("--fill", type=float, default=0.6)
    parser.add_argument("--cargo-mass-kg", type=float, default=46290.0)
    parser.add_argument("--scenario", default=SCENARIO)
    parser.add_argument("--speed", type=float, help="m/s, constant (default: the scenario's)")
    parser.add_argument(
        "--at", type=float, help="route distance (m) of the car body point opening the window"
    )
    parser.add_argument("--duration", type=float, default=10.5, help="simulated s")
    parser.add_argument("--window", type=float, default=3.0, help="s")
    parser.add_argument("--save", type=Path, help="directory for each run's record (npz)")
    args = parser.parse_args(argv)
    print(
        f"{platform.node()} {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}; "
        f"{args.scenario}, speed {args.speed or 'of the scenario'}, rigid cargo "
        f"{args.cargo_mass_kg:.0f} kg, fill {args.fill}",
        flush=True,
    )
    for variant in args.variants:
        start = time.perf_counter()
        r = run(
            variant,
            args.fill,
            args.cargo_mass_kg,
            args.duration,
            args.scenario,
            args.speed,
            args.at,
            args.window,
            args.save,
        )

        def hz(value):
            return "-" if value is None else f"{value:.2f}"

        print(
            f"{variant}: ringing {hz(r['extrema_hz'])} Hz extrema (crossings "
            f"{hz(r['crossings_hz'])}, spectrum {hz(r['spectrum_hz'])}), "
            f"{r['roll_ptp_deg']:.3f} deg p-p from t = {r['start_s']:.2f} s; "
            f"|car body - bolster roll| max {r['relative_roll_max_mrad']:.2f} mrad "
            f"(side bearings close at {r['closure_mrad']:.2f}); side bearing in contact "
            f"{100 * r['side_bearing_contact_share']:.0f} % of the window, max "
            f"{r['side_bearing_max_kN']:.1f} kN; fewest seat points in contact "
            f"{r['fewest_seat_points']}; slipping: wedges {r['wedge_slipping']:.2f}, "
            f"plate {r['plate_slipping']:.2f}, adapters {r['adapter_slipping']:.2f}; "
            f"{time.perf_counter() - start:.0f} s wall",
            flush=True,
        )
        print(
            "  cycles (end time s, period s, amplitude mrad): "
            + " ".join(f"({c[0]:.2f}, {c[1]:.3f}, {1e3 * c[2]:.2f})" for c in r["cycles"]),
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
