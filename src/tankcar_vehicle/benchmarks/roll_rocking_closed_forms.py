"""Closed forms of the loaded car body's rocking with the bolsters locked (issue 15).

    (from the repository root, after ``. scripts/env.sh``)
    python src/tankcar_vehicle/benchmarks/roll_rocking_closed_forms.py

From the model's rest state (``equilibrium.rest_state`` of ``build_tank_car``, rigid cargo
at fill 0.6) for the demo's water cargo (46 290 kg) and SPEC 2.1's 58 550 kg, prints
(docs/vehicle_validation.md, sections 6.4-6.5):

- rocking on the two centre plates, bolsters locked by the wedges, plates held laterally:
  f = sqrt((Kc r^2 - m g h) / (Ix + m h^2)) / 2 pi (two plates of roll stiffness
  Kc r^2 / 2 each, the car body's gravity term over the plate, inertia about the plate);
- rocking about the car body's own c.g. (plates free laterally): sqrt((Kc r^2 - m g h) /
  Ix) / 2 pi;
- the same with a 16 in plate and with the frozen cargo's own inertia removed;
- the piecewise-linear rocking once the side bearings close (2 bearings x Kc_sb y_sb^2
  beyond the closure angle gap / y_sb), solved numerically: the frequency against the
  amplitude a rocking on the plates alone would have with the same energy.
"""

from __future__ import annotations

import math

from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from tankcar_vehicle.equilibrium import rest_state
from tankcar_vehicle.model import build_tank_car, cargo_rigid_part
from tankcar_vehicle.on_track import vehicle_parameters

GRAVITY = 9.81


def rocking(params) -> dict:
    system, _ = build_tank_car(params)
    q = rest_state(system)
    names = system.bodies.names
    car, bolster = names.index("car_body"), names.index("bogie1.bolster")
    mass = float(system.bodies.mass[car])
    inertia = float(system.bodies.inertia[car][0, 0])
    cg = float(system.bodies.reference_position[car, 2] + q[6 * car + 2])
    plate = params.quantity("centre_plate.height_m", positive=True) + q[6 * bolster + 2]
    kc = params.quantity("contact_pairs.centre_plate.stiffness_MN_per_m", positive=True)
    radius = 0.5 * params.quantity("centre_plate.diameter_m", positive=True)
    h = cg - plate
    net = kc * radius**2 - mass * GRAVITY * h  # two plates, Kc r^2 / 2 each
    return dict(
        mass=mass,
        inertia=inertia,
        cargo_inertia=float(cargo_rigid_part(params).inertia[0, 0]),
        h=h,
        net=net,
        gravity=mass * GRAVITY * h,
        on_plates=math.sqrt(net / (inertia + mass * h * h)) / (2 * math.pi),
        about_cg=math.sqrt(net / inertia) / (2 * math.pi),
        sb_stiffness=2.0
        * params.quantity("contact_pairs.side_bearing.stiffness_MN_per_m", positive=True)
        * params.quantity("side_bearing.lateral_m", positive=True) ** 2,
        sb_lateral=params.quantity("side_bearing.lateral_m", positive=True),
        closure=params.quantity("side_bearing.gap_mm", nonnegative=True)
        / params.quantity("side_bearing.lateral_m", positive=True),
    )


def bilinear_frequency(amplitude, inertia, k_plates, k_bearings, closure) -> float:
    """Free rocking from rest at ``amplitude`` (rad): 1 / (4 x time to the first zero)."""

    def rhs(t, x):
        phi, rate = x
        moment = k_plates * phi
        if abs(phi) > closure:
            moment += k_bearings * (abs(phi) - closure) * math.copysign(1.0, phi)
        return [rate, -moment / inertia]

    def zero(t, x):
        return x[0]

    zero.terminal, zero.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 5.0), [amplitude, 0.0], events=zero, max_step=1e-4, rtol=1e-9)
    return 1.0 / (4.0 * sol.t_events[0][0])


def main() -> int:
    for cargo in (46290.0, 58550.0):
        overrides = {"cargo": {"fill_ratio": 0.6, "mass_kg": cargo}}
        base = vehicle_parameters("tankcar_loaded", "", overrides)
        r = rocking(base)
        plate16 = rocking(
            vehicle_parameters(
                "tankcar_loaded", "", {**overrides, "centre_plate": {"diameter_m": 0.4064}}
            )
        )
        point_inertia = r["inertia"] - r["cargo_inertia"]
        point = math.sqrt(r["net"] / (point_inertia + r["mass"] * r["h"] ** 2)) / (2 * math.pi)
        print(
            f"cargo {cargo:.0f} kg: car body {r['mass']:.0f} kg, Ix {r['inertia']:.0f} kg m^2 "
            f"(cargo's own {r['cargo_inertia']:.0f}), h = {r['h']:.3f} m above the plate, "
            f"m g h = {1e-6 * r['gravity']:.3f} MN m/rad"
        )
        print(
            f"  rocking on the plates {r['on_plates']:.3f} Hz, about the c.g. "
            f"{r['about_cg']:.3f} Hz (ratio {r['about_cg'] / r['on_plates']:.2f}); 16 in plate "
            f"{plate16['on_plates']:.3f} Hz; point-mass cargo {point:.3f} Hz"
        )
        inertia = r["inertia"] + r["mass"] * r["h"] ** 2
        k1, k2, gap = r["net"], r["sb_stiffness"], r["closure"]
        print(
            f"  side bearings: closure {1e3 * gap:.2f} mrad, {1e-6 * k2:.0f} MN m/rad beyond "
            f"it ({k2 / k1:.0f} x the plates' net {1e-6 * k1:.2f})"
        )
        for target in (1.0, 1.1, 1.25, 1.6):
            top = brentq(
                lambda a, f=target, i=inertia, k1=k1, k2=k2, g=gap: (
                    bilinear_frequency(a, i, k1, k2, g) - f
                ),
                gap * (1 + 1e-4),
                gap * 1.5,
            )
            energy_amplitude = math.sqrt(top**2 + k2 / k1 * (top - gap) ** 2)
            print(
                f"    {target:.2f} Hz: the energy of a {1e3 * energy_amplitude:.2f} mrad rocking "
                f"({energy_amplitude / gap:.3f} x closure; deepest {1e3 * (top - gap):.3f} "
                f"mrad = {1e3 * r['sb_lateral'] * (top - gap):.2f} mm into the bearings)"
            )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
