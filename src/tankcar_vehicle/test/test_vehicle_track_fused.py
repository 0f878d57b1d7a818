"""The fused compiled sub-step loop of the car on the track equals the Python callback path.

track_kernel.integrate_on_track runs the element forces, the speed guide, the wheel-rail
forces and the frame transport of every sub-step in one compiled loop; the reference is the
Python sub-step loop with the three callbacks (SemiImplicitEuler._substep, system.evaluate,
WheelRailCoupling, SpeedGuide, FrameTransport). Same equations in the same order, so the two
must agree to round-off (docs/vehicle_on_track.md, "Performance").
"""

from __future__ import annotations

import numpy as np
import pytest

from tankcar_vehicle import track_kernel
from tankcar_vehicle.drive import drive
from tankcar_vehicle.on_track import TankCarOnTrack
from tankcar_vehicle.wheelrail.contact import WheelRailInputError

pytestmark = pytest.mark.skipif(not track_kernel.AVAILABLE, reason="numba not installed")
TrackCore = pytest.importorskip("tankcar_track.core").TrackCore

#: The car starts at rest on the tangent with its front wheelset at s = 11 m; the 300-1/11
#: crossover begins 1 m ahead of it (reached after 0.06 s at 17 m/s), a 3 mm lateral kick on
#: the tangent excites the wheelsets before it.
CROSSOVER = {
    "gauge": 1.435,
    "car": {"bogie_centre_distance": 9.13, "wheel_base": 1.85},
    "route": [
        {"type": "tangent", "length": 12.0},
        {"type": "crossover", "switch": "300-1/11", "track_spacing": 5.0, "direction": "left"},
        {"type": "tangent", "length": 100.0},
    ],
    "irregularities": [
        {"type": "single", "direction": "lateral", "rails": "both", "shape": "half_sine",
         "amplitude_mm": 3.0, "wavelength": 1.0, "position": 11.2}
    ],
    "speed": {"type": "constant", "speed": 17.0},
}  # fmt: skip


def _run(fused: bool, duration_s: float):
    car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded"})
    assert car.use_fused  # numba is there: the fused loop is the default
    car.use_fused = fused
    rows = []
    drive(
        car,
        TrackCore.from_dict(CROSSOVER),
        duration_s,
        observe=lambda k, c: rows.append((c.wheel_rail(), c.tank_motion(), c.vehicle_state())),
    )
    integ = car.vehicle.integrator
    return car, rows, integ.q.copy(), integ.u.copy(), car.system.contacts.stretch.copy()


@pytest.fixture(scope="module")
def runs():
    return {fused: _run(fused, 0.5) for fused in (True, False)}


def _close(a, b, scale, tol=1e-9):
    np.testing.assert_allclose(np.asarray(a), np.asarray(b), rtol=0, atol=tol * scale)


def test_one_macro_step_agrees_with_the_python_callback_path(runs):
    """The first macro step (from the static equilibrium, rolling at 17 m/s): state, friction
    state and every output field to round-off."""
    (_, fused_rows, *_), (_, python_rows, *_) = runs[True], runs[False]
    (wr_f, tm_f, vs_f), (wr_p, tm_p, vs_p) = fused_rows[0], python_rows[0]
    for key in ("vertical_force", "lateral_force", "longitudinal_creep_force"):
        _close(wr_f[key], wr_p[key], 1e5)
    for key, value in tm_p.items():
        _close(tm_f[key], value, max(1.0, abs(value)))
    _close(vs_f["position"], vs_p["position"], 1.0, 1e-12)
    _close(vs_f["velocity"], vs_p["velocity"], 1.0, 1e-10)


def test_half_second_into_the_crossover_agrees_with_the_python_callback_path(runs):
    """0.5 s (250 macro steps, 5000 sub-steps) through the kick and into the switch: wheel
    loads, lateral wheel forces and body states at every step agree to round-off."""
    _, fused_rows, q_f, u_f, stretch_f = runs[True]
    _, python_rows, q_p, u_p, stretch_p = runs[False]
    assert len(fused_rows) == len(python_rows) == 250
    _close(q_f, q_p, 1.0, 1e-11)
    _close(u_f, u_p, 1.0, 1e-9)
    _close(stretch_f, stretch_p, 1.0, 1e-12)
    for (wr_f, tm_f, vs_f), (wr_p, tm_p, vs_p) in zip(fused_rows, python_rows, strict=True):
        _close(wr_f["vertical_force"], wr_p["vertical_force"], 1e5, 1e-8)
        _close(wr_f["lateral_force"], wr_p["lateral_force"], 1e5, 1e-8)
        _close(vs_f["position"], vs_p["position"], 1.0, 1e-11)
        _close(tm_f["lateral_acceleration"], tm_p["lateral_acceleration"], 1.0, 1e-7)
    # the run is not trivial: the kick and the switch load the wheels laterally
    peak_lateral = max(np.max(np.abs(row[0]["lateral_force"])) for row in python_rows)
    assert peak_lateral > 5e3
    peak_yaw = max(np.max(np.abs(row[0]["wheelset_yaw"])) for row in python_rows)
    assert peak_yaw > 1e-4


def test_outputs_reuse_the_final_evaluation_only_for_the_same_state(runs):
    """The fused loop's final evaluation stands in for system.evaluate at the end state; a
    changed state is evaluated afresh."""
    car = runs[True][0]
    system, integ = car.system, car.vehicle.integrator
    remembered = system.evaluate(integ.t, integ.q, integ.u, 0.0)[0]
    system_memo, system._memo = system._memo, None
    try:
        fresh = system.evaluate(integ.t, integ.q, integ.u, 0.0)[0]
        _close(remembered, fresh, np.max(np.abs(fresh)))
        system._memo = system_memo
        q = integ.q.copy()
        q[6 * car.wheelset_index[0] + 1] += 1e-3  # front wheelset 1 mm to the left
        moved = system.evaluate(integ.t, q, integ.u, 0.0)[0]
        system._memo = None
        _close(moved, system.evaluate(integ.t, q, integ.u, 0.0)[0], np.max(np.abs(fresh)))
        assert not np.allclose(moved, remembered)
    finally:
        system._memo = system_memo


def test_a_non_finite_state_is_named_by_the_fused_loop():
    car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded"})
    track = TrackCore.from_dict(CROSSOVER)
    drive(car, track, 0.002)
    car.vehicle.integrator.q[6 * car.wheelset_index[2] + 1] = np.nan
    with pytest.raises(WheelRailInputError, match="wheelset_pose contains NaN"):
        car.do_step(2e-3, track.do_step(1, 2_000_000, 2_000_000, None))


def _curve_record(frame, distance):
    """TrackInput in a canted transition: curvature, cant and their rates at every point,
    lateral and vertical irregularities with rates (values typical of a 600 m curve)."""
    rec = dict(s=frame.point_x + distance, distance=distance, speed=16.0, acceleration=-0.3)
    ones = np.linspace(0.8, 1.0, 5)
    rec.update(curvature=ones / 600.0, curvature_rate=ones * 16.0 / 600.0 / 60.0)
    rec.update(cant=0.07 * ones, cant_rate=ones * 16.0 * 0.07 / 60.0)
    for j, side in enumerate(("left", "right")):
        for kind in ("lateral", "vertical"):
            rec[f"{kind}_irregularity_{side}"] = 1e-3 * (j + 1) * ones
            rec[f"{kind}_irregularity_rate_{side}"] = -2e-3 * ones
    return rec


def test_compiled_outputs_equal_the_numpy_outputs_in_a_canted_transition():
    """TankMotion and VehicleState of track_kernel against their numpy references with cant,
    cant rate, curvature rate and deceleration (the transport terms the crossover lacks),
    1 ms into the step, the car moving (0.1 s after the kick)."""
    car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded"})
    drive(car, TrackCore.from_dict(CROSSOVER), 0.1)
    integ = car.vehicle.integrator
    car.frame.start_step(integ.t - 1e-3, _curve_record(car.frame, car.frame.distance + 30.0))
    car.system.forget_evaluation()  # the frame changed (do_step does this itself)
    fast_motion, fast_state = car.tank_motion(), car.vehicle_state()
    reference_motion = car.tank_motion_reference()
    reference_state = car.vehicle_state_reference()
    for key, value in reference_motion.items():
        assert fast_motion[key] == pytest.approx(value, rel=1e-12, abs=1e-12), key
    for key, value in reference_state.items():
        _close(fast_state[key], value, 1.0, 1e-12)
    # the cant is in it: F's roll is the window average of the cant memory, which after this
    # 30 m jump runs from the tangent's 0 to the record's 0.056 m at the front wheelset
    # (-0.0305 rad at F; the car body point's own 0.07 m would be -0.0467 rad)
    assert car.frame.state(integ.t)["frame_cant_angle"] < -0.025
    assert reference_motion["roll"] == pytest.approx(
        car.frame.state(integ.t)["frame_cant_angle"], abs=2e-3
    )
    assert np.ptp(car.frame.state(integ.t)["body_d_phi"]) > 5e-3  # cant differs along the car


def test_the_flag_chooses_the_loop_and_a_foreign_force_source_needs_the_python_loop():
    """The sub-step path is ``use_fused``'s choice, never made from the callbacks attached.
    The fused loop computes the car's own terms only: with an extra force source attached it
    refuses to run (naming the flag) instead of leaving the source out; with
    ``use_fused = False`` the Python sub-step loop runs and the source acts (here a 10 kN
    lateral push on the car body)."""
    pushed = []
    for extra in (False, True):
        car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded"})
        track = TrackCore.from_dict(CROSSOVER)
        drive(car, track, 0.002)
        assert car.system.compiled_loop is not None  # the flag's default: fused
        if extra:
            push = np.zeros((car.system.bodies.count, 6))
            push[car.car_body, 1] = 1e4
            car.system.external_force_sources.append(lambda t, kin, push=push: push)
            state = car.vehicle.integrator.q.copy()
            with pytest.raises(RuntimeError, match="use_fused"):
                car.do_step(2e-3, track.do_step(1, 2_000_000, 2_000_000, None))
            assert np.array_equal(car.vehicle.integrator.q, state)  # nothing stepped
            car.use_fused = False
        for k in range(1, 6):
            car.do_step(2e-3, track.do_step(k, k * 2_000_000, 2_000_000, None))
        assert (car.system.compiled_loop is None) == extra
        pushed.append(car.vehicle.integrator.u[6 * car.car_body + 1])
    # 10 kN on about 80 t for 10 ms, partly taken by the suspension: clearly more than 0
    assert pushed[1] - pushed[0] > 2e-4
