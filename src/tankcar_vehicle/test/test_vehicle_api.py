"""Public API of the vehicle core: life cycle, outputs, refusal of bad input."""

import numpy as np
import pytest

from tankcar_vehicle.integrator import IntegratorParameterError, SemiImplicitEuler
from tankcar_vehicle.params import VehicleParameterError, VehicleParameters
from tankcar_vehicle.system import SystemStateError
from tankcar_vehicle.vehicle import TankCarVehicle


def test_life_cycle_and_outputs():
    """initialize() -> static state at t = 0; do_step(dt) advances the clock exactly."""
    car = TankCarVehicle.from_config("tankcar_empty")
    with pytest.raises(RuntimeError, match="initialize"):
        car.do_step(0.002)
    out = car.initialize()
    assert out["t"] == 0.0 and out["q"].shape == (19, 6) and out["u"].shape == (19, 6)
    assert out["body_names"][0] == "car_body"
    for _ in range(3):
        out = car.do_step(0.002)
    assert out["t"] == pytest.approx(0.006, abs=1e-15)
    q, u = car.body_state("bogie1.bolster")
    assert q.shape == (6,) and np.all(np.isfinite(u))
    with pytest.raises(VehicleParameterError, match="initialize"):
        car.set_cargo_rigid_part(1000.0, [0, 0, 0], [1, 1, 1])


def test_from_dict_names_the_missing_parameter():
    data = VehicleParameters.from_config("tankcar_loaded").data
    broken = {k: v for k, v in data.items() if k != "side_bearing"}
    with pytest.raises(VehicleParameterError, match="side_bearing"):
        TankCarVehicle.from_dict(broken)


def test_bad_cargo_and_integrator_input_is_refused():
    car = TankCarVehicle.from_config("tankcar_empty")
    with pytest.raises(VehicleParameterError, match="cargo rigid mass"):
        car.set_cargo_rigid_part(-5.0, [0, 0, 0], [1, 1, 1])
    with pytest.raises(IntegratorParameterError, match="substep"):
        SemiImplicitEuler(car.system, 0.0)
    integ = SemiImplicitEuler(car.system, 1e-4)
    with pytest.raises(IntegratorParameterError, match="t_span"):
        integ.do_step(float("nan"))
    with pytest.raises(IntegratorParameterError, match="t_span"):
        integ.do_step(-1.0)
    q = np.zeros(114)
    q[5] = np.nan
    with pytest.raises(SystemStateError, match="non-finite"):
        SemiImplicitEuler(car.system, 1e-4, q)
    with pytest.raises(SystemStateError, match="shape"):
        SemiImplicitEuler(car.system, 1e-4, np.zeros(10))


def test_tank_motion_acceleration_is_second_derivative_of_the_axis_point():
    """a_O reported in the tank frame = R^T d2(r_O)/dt2 by central differences of the
    reported positions (independent of the rigid-body formula), during a roll/lateral
    oscillation of the loaded car."""
    car = TankCarVehicle.from_config("tankcar_loaded")
    car.initialize()
    car.integrator.u[1] = 0.05
    car.integrator.u[3] = 0.02
    car.do_step(0.05)
    dt = 1e-3
    positions, motions = [], []
    for _ in range(3):
        car.do_step(dt)
        motion = car.tank_motion()
        positions.append(motion["position"])
        motions.append(motion)
    numeric = (positions[2] - 2 * positions[1] + positions[0]) / dt**2
    rotation_t = np.linalg.inv(_rotation(motions[1]["angles"]))
    reported = motions[1]["acceleration_tank"]
    np.testing.assert_allclose(reported, rotation_t @ numeric, atol=0.02 * np.abs(numeric).max())
    assert np.abs(reported).max() > 0.05  # the car is really moving


def _rotation(angles):
    from tankcar_vehicle.kinematics import rotation_matrices

    return rotation_matrices(np.asarray(angles)[None, :])[0]


def test_tank_wrench_through_the_axis_is_moved_to_the_centre_of_mass():
    """A lateral force F at O (h above the c.g.) is a force F plus a moment -h F about x
    at the c.g. (r x F, closed form); a moment at O is passed unchanged at rest."""
    car = TankCarVehicle.from_config("tankcar_loaded")
    car.initialize()
    height = 2.15 - car.system.bodies.reference_position[0, 2]
    car.set_tank_wrench([0.0, 1000.0, 0.0], [0.0, 0.0, 50.0])
    wrench = car.system.external_wrench[0]
    np.testing.assert_allclose(wrench[:3], [0.0, 1000.0, 0.0], atol=1e-6)
    np.testing.assert_allclose(wrench[3:], [-height * 1000.0, 0.0, 50.0], atol=1e-3)
    with pytest.raises(VehicleParameterError, match="non-finite"):
        car.set_tank_wrench([np.nan, 0, 0], [0, 0, 0])


def test_from_dict_resolves_extends_against_shipped_files():
    """A node's YAML dict may extend a shipped car and override single values."""
    car = TankCarVehicle.from_dict({"extends": "tankcar_loaded", "side_bearing": {"gap_mm": 6.0}})
    assert car.params.quantity("side_bearing.gap_mm") == pytest.approx(0.006)
    assert car.params.quantity("cargo.mass_kg") == 58_550


def test_runs_are_bit_for_bit_reproducible():
    """SPEC 4.3: the same inputs give the same outputs bit for bit (no hidden state)."""
    finals = []
    for _ in range(2):
        car = TankCarVehicle.from_config("tankcar_loaded")
        car.initialize()
        car.integrator.u[1] = 0.05
        car.set_tank_wrench([0.0, 2000.0, 0.0], [0.0, 0.0, 0.0])
        for _ in range(5):
            out = car.do_step(0.002)
        finals.append(out["q"])
    assert np.array_equal(finals[0], finals[1])


def test_macro_step_partition_does_not_change_the_result():
    """The friction state (stick stretch, slip flags) is carried across do_step calls:
    one 20 ms step equals ten 2 ms steps bit for bit (same 1e-4 s sub-steps; SPEC 4.3-4.4:
    results must not depend on the macro step)."""
    finals = []
    for steps in (1, 10):
        car = TankCarVehicle.from_config("tankcar_loaded")
        car.initialize()
        car.integrator.u[1] = 0.05
        car.integrator.u[3] = 0.02
        for _ in range(steps):
            car.do_step(0.02 / steps)
        finals.append((car.integrator.q.copy(), car.system.contacts.stretch.copy()))
    assert np.array_equal(finals[0][0], finals[1][0])
    assert np.array_equal(finals[0][1], finals[1][1])
    assert np.any(finals[0][1] != 0.0)  # friction really engaged


@pytest.mark.parametrize("compiled", [True, False], ids=["compiled", "numpy"])
def test_tank_wrench_uses_the_rotation_of_a_full_evaluation_bit_for_bit(compiled):
    """set_tank_wrench takes the car body's rotation without evaluating forces; the wrench
    it writes equals, bit for bit, the one built from a full force evaluation's kinematics
    (the former implementation: R and the arm from system.evaluate), on a rolled, yawed,
    moving car, with the compiled kernel and with numpy."""
    from tankcar_vehicle.elements import kernel

    if compiled and not kernel.AVAILABLE:
        pytest.skip("numba not installed")
    car = TankCarVehicle.from_config("tankcar_loaded")
    car.initialize()
    car.system.use_compiled = compiled
    car.integrator.u[1] = 0.05
    car.integrator.u[3] = 0.02
    car.integrator.u[5] = 0.01
    car.do_step(0.05)
    force_tank, moment_tank = np.array([150.0, 2500.0, -80.0]), np.array([40.0, -7.0, 300.0])
    car.system.forget_evaluation()
    _, _, _, kin = car.system.evaluate(car.integrator.t, car.integrator.q, car.integrator.u, 0.0)
    i = car.system.bodies.index("car_body")
    rotation = kin.rotation[i]
    assert abs(car.integrator.q[3]) > 1e-5  # the car body is really rolled
    arm = rotation @ (car.tank_axis_point() - car.system.bodies.reference_position[i])
    force = rotation @ force_tank
    expected = np.concatenate([force, rotation @ moment_tank + np.cross(arm, force)])
    car.set_tank_wrench(force_tank, moment_tank)
    assert np.array_equal(car.system.external_wrench[i], expected)
