"""WheelRailContact.evaluate: kinematics, Nadal, symmetry, no force without contact, no NaN."""

import numpy as np
import pytest

from tankcar_vehicle.wheelrail.conicity import rigid_contact_functions
from tankcar_vehicle.wheelrail.contact import (
    TRACK_FIELDS,
    WheelRailContact,
    WheelRailInputError,
    WheelRailParameterError,
)
from tankcar_vehicle.wheelrail.geometry import WheelsetGeometry

MM = 1e-3
SPEED = 20.0
R0 = 0.475


@pytest.fixture(scope="module")
def reference():
    return WheelRailContact({"backend": "numpy"})


@pytest.fixture(scope="module")
def fast():
    return WheelRailContact({"backend": "numba"})


@pytest.fixture(scope="module")
def rigid(reference):
    geometry = WheelsetGeometry(reference.sides[0])
    return lambda y: rigid_contact_functions(geometry, np.atleast_1d(y))


def _rolling(count, speed=SPEED, spin=None):
    velocity = np.zeros((count, 6))
    velocity[:, 4] = speed / R0 if spin is None else spin
    return velocity


def _random_states(count, seed):
    rng = np.random.default_rng(seed)
    pose = np.zeros((count, 6))
    pose[:, 1] = rng.uniform(-9.0, 9.0, count) * MM
    pose[:, 2] = -rng.uniform(0.0, 0.4, count) * MM
    pose[:, 3] = rng.normal(0.0, 0.003, count)
    pose[:, 5] = rng.normal(0.0, 0.005, count)
    velocity = _rolling(count)
    velocity[:, 4] *= 1.0 + rng.normal(0.0, 0.003, count)
    velocity[:, [1, 2, 3, 5]] = rng.normal(0.0, 0.05, (count, 4))
    track = rng.normal(0.0, 0.5 * MM, (count, len(TRACK_FIELDS)))
    track[:, 4:8] *= 100.0  # rates, m/s
    track[:, 8] = rng.uniform(-1.0 / 300.0, 1.0 / 300.0, count)
    return pose, velocity, track


def test_numba_kernel_equals_the_numpy_reference(reference, fast):
    """The compiled fast path is the same computation: agreement to rounding everywhere."""
    pytest.importorskip("numba")
    _assert_same_results(reference, fast)


def test_numba_kernel_equals_the_numpy_reference_with_fastrip():
    """The same with the other creep law (FaStrip) selected."""
    pytest.importorskip("numba")
    small = {"table_lateral_max": 10.0 * MM, "table_roll_max": 0.01, "creep_law": "fastrip"}
    _assert_same_results(
        WheelRailContact({"backend": "numpy", **small}),
        WheelRailContact({"backend": "numba", **small}),
        lateral_mm=6.0,
    )


def _assert_same_results(reference, fast, lateral_mm=9.0):
    pose, velocity, track = _random_states(64, seed=1)
    pose[:, 1] *= lateral_mm / 9.0
    slow = reference.evaluate(pose, velocity, SPEED, track)
    quick = fast.evaluate(pose, velocity, SPEED, track)
    for name in (
        "force",
        "moment",
        "lateral_force",
        "vertical_force",
        "normal_force",
        "contact_angle",
        "penetration",
        "longitudinal_creepage",
        "lateral_creepage",
        "spin_creepage",
        "rolling_radius",
        "longitudinal_creep_force",
        "lateral_creep_force",
    ):
        expected, actual = getattr(slow, name), getattr(quick, name)
        scale = max(np.max(np.abs(expected)), 1e-30)
        assert np.max(np.abs(expected - actual)) <= 1e-9 * scale, name
    assert np.array_equal(slow.flange_contact, quick.flange_contact)
    for key, value in slow.contact.items():
        assert np.allclose(
            value, quick.contact[key], rtol=1e-9, atol=1e-9 * np.max(np.abs(value))
        ), key


def test_no_force_without_contact(fast):
    """A wheelset lifted 2 mm off the rails within the flange clearance (gap > 0 everywhere):
    every force is exactly 0. (Beyond the clearance a lifted flange still overlaps the rail
    head, which is contact, not an error.)"""
    pose = np.zeros((4, 6))
    pose[:, 2] = 2.0 * MM
    pose[:, 1] = np.array([-4.5, 0.0, 3.0, 4.5]) * MM
    result = fast.evaluate(pose, _rolling(4), SPEED)
    assert np.all(result.force == 0.0) and np.all(result.moment == 0.0)
    assert np.all(result.normal_force == 0.0) and not np.any(result.flange_contact)


def test_a_wheel_lifts_when_its_gap_opens(fast):
    """Roll of +10 mrad lifts the left wheel 7.5 mm: its normal force is 0 (elastic contact can
    separate) while the right wheel carries load."""
    pose = np.array([[0.0, 0.0, -0.1 * MM, 0.010, 0.0, 0.0]])
    result = fast.evaluate(pose, _rolling(1), SPEED)
    assert result.normal_force[0, 0] == 0.0
    assert result.normal_force[0, 1] > 0.0


def test_centred_wheelset_rolling_straight(fast, rigid):
    """Centred, pressed 0.1 mm into the rails, pure rolling at Omega = V / r_contact: equal
    wheel loads, no net lateral force or yaw moment; vertical force balance of the contact
    frame Q = N cos(gamma) + Fy sin(gamma) (Fy from the tread spin); xi = 1 - r / r0 when
    Omega = V / r0 (closed form of the kinematics)."""
    contact_radius = rigid(0.0).rolling_radius_left[0]
    pose = np.array([[0.0, 0.0, -0.1 * MM, 0.0, 0.0, 0.0]])
    result = fast.evaluate(pose, _rolling(1, spin=SPEED / contact_radius), SPEED)
    q_left, q_right = result.vertical_force[0]
    assert q_left == pytest.approx(q_right, rel=1e-12) and q_left > 10e3
    assert abs(result.force[0, 1]) < 1e-6 * q_left
    assert abs(result.moment[0, 2]) < 1e-6 * q_left
    gamma = result.contact_angle[0, 0]
    lateral_creep = result.lateral_creep_force[0, 0]
    expected = result.normal_force[0, 0] * np.cos(gamma) + lateral_creep * np.sin(gamma)
    assert q_left == pytest.approx(expected, rel=1e-9)
    assert abs(result.longitudinal_creep_force[0, 0]) < 1e-6 * q_left
    assert abs(result.longitudinal_creepage[0, 0]) < 1e-12
    nominal = fast.evaluate(pose, _rolling(1), SPEED)
    assert nominal.longitudinal_creepage[0, 0] == pytest.approx(1.0 - contact_radius / R0, rel=1e-9)


def test_creepages_of_yaw_and_curvature_match_closed_forms(fast):
    """Kinematics (creepage.py): a yaw psi gives eta = -(r/r0) sin(psi) cos(gamma) and spin
    -cos(psi) sin(gamma)/r0 for Omega = V/r0; a curve kappa gives xi_l - xi_r = -kappa (l_l -
    l_r), l the contact lateral positions (the outer wheel must roll on a larger radius)."""
    psi, kappa = 0.004, 1.0 / 600.0
    pose = np.array([[0.0, 0.0, -0.1 * MM, 0.0, 0.0, psi], [0.0, 0.0, -0.1 * MM, 0.0, 0.0, 0.0]])
    track = np.zeros((2, len(TRACK_FIELDS)))
    track[1, 8] = kappa
    result = fast.evaluate(pose, _rolling(2), SPEED, track)
    c = result.contact
    radius, gamma = c["rolling_radius"][0, 0, 0], c["contact_angle"][0, 0, 0]
    expected_eta = -(radius / R0) * np.sin(psi) * np.cos(gamma)
    assert c["lateral_creepage"][0, 0, 0] == pytest.approx(expected_eta, rel=1e-9)
    assert c["spin_creepage"][0, 0, 0] == pytest.approx(-np.cos(psi) * np.sin(gamma) / R0, rel=1e-9)
    lateral = c["track_lateral"][1, :, 0]
    xi = c["longitudinal_creepage"][1, :, 0]
    assert xi[0] - xi[1] == pytest.approx(-kappa * (lateral[0] - lateral[1]), rel=1e-9)


def test_mirror_symmetry_of_forces_and_diagnostics(fast):
    """Mirroring a state about the track centre plane (y, roll, yaw, their rates, curvature
    and the rail inputs change sign; left and right rails swap) mirrors the result: Fx, Fz, My
    are unchanged, Fy, Mx, Mz change sign, left and right wheel diagnostics swap."""
    pose, velocity, track = _random_states(32, seed=7)
    mirror_pose = pose * np.array([1, -1, 1, -1, 1, -1])
    mirror_velocity = velocity * np.array([1, -1, 1, -1, 1, -1])
    mirror_track = track[:, [1, 0, 3, 2, 5, 4, 7, 6, 8]] * np.array(
        [-1, -1, 1, 1, -1, -1, 1, 1, -1]
    )
    a = fast.evaluate(pose, velocity, SPEED, track)
    b = fast.evaluate(mirror_pose, mirror_velocity, SPEED, mirror_track)
    scale = np.max(np.abs(a.force))
    assert np.allclose(b.force * np.array([1, -1, 1]), a.force, atol=1e-9 * scale)
    assert np.allclose(b.moment * np.array([-1, 1, -1]), a.moment, atol=1e-9 * scale)
    for name in ("lateral_force", "vertical_force", "normal_force", "contact_angle", "penetration"):
        assert np.allclose(getattr(b, name)[:, ::-1], getattr(a, name), atol=1e-9 * scale), name
    assert np.array_equal(b.flange_contact[:, ::-1], a.flange_contact)


def test_creep_forces_dissipate(fast):
    """The creep forces oppose the slip: the frictional power Fx xi + Fy eta + Mz phi is <= 0
    at every contact (FASTSIM's tractions are bounded and act against the slip)."""
    pose, velocity, track = _random_states(200, seed=3)
    c = fast.evaluate(pose, velocity, SPEED, track).contact
    power = (
        c["longitudinal_creep_force"] * c["longitudinal_creepage"]
        + c["lateral_creep_force"] * c["lateral_creepage"]
        + c["spin_moment"] * c["spin_creepage"]
    )
    assert np.all(power <= 1e-9 * np.max(np.abs(c["normal_force"])))
    assert np.max(np.abs(c["normal_force"])) > 0.0


def test_flanging_wheel_in_full_slip_reaches_nadal(fast, rigid):
    """Left flange contact (rigid wheelset at y = 7 mm, pressed 0.1 mm), no longitudinal
    creepage (Omega = V / r_flange), large inward slip of the wheel (y' = -2 m/s): the friction
    acts up the flange and Y/Q tends to Nadal's limit (tan d - mu)/(1 + mu tan d) (SPEC 6,
    [1.2]) at the contact angle d of the flange contact. Within 0.5 % (spin takes a little of
    the friction budget)."""
    state = rigid(7.0 * MM)
    pose = np.array([[0.0, 7.0 * MM, state.vertical[0] - 0.1 * MM, state.roll[0], 0.0, 0.0]])
    velocity = np.array([[0.0, -2.0, 0.0, 0.0, SPEED / state.rolling_radius_left[0], 0.0]])
    result = fast.evaluate(pose, velocity, SPEED)
    assert result.flange_contact[0, 0]
    delta, mu = result.contact_angle[0, 0], 0.25
    nadal = (np.tan(delta) - mu) / (1.0 + mu * np.tan(delta))
    assert result.lateral_force[0, 0] / result.vertical_force[0, 0] == pytest.approx(
        nadal, rel=5e-3
    )


def test_no_nan_over_a_sweep_of_poses(fast, reference):
    """Extreme poses (off the table, deep penetration, large roll and yaw, standstill) give
    finite numbers everywhere; poses beyond the table are flagged."""
    y = np.linspace(-50.0, 50.0, 21) * MM
    z = np.array([-3.0, -0.5, 0.0, 1.0]) * MM
    roll = np.array([-0.08, -0.01, 0.0, 0.02, 0.08])
    grid = np.array(np.meshgrid(y, z, roll, indexing="ij")).reshape(3, -1).T
    count = grid.shape[0]
    pose = np.zeros((count, 6))
    pose[:, 1:4] = grid
    pose[:, 5] = np.linspace(-0.05, 0.05, count)
    for speed in (0.0, 0.5, 40.0):
        velocity = _rolling(count, speed=speed)
        velocity[:, 1] = np.linspace(-1.0, 1.0, count)
        for model in (fast, reference):
            result = model.evaluate(pose, velocity, speed)
            for name, value in result.as_dict().items():
                if isinstance(value, np.ndarray):
                    assert np.all(np.isfinite(value)), name
            assert all(np.all(np.isfinite(v)) for v in result.contact.values())
    assert np.all(result.off_table[np.abs(pose[:, 1]) > 45.0 * MM])


def test_bad_input_names_the_field(fast):
    pose = np.zeros((4, 6))
    with pytest.raises(WheelRailInputError, match="wheelset_pose"):
        fast.evaluate(np.zeros((4, 5)), _rolling(4), SPEED)
    with pytest.raises(WheelRailInputError, match="wheelset_velocity"):
        fast.evaluate(pose, np.zeros((3, 6)), SPEED)
    bad = pose.copy()
    bad[2, 3] = np.nan
    with pytest.raises(WheelRailInputError, match="NaN"):
        fast.evaluate(bad, _rolling(4), SPEED)
    with pytest.raises(WheelRailInputError, match="forward_speed"):
        fast.evaluate(pose, _rolling(4), np.inf)
    with pytest.raises(WheelRailInputError, match="track_inputs is missing"):
        fast.evaluate(pose, _rolling(4), SPEED, {"curvature": 0.0})


@pytest.mark.parametrize(
    "params, name",
    [
        ({"friction_tread": -0.1}, "friction_tread"),
        ({"rail_inclination": "1 in 40"}, "rail_inclination"),
        ({"rail_profile_inclination": "1 in 40"}, "rail_profile_inclination"),
        ({"rail_profile_inclination": -0.025}, "rail_profile_inclination"),
        # a cant to turn back applies to a rail file, not to the (vertical) analytic UIC60
        ({"rail_profile_inclination": "1/40"}, "rail_profile_inclination .*'UIC60'"),
        ({"rail_profile": "/no/such/rail.prr"}, "rail_profile"),
        ({"gauge": "wide"}, "gauge"),
        ({"fastsim_cells": 0}, "fastsim_cells"),
        ({"fastrip_strips": 2.5}, "fastrip_strips"),
        ({"creep_law": "polach"}, "creep_law"),
        ({"backend": "fortran"}, "backend"),
        ({"curvature_smoothing": -0.001}, "curvature_smoothing"),
        ({"curvature_smoothing": 0.05}, "curvature_smoothing"),
        ({"curvature_smoothing": "4 mm"}, "curvature_smoothing"),
        ({"wheel_profile": "/no/such/file.prw"}, "wheel_profile"),
        ({"mu": 0.3}, "unknown"),
    ],
)
def test_bad_parameters_name_the_parameter(params, name):
    with pytest.raises(WheelRailParameterError, match=name):
        WheelRailContact(params)


def test_track_inputs_as_dict_equal_array(fast):
    pose, velocity, track = _random_states(4, seed=9)
    as_dict = {name: track[:, k] for k, name in enumerate(TRACK_FIELDS)}
    a = fast.evaluate(pose, velocity, SPEED, track)
    b = fast.evaluate(pose, velocity, SPEED, as_dict)
    assert np.array_equal(a.force, b.force)


def test_a_measured_right_wheel_profile_is_used_on_the_right(fast):
    """right_wheel_profile: the benchmark S1002 point file (SIMPACK .prw, spline) on the right
    wheel, analytic S1002 on the left. The file matches EN 13715 within 0.05 mm, so the forces
    agree with the all-analytic model within a few percent and the compiled and numpy paths
    agree to rounding (small table for speed)."""
    from pathlib import Path

    measured = str(Path(__file__).parent / "data" / "wheelrail" / "MBench_S1002_v3.prw")
    small = {"table_lateral_max": 10.0 * MM, "table_roll_max": 0.01}
    analytic = WheelRailContact({"backend": "numpy", **small})
    mixed = WheelRailContact({"backend": "numpy", "right_wheel_profile": measured, **small})
    mixed_fast = WheelRailContact({"backend": "numba", "right_wheel_profile": measured, **small})
    assert mixed.sides[1] is not mixed.sides[0] and analytic.sides[1] is analytic.sides[0]
    pose = np.array([[0.0, y, -0.1 * MM, 0.0, 0.0, 0.0] for y in (-3.0 * MM, 0.0, 2.0 * MM)])
    velocity = _rolling(3)
    a = analytic.evaluate(pose, velocity, SPEED)
    b = mixed.evaluate(pose, velocity, SPEED)
    c = mixed_fast.evaluate(pose, velocity, SPEED)
    assert np.allclose(b.vertical_force, a.vertical_force, rtol=0.05)
    assert np.allclose(c.force, b.force, rtol=1e-9, atol=1e-6)
    assert np.allclose(c.vertical_force, b.vertical_force, rtol=1e-9)
