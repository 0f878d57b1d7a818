"""Point-plane contact [2.3] and stick-slip friction [2.4] on simple two-body set-ups,
and the car's centre plates, side bearings and adapters (SPEC 2.3-2.5)."""

import functools

import numpy as np
import pytest

from tankcar_vehicle.bodies import Body, BodySet
from tankcar_vehicle.elements.contact import ContactPairParameters, ContactSet
from tankcar_vehicle.elements.friction import stribeck_coefficient
from tankcar_vehicle.elements.springs import SpringGroups
from tankcar_vehicle.equilibrium import rest_state, static_equilibrium
from tankcar_vehicle.integrator import SemiImplicitEuler
from tankcar_vehicle.system import Kinematics, MultibodySystem
from tankcar_vehicle.vehicle import TankCarVehicle

PAIR = ContactPairParameters(58e6, 6980.0, 0.30, 0.25, 1.0, 1e-3, 0.837 * 58e6, 0.837 * 6980)
MASS = 100.0


def block_on_ground(pair=PAIR):
    """A 100 kg block resting on four corner points on a fixed ground plane."""
    ground = Body("ground", 1.0, [1, 1, 1], [0, 0, 0])
    block = Body("block", MASS, [2.0, 2.0, 2.0], [0, 0, 0.1])
    contacts = ContactSet()
    for x in (-0.1, 0.1):
        for y in (-0.1, 0.1):
            contacts.add("pad", 1, [x, y, -0.1], 0, [x, y, 0.0], [0, 0, 1], pair)
    contacts.finalize()
    springs = SpringGroups([], [], [], np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 6, 6)), [])
    return MultibodySystem(BodySet([ground, block]), springs, contacts, ["ground"])


def test_stribeck_law_closed_form():
    """[2.4]: mu(0) = mu0, mu(v_str) = mu_inf + (mu0 - mu_inf)/e, mu(inf) = mu_inf;
    v_str = 0: mu_inf at any speed (SPEC Table 2.3 note)."""
    mu = stribeck_coefficient(np.array([0.0, 1e-3, 1.0]), 0.30, 0.25, 1e-3, 1.0)
    np.testing.assert_allclose(mu, [0.30, 0.25 + 0.05 / np.e, 0.25], atol=1e-12)
    assert stribeck_coefficient(1e-9, 0.2, 0.17, 0.0, 1.0) == pytest.approx(0.17)


def test_resting_block_penetrates_by_weight_over_contact_stiffness():
    """[2.3] statics: 4 points share m g, penetration m g / (4 Kc)."""
    system = block_on_ground()
    q = static_equilibrium(system)
    assert -q[6 + 2] == pytest.approx(MASS * 9.81 / (4 * 58e6), rel=1e-6)


def _push(force, duration=0.05, ramp=0.0):
    """Push the block along x at the height of its pads (force at the centre of mass plus
    the moment -0.1 F about y, so that it does not tip); the force rises linearly over
    ``ramp`` seconds."""
    system = block_on_ground()
    q = static_equilibrium(system)
    system.hold_prescribed_at(q)
    integ = SemiImplicitEuler(system, 1e-5, q)
    ramp_steps = int(round(ramp / 1e-3))
    for k in range(ramp_steps):
        system.external_wrench[1, [0, 4]] = np.array([1.0, -0.1]) * force * (k + 1) / ramp_steps
        integ.do_step(1e-3)
    system.external_wrench[1, [0, 4]] = np.array([1.0, -0.1]) * force
    integ.do_step(duration)
    return system, integ, q


def test_no_slip_below_break_away_force():
    """Tangential force ramped (0.05 s) to 0.9 mu0 m g: the block sticks; it moves only
    by the elastic stick stretch F / (4 kt) (1 %, the small residual vibration)."""
    force = 0.9 * 0.30 * MASS * 9.81
    system, integ, q = _push(force, ramp=0.05)
    assert not system.contacts.slipping.any()
    assert integ.q[6] - q[6] == pytest.approx(force / (4 * 0.837 * 58e6), rel=0.01)


def test_slip_above_break_away_follows_coulomb_with_stribeck():
    """Force 2 mu0 m g: slips; after 0.05 s the speed is that of m dv/dt = F - mu(v) m g,
    integrated independently (the contact's start-up transient is ~1 ms)."""
    force = 2 * 0.30 * MASS * 9.81
    system, integ, _ = _push(force)
    assert system.contacts.slipping.all()
    v, dt = 0.0, 1e-6
    for _ in range(int(0.05 / dt)):
        v += dt * (force - stribeck_coefficient(v, 0.30, 0.25, 1e-3, 1.0) * MASS * 9.81) / MASS
    assert integ.u[6] == pytest.approx(v, rel=0.02)


def test_no_adhesion_when_pulled_away():
    """Normal force is never negative [2.3]: a block pulled up fast gets no pull-down."""
    system = block_on_ground()
    q = static_equilibrium(system)
    u = np.zeros_like(q)
    u[6 + 2] = 5.0  # leaving at 5 m/s: Cc * v would be -35 kN per point
    _, contact, _, _ = system.evaluate(0.0, q, u, 0.0)
    assert np.all(contact["normal_force"] == 0.0)


# ---- the car: centre plates, side bearings, adapters ------------------------------------


@functools.cache
def loaded_car(stiffness_basis: str | None = None):
    if stiffness_basis is None:
        car = TankCarVehicle.from_config("tankcar_loaded")
    else:
        car = TankCarVehicle.from_dict(
            {"extends": "tankcar_loaded.yaml", "centre_plate": {"stiffness_basis": stiffness_basis}}
        )
    return car, rest_state(car.system)


def _roll_state(moment, roll_guess=0.0, stiffness_basis=None):
    car, q_rest = loaded_car(stiffness_basis)
    system = car.system
    cb = system.bodies.index("car_body")
    guess = q_rest.copy()
    guess[6 * cb + 3] = roll_guess
    guess[6 * cb + 1] = -roll_guess * 1.1
    system.external_wrench[:] = 0.0
    system.external_wrench[cb, 3] = moment
    try:
        q = static_equilibrium(system, guess)
        _, contact, _, _ = system.evaluate(0.0, q, np.zeros_like(q), 0.0)
    finally:
        system.external_wrench[:] = 0.0
    labels = np.array(system.contacts.labels)
    bolster = system.bodies.index("bogie1.bolster")
    relative_roll = q[6 * cb + 3] - q[6 * bolster + 3]
    return labels, contact["normal_force"], relative_roll


def test_centre_plate_lifts_on_one_side_at_the_rigid_plate_moment():
    """Rigid plate on 8 elastic rim points, load W: F_i = W/8 + k theta y_i, so the
    first point lifts when the plate moment reaches W r / 2 (closed form). With two
    plates sharing the applied moment, the top point is loaded at M = 2 x 0.8 W r/2 and
    unloaded at M = 2 x 1.1 W r/2. ``stiffness_basis: point`` (Kc per seat point), so that
    the plate is stiff enough in roll to lift before the side bearings close (with the
    default whole-plate Kc they touch first: the next tests); side bearings free."""
    car, _ = loaded_car("point")
    plate_load = 0.5 * car.system.bodies.mass[0] * 9.81
    radius = 0.178
    lift_moment = plate_load * radius / 2
    for factor, lifted in ((0.8, False), (1.1, True)):
        labels, normal, _ = _roll_state(2 * factor * lift_moment, stiffness_basis="point")
        top = normal[labels == "bogie1/seat3"][0]  # y = +r: the side that rises
        assert (top == 0.0) == lifted
        assert normal[labels == "bogie1/l"][0] == 0.0  # side bearings
        assert normal[labels == "bogie1/r"][0] == 0.0


def test_side_bearings_touch_only_when_the_roll_closes_their_gap():
    """4 mm gap at y = 0.635 m (SPEC 2.4): no contact while the relative roll is below
    gap / (y_sb + r_plate) (pivot at the far plate edge); at a large roll moment the
    bearing on the lowered side (right, for positive roll) carries load, the other not,
    and the relative roll lies between gap/(y_sb + r) and gap/(y_sb - r) + compression.
    ``stiffness_basis: point`` (Kc per seat point; the default plate: the next test)."""
    gap, y_sb, r = 0.004, 0.635, 0.178
    labels, normal, roll = _roll_state(40e3, stiffness_basis="point")
    assert roll < gap / (y_sb + r)
    assert normal[labels == "bogie1/r"][0] == 0.0
    labels, normal, roll = _roll_state(300e3, roll_guess=0.012, stiffness_basis="point")
    assert normal[labels == "bogie1/r"][0] > 0.0
    assert normal[labels == "bogie1/l"][0] == 0.0
    compression = normal[labels == "bogie1/r"][0] / 300e6
    assert gap / (y_sb + r) < roll < (gap + compression) / (y_sb - r) * 1.05


def test_whole_plate_stiffness_side_bearing_touches_before_the_plate_lifts():
    """``centre_plate.stiffness_basis: plate`` (default); 4 mm gap at y = 0.635 m (SPEC 2.4),
    at rest.
    The seated plate (Table 2.3 Kc = 135 MN/m for the whole plate, rim r = 0.178 m) turns
    about its centre, so the bearing on the lowered side (right, for positive roll)
    touches when the relative roll reaches gap / y_sb = 6.3 mrad, before the plate lifts
    (theta = W / (Kc r) = 14.5 mrad). M_ref = 2 (Kc r^2/2) gap / y_sb = 27 kN m (the
    plates' roll stiffness without the gravity term): at 0.5 M_ref the bearings are free
    and the relative roll is below gap / y_sb; at 1.2 M_ref the right bearing carries a
    load F, the left none, every seat point is still loaded, and the relative roll lies
    between gap / y_sb and (gap + F / 300 MN/m + F / 135 MN/m) / y_sb (the bearing's
    compression and the plate's rise as F unloads it; 1 % margin). At a large roll moment
    the lowered bearing carries load, the other not, and the relative roll lies between
    gap/(y_sb + r) and gap/(y_sb - r) + compression."""
    gap, y_sb, r = 0.004, 0.635, 0.178
    reference = 2 * (135e6 * r**2 / 2) * gap / y_sb
    labels, normal, roll = _roll_state(0.5 * reference, stiffness_basis="plate")
    assert normal[labels == "bogie1/r"][0] == 0.0
    assert normal[labels == "bogie1/l"][0] == 0.0
    assert roll < gap / y_sb
    labels, normal, roll = _roll_state(1.2 * reference, stiffness_basis="plate")
    bearing = normal[labels == "bogie1/r"][0]
    assert bearing > 0.0
    assert normal[labels == "bogie1/l"][0] == 0.0
    seats = np.char.startswith(labels.astype(str), "bogie1/seat")
    assert np.all(normal[seats] > 0.0)
    # the bearing's own compression, and the plate rising as the bearing unloads it
    assert gap / y_sb < roll < (gap + bearing / 300e6 + bearing / 135e6) / y_sb * 1.01
    labels, normal, roll = _roll_state(300e3, roll_guess=0.012, stiffness_basis="plate")
    assert normal[labels == "bogie1/r"][0] > 0.0
    assert normal[labels == "bogie1/l"][0] == 0.0
    compression = normal[labels == "bogie1/r"][0] / 300e6
    assert gap / (y_sb + r) < roll < (gap + compression) / (y_sb - r) * 1.05


def _seat_forces(system, q, u, dt):
    """Seat points of bogie 1: world points, forces on the car body, normal forces (Python
    contact evaluation from zero stick stretch)."""
    from tankcar_vehicle.system import Kinematics

    c = system.contacts
    kin = Kinematics(system, q, u)
    result = c.evaluate(
        kin.position,
        kin.rotation,
        kin.velocity,
        kin.omega_world,
        dt,
        np.zeros_like(c.stretch),
        np.zeros_like(c.slipping),
    )
    seats = np.char.startswith(np.array(c.labels).astype(str), "bogie1/seat")
    return result["point"][seats], result["force"][seats], result["normal_force"][seats]


def test_centre_plate_default_stiffness_basis_matches_its_closed_form():
    """Default plate (docs/vehicle_validation.md, section 6): Table 2.3's Kc = 135 MN/m is
    the whole plate's normal stiffness, shared by the N = 8 rim seat points (r = 0.178 m),
    and the plate's stick is a torsional stiffness K_psi of the file. Measured on the
    assembled car at rest by finite differences of the seat points' contact forces:
    vertical stiffness d(sum FN)/dz = Kc; roll stiffness about the plate centre
    sum_k y_k dFN_k / dphi = Kc r^2 / 2 (ring of equal springs: sum y_k^2 = N r^2 / 2);
    yaw stick stiffness dMz / dpsi = N kt r^2 = K_psi (stick stretch from zero over one step
    dt at yaw rate w: dpsi = w dt; two dt cancel the stick damping, ct w r)."""
    car, q_rest = loaded_car()
    system = car.system
    params = car.params
    kc = 135e6
    radius = 0.178
    k_psi = params.quantity("centre_plate.stick_torsional_stiffness_kNm_per_rad")
    assert params.raw("centre_plate.stiffness_basis") == "plate"
    cb = system.bodies.index("car_body")
    u = np.zeros_like(q_rest)
    points, _, base = _seat_forces(system, q_rest, u, 0.0)
    assert np.all(base > 0.0)
    centre = points.mean(axis=0)
    step = 1e-6
    q = q_rest.copy()
    q[6 * cb + 2] -= step
    _, _, pressed = _seat_forces(system, q, u, 0.0)
    assert (pressed - base).sum() / step == pytest.approx(kc, rel=1e-3)
    q = q_rest.copy()
    q[6 * cb + 3] += step
    _, _, rolled = _seat_forces(system, q, u, 0.0)
    roll_moment = np.sum((points[:, 1] - centre[1]) * (base - rolled))
    assert roll_moment / step == pytest.approx(kc * radius**2 / 2, rel=1e-3)
    u[6 * cb + 5] = 1e-3  # yaw rate of the car body, rad/s
    moments = []
    for dt in (1e-4, 2e-4):
        p, force, _ = _seat_forces(system, q_rest, u, dt)
        moments.append(np.sum(np.cross(p - centre, force)[:, 2]))
    stiffness = -(moments[1] - moments[0]) / (u[6 * cb + 5] * 1e-4)
    assert stiffness == pytest.approx(k_psi, rel=1e-3)


def test_centre_plate_stick_parameter_null_falls_back_and_bad_values_are_refused():
    """``stick_torsional_stiffness_kNm_per_rad: null``: the common rule, kt = 0.837 x the
    seat point's Kc/8 (docs/vehicle.md); zero, negative or non-numeric values: an error
    naming the parameter."""
    from tankcar_vehicle.model import centre_plate_seat_pair
    from tankcar_vehicle.params import VehicleParameterError, VehicleParameters

    key = "stick_torsional_stiffness_kNm_per_rad"
    base = VehicleParameters.from_config("tankcar_loaded")
    pair = centre_plate_seat_pair(base.override({"centre_plate": {key: None}}))
    assert pair.stick_stiffness == pytest.approx(0.837 * 135e6 / 8)
    assert pair.stick_damping == pytest.approx(0.837 * 340e3 / 8)
    for value in (0, -1.0, "stiff"):
        with pytest.raises(VehicleParameterError, match=key):
            centre_plate_seat_pair(base.override({"centre_plate": {key: value}}))


def _adapter_crown_stiffness(overrides: dict | None = None):
    """Vertical stiffness of the adapter under wheelset 1's left end: finite difference of
    its four crown points' normal forces as the left side frame of bogie 1 (which rests on
    the adapters of wheelsets 1 and 2) is lowered by 1 micrometre from the rest state."""
    config = {"extends": "tankcar_loaded.yaml", **(overrides or {})}
    car = TankCarVehicle.from_dict(config)
    system = car.system
    q_rest = rest_state(system)
    labels = np.array(system.contacts.labels).astype(str)
    crown = np.char.startswith(labels, "wheelset1.l/crown")
    frame = system.bodies.index("bogie1.side_frame_l")

    def normal(q):
        _, contact, _, _ = system.evaluate(0.0, q, np.zeros_like(q), 0.0)
        return contact["normal_force"][crown]

    base = normal(q_rest)
    q = q_rest.copy()
    step = 1e-6
    q[6 * frame + 2] -= step
    return system, crown, base, (normal(q) - base).sum() / step


def test_adapter_stiffness_basis_point_and_pair_match_their_closed_forms():
    """Table 2.3's adapter Kc = 100 MN/m (docs/vehicle_validation.md, section 6.7): on each
    of the four crown-pad points by default (adapter vertical stiffness 4 Kc), shared by
    them with ``stiffness_basis: pair`` (Kc). The stick element follows the common rule
    kt = 0.837 x the point's k (docs/vehicle.md) unless ``stick_stiffness_MN_per_m`` gives
    the four points' total K_t (kt = K_t / 4, ct = kt Cc / Kc)."""
    kc, cc = 100e6, 30e3
    system, crown, base, stiffness = _adapter_crown_stiffness()
    assert crown.sum() == 4 and np.all(base > 0.0)
    assert stiffness == pytest.approx(4 * kc, rel=1e-3)
    assert system.contacts.stick_stiffness[crown] == pytest.approx(0.837 * kc)
    system, crown, base, stiffness = _adapter_crown_stiffness(
        {"adapter": {"stiffness_basis": "pair"}}
    )
    assert np.all(base > 0.0)
    assert stiffness == pytest.approx(kc, rel=1e-3)
    assert system.contacts.damping[crown] == pytest.approx(cc / 4)
    assert system.contacts.stick_stiffness[crown] == pytest.approx(0.837 * kc / 4)
    system, crown, _, stiffness = _adapter_crown_stiffness(
        {"adapter": {"stiffness_basis": "pair", "stick_stiffness_MN_per_m": 335.0}}
    )
    assert stiffness == pytest.approx(kc, rel=1e-3)
    assert system.contacts.stick_stiffness[crown] == pytest.approx(335e6 / 4)
    assert system.contacts.stick_damping[crown] == pytest.approx(335e6 / 4 * cc / kc)
    stops = np.char.startswith(np.array(system.contacts.labels).astype(str), "wheelset1.l/stop")
    assert system.contacts.stiffness[stops] == pytest.approx(kc)  # one point each: unchanged


def test_adapter_bad_stiffness_basis_or_stick_is_refused_naming_the_parameter():
    from tankcar_vehicle.model import adapter_crown_pair
    from tankcar_vehicle.params import VehicleParameterError, VehicleParameters

    base = VehicleParameters.from_config("tankcar_loaded")
    with pytest.raises(VehicleParameterError, match="adapter.stiffness_basis"):
        adapter_crown_pair(base.override({"adapter": {"stiffness_basis": "adapter"}}))
    for value in (0, -1.0, "stiff"):
        with pytest.raises(VehicleParameterError, match="stick_stiffness_MN_per_m"):
            adapter_crown_pair(base.override({"adapter": {"stick_stiffness_MN_per_m": value}}))


def test_adapter_clearance_lets_the_bogie_shift_3_mm_then_stops_it():
    """Frictionless statics under a longitudinal push on the car body: the side frames
    slide on the adapters through the 3 mm clearance (SPEC 2.5) and stop on the jaws:
    shift = 3 mm + F / (jaw stiffness, 8 jaws x 100 MN/m), within 2 %."""
    car, q_rest = loaded_car()
    system = car.system
    force = 40e3
    system.external_wrench[0, 0] = force
    guess = q_rest.copy()
    guess[0::6][system.free] += 0.0031  # Newton cannot cross the zero-stiffness clearance
    try:
        q = static_equilibrium(system, guess)
    finally:
        system.external_wrench[:] = 0.0
    frame = system.bodies.index("bogie1.side_frame_l")
    wheelset = system.bodies.index("wheelset1")
    shift = q[6 * frame] - q[6 * wheelset]
    assert shift == pytest.approx(0.003 + force / (8 * 100e6), rel=0.02)


def test_side_bearing_gap_is_the_specified_one_at_rest():
    """SPEC 2.4: 4 mm vertical gap between car body and side bearing, i.e. at rest, after
    the centre plate's static compression (W / Kc = 2.6 mm loaded): every bearing's gap at
    the rest state is 4 mm within 1 micrometre, empty and loaded."""
    for name in ("tankcar_loaded", "tankcar_empty"):
        car = TankCarVehicle.from_config(name)
        car.initialize()
        system = car.system
        kin = Kinematics(system, car.q_static, np.zeros_like(car.q_static))
        contact = system.contacts.evaluate(
            kin.position,
            kin.rotation,
            kin.velocity,
            kin.omega_world,
            0.0,
            system.contacts.stretch,
            system.contacts.slipping,
        )
        labels = np.array(system.contacts.labels)
        bearings = np.isin(labels, ["bogie1/l", "bogie1/r", "bogie2/l", "bogie2/r"])
        assert bearings.sum() == 4
        assert np.allclose(-contact["penetration"][bearings], 0.004, atol=1e-6)
