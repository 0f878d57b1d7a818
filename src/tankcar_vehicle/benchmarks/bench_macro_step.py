"""Where a macro step of the car on the track goes, piece by piece (process CPU time).

    . scripts/env.sh && python src/tankcar_vehicle/benchmarks/bench_macro_step.py

The loaded car alone on the 300-1/11 crossover (tankcar_track scenario switch_300_1_11,
17 m/s), 2 ms macro steps, the default integrator; after 0.1 s of running it times, best
of 7 repeats: TrackFrame.start_step with its compiled frame step and with the Python
sequence it replaces (``compiled_start_step = False``, in the same run: the ratio), the
three outputs, the fused call with no sub-step (the Python around the compiled loop, the
argument dispatch and the final evaluation), and one whole macro step of the compiled
sub-step loop (state reset before every repeat). docs/vehicle.md, "Performance".
"""

from __future__ import annotations

import argparse
import time
import timeit

from tankcar_track.core import TrackCore
from tankcar_vehicle import track_kernel
from tankcar_vehicle.drive import drive
from tankcar_vehicle.on_track import TankCarOnTrack

MACRO_STEP_NS = 2_000_000


def _cpu_us(function, number: int) -> float:
    runs = timeit.repeat(function, number=number, repeat=7, timer=time.process_time)
    return min(runs) / number * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--integrator", default="symplectic_euler")
    args = parser.parse_args()
    car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded", "integrator": args.integrator})
    track = TrackCore.from_scenario_file("switch_300_1_11")
    car.initialize()

    def outputs(k=0, c=car):
        return c.tank_motion(), c.wheel_rail(), c.vehicle_state()

    drive(car, track, 0.1, MACRO_STEP_NS * 1e-9, observe=outputs)
    integ, system, frame = car.vehicle.integrator, car.system, car.frame
    k = round(integ.t * 1e9 / MACRO_STEP_NS)
    record = track.do_step(k, k * MACRO_STEP_NS, MACRO_STEP_NS, None)
    figures = {}
    for compiled in (True, False):
        frame.compiled_start_step = compiled
        figures[compiled] = _cpu_us(lambda: frame.start_step(integ.t, record), 500)
    frame.compiled_start_step = True
    car.do_step(MACRO_STEP_NS * 1e-9, record)  # the state the outputs and the loop see
    output_us = _cpu_us(outputs, 500)
    captured = {}
    loop = track_kernel.integrate_on_track

    def capture(*arguments):
        captured["arguments"] = arguments
        return loop(*arguments)

    track_kernel.integrate_on_track = capture
    try:
        car._fused_substeps(0, 1e-4, integ.q, integ.u, integ.t, integ.t)
    finally:
        track_kernel.integrate_on_track = loop
    glue_us = _cpu_us(lambda: car._fused_substeps(0, 1e-4, integ.q, integ.u, integ.t, integ.t), 300)
    count = round(MACRO_STEP_NS * 1e-9 / car.vehicle.substep)
    arguments = (count, MACRO_STEP_NS * 1e-9 / count) + captured["arguments"][2:]
    q0, u0 = integ.q.copy(), integ.u.copy()
    contacts = system.contacts
    stretch0, slipping0 = contacts.stretch.copy(), contacts.slipping.copy()

    def macro_step():
        integ.q[:], integ.u[:] = q0, u0
        contacts.stretch[:], contacts.slipping[:] = stretch0, slipping0
        loop(*arguments)

    loop_us = _cpu_us(macro_step, 30)
    print(f"integrator {car.vehicle.integrator_name}, macro step 2 ms, {count} sub-steps")
    print(f"TrackFrame.start_step, compiled frame step:        {figures[True]:8.1f} us")
    print(
        f"TrackFrame.start_step, Python sequence:            {figures[False]:8.1f} us  "
        f"(x{figures[False] / figures[True]:.2f} of the compiled one, same run)"
    )
    print(f"outputs (TankMotion, WheelRailContacts, VehicleState): {output_us:5.1f} us")
    print(f"fused call, no sub-step (glue, dispatch, end evaluation): {glue_us:5.1f} us")
    print(f"compiled sub-step loop, one macro step:            {loop_us:8.1f} us")


if __name__ == "__main__":
    main()
