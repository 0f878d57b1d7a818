"""Assembly of the tank car (and of the rig sub-models) from a vehicle parameter set.

Body names: ``car_body``; per bogie n = 1 (leading, x > 0), 2 (trailing):
``bogie<n>.bolster``, ``bogie<n>.side_frame_l|r``, ``bogie<n>.wedge_fl|rl|fr|rr``
(f/r = front/rear of the bolster, l/r = left/right); wheelsets ``wheelset1..4`` from
the front (SPEC 1). Order = state layout (bodies.py).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .bodies import Body, BodySet, RigidPart, combine_rigid_parts
from .cargo import rigid_cargo_part
from .elements.adapter import add_adapter_contacts
from .elements.centre_plate import add_centre_plate_contacts
from .elements.contact import ContactPairParameters, ContactSet, validate_pair
from .elements.side_bearing import add_side_bearing_contacts
from .elements.springs import SpringGroups, spring_group_stiffness
from .elements.wedge import add_wedge_contacts
from .params import VehicleParameterError, VehicleParameters
from .system import MultibodySystem

CONTACT_PAIRS = ("wedge_bolster", "wedge_side_frame", "centre_plate", "side_bearing", "adapter")
WEDGE_NAMES = (("fl", 1.0, 1.0), ("rl", -1.0, 1.0), ("fr", 1.0, -1.0), ("rr", -1.0, -1.0))
SIDES = (("l", 1.0), ("r", -1.0))


def contact_pair(params: VehicleParameters, name: str) -> ContactPairParameters:
    base = f"contact_pairs.{name}"
    stiffness = params.quantity(f"{base}.stiffness_MN_per_m", positive=True)
    damping = params.quantity(f"{base}.damping_kNs_per_m", nonnegative=True)
    stick_k = params.quantity("stick.stiffness_ratio", positive=True)
    stick_c = params.quantity("stick.damping_ratio", nonnegative=True)
    pair = ContactPairParameters(
        stiffness=stiffness,
        damping=damping,
        mu_static=params.quantity(f"{base}.mu_static", nonnegative=True),
        mu_kinetic=params.quantity(f"{base}.mu_kinetic", nonnegative=True),
        stribeck_exponent=params.quantity(f"{base}.stribeck_exponent", positive=True),
        stribeck_velocity=params.quantity(f"{base}.stribeck_velocity_mm_per_s", nonnegative=True),
        stick_stiffness=stick_k * stiffness,
        stick_damping=stick_c * damping,
    )
    try:
        validate_pair(name, pair)
    except ValueError as error:
        raise VehicleParameterError(f"{params.source}: {error}") from None
    return pair


CENTRE_PLATE_STIFFNESS_BASES = ("plate", "point")


def shared_by_points(pair: ContactPairParameters, points: float) -> ContactPairParameters:
    """A contact pair's stiffness and damping (normal and stick) shared by ``points`` equal
    points in parallel: each point carries 1/points of them, so the points together give
    the pair's values (Table 2.3 read per pair, docs/vehicle_validation.md, section 6)."""
    share = 1.0 / points
    return replace(
        pair,
        stiffness=share * pair.stiffness,
        damping=share * pair.damping,
        stick_stiffness=share * pair.stick_stiffness,
        stick_damping=share * pair.stick_damping,
    )


def centre_plate_seat_pair(params: VehicleParameters) -> ContactPairParameters:
    """Contact parameters of one of the N ``seat_points`` of a centre plate (radius r).

    Normal element, ``centre_plate.stiffness_basis``:
    ``plate`` (default): Kc, Cc of SPEC Table 2.3 are the whole plate-bowl contact's,
    shared equally by the seat points (k = Kc/N, c = Cc/N), so that the plate's vertical
    stiffness is Kc and its roll (and pitch) stiffness about the plate centre is
    sum k (r sin a_k)^2 = Kc r^2 / 2 for any N >= 3;
    ``point``: Kc, Cc per seat point (vertical N Kc, roll N Kc r^2 / 2, proportional to
    N; the reading compared in docs/vehicle_validation.md, section 6).

    Stick element (the regularization of Coulomb's stick, docs/vehicle.md "Friction"):
    ``centre_plate.stick_torsional_stiffness_kNm_per_rad`` K_psi, the plate's torsional
    stiffness while it sticks: kt = K_psi / (N r^2) per seat point, so the plate's yaw
    stick stiffness is N kt r^2 = K_psi and its translational one N kt = K_psi / r^2; the
    stick damping keeps the time constant of the normal element, ct = kt Cc / Kc (as
    ``stick.damping_ratio`` = ``stick.stiffness_ratio`` does for every other pair).
    ``null``: the common rule, kt = ``stick.stiffness_ratio`` x k of the seat point.
    Friction coefficients are unchanged (each point's friction force scales with its load).
    """
    pair = contact_pair(params, "centre_plate")
    basis = params.raw("centre_plate.stiffness_basis")
    if basis not in CENTRE_PLATE_STIFFNESS_BASES:
        raise VehicleParameterError(
            f"{params.source}: centre_plate.stiffness_basis must be one of "
            f"{list(CENTRE_PLATE_STIFFNESS_BASES)}, got {basis!r}"
        )
    seat_points = params.quantity("centre_plate.seat_points", positive=True)
    if basis == "plate":
        pair = shared_by_points(pair, seat_points)
    key = "centre_plate.stick_torsional_stiffness_kNm_per_rad"
    if not params.has(key) or params.raw(key) is None:
        return pair
    torsional = params.quantity(key, positive=True)
    radius = 0.5 * params.quantity("centre_plate.diameter_m", positive=True)
    stick_stiffness = torsional / (seat_points * radius**2)
    return replace(
        pair,
        stick_stiffness=stick_stiffness,
        stick_damping=stick_stiffness * pair.damping / pair.stiffness,
    )


ADAPTER_STIFFNESS_BASES = ("point", "pair")
ADAPTER_CROWN_POINTS = 4  # elements.adapter: the corners of the crown pad


def adapter_crown_pair(params: VehicleParameters) -> ContactPairParameters:
    """Contact parameters of one of the four crown-pad points of an axle-box adapter.

    Normal element, ``adapter.stiffness_basis``:
    ``point`` (default): Table 2.3's Kc, Cc on each crown point (an adapter's vertical
    stiffness 4 Kc);
    ``pair``: Kc, Cc of the whole adapter - side frame contact, shared by the four points
    (Kc/4, Cc/4 each; vertical 4 x Kc/4 = Kc), the reading of the centre plate
    (docs/vehicle_validation.md, section 6.7).
    Stick element: ``adapter.stick_stiffness_MN_per_m`` K_t, the tangential stick stiffness
    of the four crown points together (kt = K_t / 4 per point, ct = kt Cc / Kc: the normal
    element's time constant); ``null``: the common rule, kt = ``stick.stiffness_ratio`` x
    the point's normal stiffness. The stops (jaws, thrust lugs) are one point each and keep
    Table 2.3's values.
    """
    pair = contact_pair(params, "adapter")
    basis = (
        params.raw("adapter.stiffness_basis") if params.has("adapter.stiffness_basis") else "point"
    )
    if basis not in ADAPTER_STIFFNESS_BASES:
        raise VehicleParameterError(
            f"{params.source}: adapter.stiffness_basis must be one of "
            f"{list(ADAPTER_STIFFNESS_BASES)}, got {basis!r}"
        )
    if basis == "pair":
        pair = shared_by_points(pair, ADAPTER_CROWN_POINTS)
    key = "adapter.stick_stiffness_MN_per_m"
    if not params.has(key) or params.raw(key) is None:
        return pair
    stick_stiffness = params.quantity(key, positive=True) / ADAPTER_CROWN_POINTS
    return replace(
        pair,
        stick_stiffness=stick_stiffness,
        stick_damping=stick_stiffness * pair.damping / pair.stiffness,
    )


def spring_stiffness(params: VehicleParameters, group: str) -> np.ndarray:
    base = f"springs.{group}"
    kxy = params.quantity(f"{base}.kxy_kN_per_m", positive=True)
    try:
        return spring_group_stiffness(
            kxy,
            kxy,
            params.quantity(f"{base}.kz_kN_per_m", positive=True),
            params.quantity(f"{base}.ktheta_kNm_per_rad", positive=True),
            params.quantity(f"{base}.kbeta_kNm_per_rad", positive=True),
            params.quantity(f"{base}.kpsi_kNm_per_rad", positive=True),
            params.quantity("springs.height_m", positive=True),
        )
    except ValueError as error:
        raise VehicleParameterError(f"{params.source}: springs.{group}: {error}") from None


def body_part(params: VehicleParameters, kind: str, centre) -> RigidPart:
    base = f"bodies.{kind}"
    return RigidPart(
        params.quantity(f"{base}.mass_kg", positive=True),
        np.asarray(centre, float),
        np.diag(params.vector(f"{base}.inertia_kgm2", 3, positive=True)),
    )


def cargo_rigid_part(params: VehicleParameters) -> RigidPart | None:
    """The rigid-cargo default of the parameter file, or None for an empty car."""
    model = params.raw("cargo.model")
    if model == "none":
        return None
    if model != "rigid":
        raise VehicleParameterError(
            f"{params.source}: cargo.model must be 'none' or 'rigid' here, got {model!r}"
        )
    return rigid_cargo_part(
        params.quantity("cargo.mass_kg", positive=True),
        params.quantity("cargo.tank_radius_m", positive=True),
        params.quantity("cargo.tank_length_m", positive=True),
        params.quantity("cargo.fill_ratio", positive=True),
        params.quantity("cargo.tank_axis_height_m", positive=True),
    )


@dataclass
class _Builder:
    params: VehicleParameters
    bodies: list[Body] = field(default_factory=list)
    spring_rows: list[tuple] = field(default_factory=list)
    contacts: ContactSet = field(default_factory=ContactSet)

    def add_body(self, name, part: RigidPart, kind, spins=False) -> int:
        self.bodies.append(Body(name, part.mass, part.inertia, part.centre, kind, spins))
        return len(self.bodies) - 1

    def centre(self, index: int) -> np.ndarray:
        return self.bodies[index].reference_position

    def add_spring(self, name, lower, upper, base_point, stiffness, preload):
        self.spring_rows.append(
            (
                name,
                lower,
                upper,
                base_point - self.centre(lower),
                base_point - self.centre(upper),
                stiffness,
                preload,
            )
        )

    def build(self, prescribed) -> MultibodySystem:
        self.contacts.finalize()
        rows = self.spring_rows
        springs = SpringGroups(
            [r[0] for r in rows],
            [r[1] for r in rows],
            [r[2] for r in rows],
            [r[3] for r in rows],
            [r[4] for r in rows],
            [r[5] for r in rows],
            [r[6] for r in rows],
        )
        return MultibodySystem(BodySet(self.bodies), springs, self.contacts, prescribed)


def add_bogie_suspension(
    b: _Builder, bogie: int, x_centre: float, bolster_part: RigidPart | None = None
) -> dict[str, int]:
    """Bolster, side frames, four wedges, their springs and wedge contacts of one bogie."""
    p = b.params
    y_sf = p.quantity("geometry.side_frame_lateral_m", positive=True)
    tag = f"bogie{bogie}"
    idx: dict[str, int] = {}
    bolster_centre = np.array(
        [x_centre, 0.0, p.quantity("bodies.bolster.cg_height_m", positive=True)]
    )
    idx["bolster"] = b.add_body(
        f"{tag}.bolster", bolster_part or body_part(p, "bolster", bolster_centre), "bolster"
    )
    for side, sign in SIDES:
        centre = [x_centre, sign * y_sf, p.quantity("bodies.side_frame.cg_height_m", positive=True)]
        idx[f"side_frame_{side}"] = b.add_body(
            f"{tag}.side_frame_{side}", body_part(p, "side_frame", centre), "side_frame"
        )
    x_w = p.quantity("bodies.wedge.x_from_bogie_centre_m", positive=True)
    z_w = p.quantity("bodies.wedge.cg_height_m", positive=True)
    for name, fx, sy in WEDGE_NAMES:
        idx[f"wedge_{name}"] = b.add_body(
            f"{tag}.wedge_{name}",
            body_part(p, "wedge", [x_centre + fx * x_w, sy * y_sf, z_w]),
            "wedge",
        )
    height = p.quantity("springs.height_m", positive=True)
    k_wedge = spring_stiffness(p, "wedge_set")
    k_nest = spring_stiffness(p, "bolster_nest")
    wedge_preload = p.quantity("springs.wedge_set.extra_free_length_mm", nonnegative=True)
    nest_preload = p.quantity("springs.bolster_nest.extra_free_length_mm", nonnegative=True)
    face_h = p.quantity("wedge.face_height_m", positive=True)
    angle = p.quantity("wedge.angle_deg", positive=True)
    if not 0.0 < angle < np.pi / 2:
        raise VehicleParameterError(f"{p.source}: wedge.angle_deg must be in (0, 90)")
    nest_top = p.quantity("springs.bolster_nest.top_height_m", positive=True)
    for side, sign in SIDES:
        base = np.array([x_centre, sign * y_sf, nest_top - height])
        b.add_spring(
            f"{tag}.nest_{side}",
            idx[f"side_frame_{side}"],
            idx["bolster"],
            base,
            k_nest,
            nest_preload,
        )
    pair_sf = contact_pair(p, "wedge_side_frame")
    pair_b = contact_pair(p, "wedge_bolster")
    inset = p.quantity("wedge.point_inset_fraction", nonnegative=True)
    for name, fx, sy in WEDGE_NAMES:
        wedge = idx[f"wedge_{name}"]
        side_frame = idx["side_frame_l" if sy > 0 else "side_frame_r"]
        centre = b.centre(wedge)
        base = centre + np.array([0.0, 0.0, -face_h / 3.0 - height])
        b.add_spring(f"{tag}.wedge_spring_{name}", side_frame, wedge, base, k_wedge, wedge_preload)
        add_wedge_contacts(
            b.contacts,
            f"{tag}.wedge_{name}",
            wedge,
            side_frame,
            idx["bolster"],
            centre,
            b.centre(side_frame),
            b.centre(idx["bolster"]),
            fx,
            face_h,
            p.quantity("wedge.face_width_m", positive=True),
            angle,
            inset,
            p.quantity("wedge.side_wall_gap_mm", nonnegative=True),
            pair_sf,
            pair_b,
        )
    return idx


def bogie_centres(params: VehicleParameters) -> tuple[float, float]:
    half = 0.5 * params.quantity("geometry.bogie_centre_distance_m", positive=True)
    return half, -half


def build_tank_car(
    params: VehicleParameters, wheelsets_prescribed: bool = True
) -> tuple[MultibodySystem, RigidPart]:
    """The 19-body car. Returns (system, car-body structure part without cargo).

    ``wheelsets_prescribed``: in this issue the wheelsets are held on a rigid track (the
    wheel-rail contact of the next issue replaces this by forces on free wheelsets).
    """
    p = params
    b = _Builder(p)
    structure = body_part(
        p, "car_body", [0.0, 0.0, p.quantity("bodies.car_body.cg_height_m", positive=True)]
    )
    car = b.add_body("car_body", structure, "car_body")
    plate_height = p.quantity("centre_plate.height_m", positive=True)
    wheel_radius = p.quantity("geometry.wheel_radius_m", positive=True)
    half_base = 0.5 * p.quantity("geometry.wheelbase_m", positive=True)
    y_sf = p.quantity("geometry.side_frame_lateral_m", positive=True)
    axle_height = p.quantity("bodies.wheelset.cg_height_m", positive=True)
    if abs(axle_height - wheel_radius) > 1e-9:
        raise VehicleParameterError(
            f"{p.source}: bodies.wheelset.cg_height_m ({axle_height}) must equal "
            f"geometry.wheel_radius_m ({wheel_radius}): the axle sits at wheel-radius height "
            "on the track (SPEC 2.1)"
        )
    bogies = []
    for n, x_c in enumerate(bogie_centres(p), start=1):
        idx = add_bogie_suspension(b, n, x_c)
        for k, dx in enumerate((half_base, -half_base)):
            number = 2 * (n - 1) + k + 1
            idx[f"wheelset{k}"] = b.add_body(
                f"wheelset{number}",
                body_part(p, "wheelset", [x_c + dx, 0.0, axle_height]),
                "wheelset",
                spins=True,
            )
        bogies.append((n, x_c, idx))
    cp_pair = contact_pair(p, "centre_plate")
    seat_pair = centre_plate_seat_pair(p)
    sb_pair = contact_pair(p, "side_bearing")
    ad_pair = contact_pair(p, "adapter")
    crown_pair = adapter_crown_pair(p)
    crown_height = axle_height + p.quantity("adapter.height_above_axle_m", positive=True)
    for n, x_c, idx in bogies:
        bolster = idx["bolster"]
        add_centre_plate_contacts(
            b.contacts,
            f"bogie{n}",
            car,
            bolster,
            b.centre(car),
            b.centre(bolster),
            np.array([x_c, 0.0, plate_height]),
            p.quantity("centre_plate.diameter_m", positive=True),
            int(p.quantity("centre_plate.seat_points", positive=True)),
            p.quantity("centre_plate.rim_depth_m", nonnegative=True),
            seat_pair,
            cp_pair,
        )
        add_side_bearing_contacts(
            b.contacts,
            f"bogie{n}",
            car,
            bolster,
            b.centre(car),
            b.centre(bolster),
            x_c,
            p.quantity("side_bearing.lateral_m", positive=True),
            plate_height,
            p.quantity("side_bearing.gap_mm", nonnegative=True),
            sb_pair,
        )
        for k, dx in enumerate((half_base, -half_base)):
            wheelset = idx[f"wheelset{k}"]
            for side, sign in SIDES:
                frame = idx[f"side_frame_{side}"]
                add_adapter_contacts(
                    b.contacts,
                    f"{b.bodies[wheelset].name}.{side}",
                    frame,
                    wheelset,
                    b.centre(frame),
                    b.centre(wheelset),
                    np.array([x_c + dx, sign * y_sf, crown_height]),
                    p.quantity("adapter.pad_length_m", positive=True),
                    p.quantity("adapter.pad_width_m", positive=True),
                    p.quantity("adapter.clearance_longitudinal_mm", nonnegative=True),
                    p.quantity("adapter.clearance_lateral_mm", nonnegative=True),
                    ad_pair,
                    crown_pair,
                )
    prescribed = (
        [bd.name for bd in b.bodies if bd.kind == "wheelset"] if wheelsets_prescribed else []
    )
    system = b.build(prescribed)
    cargo = cargo_rigid_part(p)
    if cargo is not None:
        system.replace_body_mass("car_body", combine_rigid_parts([structure, cargo]))
    return system, structure


def build_bolster_rig(params: VehicleParameters) -> MultibodySystem:
    """One bogie's bolster with its four wedges between two prescribed side frames.

    The bolster carries half the car body (structure + rigid cargo) as a lumped mass at
    its centre of mass, as in the study's rig estimate f = sqrt((2Kb+4Kw)/(mb+mc/2))/2pi.
    """
    p = params
    b = _Builder(p)
    x_c = 0.0
    bolster_centre = np.array([x_c, 0.0, p.quantity("bodies.bolster.cg_height_m", positive=True)])
    bolster = body_part(p, "bolster", bolster_centre)
    car_mass = p.quantity("bodies.car_body.mass_kg", positive=True)
    cargo = cargo_rigid_part(p)
    if cargo is not None:
        car_mass += cargo.mass
    carried = RigidPart(bolster.mass + 0.5 * car_mass, bolster_centre, bolster.inertia)
    add_bogie_suspension(b, 1, x_c, carried)
    return b.build(["bogie1.side_frame_l", "bogie1.side_frame_r"])


def total_mass(params: VehicleParameters) -> float:
    """Sum of all 19 body masses plus the cargo (independent of the assembly)."""
    p = params
    mass = p.quantity("bodies.car_body.mass_kg", positive=True)
    cargo = cargo_rigid_part(p)
    if cargo is not None:
        mass += cargo.mass
    per_bogie = (
        p.quantity("bodies.bolster.mass_kg", positive=True)
        + 2 * p.quantity("bodies.side_frame.mass_kg", positive=True)
        + 4 * p.quantity("bodies.wedge.mass_kg", positive=True)
        + 2 * p.quantity("bodies.wheelset.mass_kg", positive=True)
    )
    return mass + 2 * per_bogie
