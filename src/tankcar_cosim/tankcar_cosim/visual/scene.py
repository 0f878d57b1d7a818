"""One frame of the visual channel from the data messages of one step. No ROS import.

Input: the records of step index k (TrackInput, and when the run has them VehicleState,
WheelRailContacts, SloshWrench; CargoProperties once) and the world pose of the car body
reference point (:class:`tankcar_cosim.visual.geometry.RouteTracker`). Output: the CDR
payloads of the visual topics (``VISUAL_TOPICS``), every header stamped ``stamp_ns`` (the
run's time in the bag's log-time epoch, :mod:`tankcar_cosim.log_epoch`).

What is drawn (``visualization_msgs/MarkerArray`` on ``/tankcar/visual/markers``, frame
``world``; display shapes at the nominal positions of SPEC 2.1, sizes in ``SHAPES``):

- ``car_body``: the underframe (box) and the tank (cylinder R x L of CargoProperties, else
  SPEC 2.1's 1.4 m x 12 m, translucent), axis 2.15 m above top of rail;
- ``free_surface``: per yaw section j (CargoProperties.section_position, length L/n) the
  liquid's free surface in the tank frame: at the points y_p across the width the height
  z0 + eta_j(y_p) above the axis, z0 = R (2 f - 1) (SPEC 3.1), eta_j the elevation
  reconstructed from the cargo node's shape table and the section's shape amplitudes
  (:mod:`tankcar_cosim.visual.free_surface`; at most ``SURFACE_DRAW_POINTS`` of the
  table's points), two triangles per section and interval; a model without a table (rigid
  cargo, a third party's) gives the chord between SloshWrench.wall_elevation_left/right;
- ``bolster`` (2), ``side_frame`` (4), ``wedge`` (8), ``wheelset`` (4 axles and 8 wheels);
- ``rail``: left and right rail (line strips at y = +/-0.75 m of the local route, cant
  applied) from 10 m behind the rear wheelset to 10 m past the front one, only when the
  channel has no centre line of the whole route (then the rails are drawn once, on
  ``/tankcar/visual/route``: :func:`route_markers`);
- ``contact_force``: per wheel an arrow of the rail's force on the wheel (lateral Y and
  vertical Q of WheelRailContacts, local track frame of the wheelset) from the contact
  point, ``FORCE_SCALE_M_PER_N`` long per newton (1 m per 100 kN);
- ``label``: a text with t, s, speed and the car body roll.

Standard-typed copies for plots: ``/tankcar/visual/car_body_pose`` (PoseStamped) and
``/tankcar/visual/body_poses`` (PoseArray, 19 bodies in VehicleState order), frame
``world``; ``/tankcar/visual/car_body_transform`` and ``/tankcar/visual/tank_transform``
(TransformStamped world -> ``car_body``, the car body frame drawn, and world -> ``tank``, O
with the car body's axes: a viewer can follow the car and place the wrench);
``/tankcar/visual/slosh_wrench`` (WrenchStamped, SloshWrench force/moment at O,
frame ``tank``: the car body axes at O); ``/tankcar/visual/wheel_unloading_ratio`` and
``/tankcar/visual/wheel_y_over_q`` (Float64MultiArray, wheels w1l..w4r: (Q - Q0)/Q0 and Y/Q,
NaN for a wheel with Q <= 0, lifted).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from tankcar_cosim.topics import (
    VISUAL_BODY_POSES_TOPIC,
    VISUAL_CAR_BODY_POSE_TOPIC,
    VISUAL_CAR_BODY_TRANSFORM_TOPIC,
    VISUAL_MARKERS_TOPIC,
    VISUAL_ROUTE_TOPIC,
    VISUAL_SLOSH_WRENCH_TOPIC,
    VISUAL_TANK_TRANSFORM_TOPIC,
    VISUAL_UNLOADING_TOPIC,
    VISUAL_Y_OVER_Q_TOPIC,
)
from tankcar_cosim.visual import ros_cdr
from tankcar_cosim.visual.free_surface import (
    FreeSurfaceError,
    SurfaceTable,
    mean_surface,
    surface_profiles,
)
from tankcar_cosim.visual.geometry import (
    BODY_NOMINAL,
    CAR_BODY_HEIGHT_M,
    TANK_AXIS_HEIGHT_M,
    axis_quaternion,
    body_poses,
    cant_angle,
    local_route,
    quaternion_multiply,
    rotate,
)
from tankcar_cosim.visual.ros_cdr import Marker

WORLD_FRAME = "world"
TANK_FRAME = "tank"
MARKERS_TOPIC = VISUAL_MARKERS_TOPIC
BODY_POSES_TOPIC = VISUAL_BODY_POSES_TOPIC
CAR_BODY_POSE_TOPIC = VISUAL_CAR_BODY_POSE_TOPIC
SLOSH_WRENCH_TOPIC = VISUAL_SLOSH_WRENCH_TOPIC
CAR_BODY_TRANSFORM_TOPIC = VISUAL_CAR_BODY_TRANSFORM_TOPIC
TANK_TRANSFORM_TOPIC = VISUAL_TANK_TRANSFORM_TOPIC
CAR_BODY_FRAME = "car_body"
UNLOADING_TOPIC = VISUAL_UNLOADING_TOPIC
Y_OVER_Q_TOPIC = VISUAL_Y_OVER_Q_TOPIC
ROUTE_TOPIC = VISUAL_ROUTE_TOPIC
#: topic -> (type, frame id of its header; "" for a type without header)
VISUAL_TOPICS: dict[str, tuple[str, str]] = {
    MARKERS_TOPIC: ("visualization_msgs/msg/MarkerArray", WORLD_FRAME),
    BODY_POSES_TOPIC: ("geometry_msgs/msg/PoseArray", WORLD_FRAME),
    CAR_BODY_POSE_TOPIC: ("geometry_msgs/msg/PoseStamped", WORLD_FRAME),
    CAR_BODY_TRANSFORM_TOPIC: ("geometry_msgs/msg/TransformStamped", WORLD_FRAME),
    TANK_TRANSFORM_TOPIC: ("geometry_msgs/msg/TransformStamped", WORLD_FRAME),
    SLOSH_WRENCH_TOPIC: ("geometry_msgs/msg/WrenchStamped", TANK_FRAME),
    UNLOADING_TOPIC: ("std_msgs/msg/Float64MultiArray", ""),
    Y_OVER_Q_TOPIC: ("std_msgs/msg/Float64MultiArray", ""),
}
#: topics written once per run (latched: transient local in the bag's QoS metadata)
LATCHED_VISUAL_TOPICS: dict[str, tuple[str, str]] = {
    ROUTE_TOPIC: ("visualization_msgs/msg/MarkerArray", WORLD_FRAME),
}
#: at most this many of the shape table's points are drawn across the width
SURFACE_DRAW_POINTS = 21
WHEEL_LABEL = "w1l,w1r,w2l,w2r,w3l,w3r,w4l,w4r"
FORCE_SCALE_M_PER_N = 1.0e-5  # 1 m per 100 kN
RAIL_HALF_SPACING_M = 0.75  # SPEC 2.1: contact points about 1.5 m apart
RAIL_MARGIN_M = 10.0
WHEEL_RADIUS_M = 0.475  # SPEC 2.1
DEFAULT_TANK_RADIUS_M = 1.4  # SPEC 2.1
DEFAULT_TANK_LENGTH_M = 12.0
#: display sizes (x, y, z) [m] of the shapes; the real car's are in SPEC 2.1
SHAPES = {
    "underframe": (13.5, 2.6, 0.35),
    "bolster": (0.35, 2.5, 0.3),
    "side_frame": (2.6, 0.2, 0.35),
    "wedge": (0.16, 0.18, 0.18),
    "axle": (0.16, 0.16, 1.5),
    "wheel": (2 * WHEEL_RADIUS_M, 2 * WHEEL_RADIUS_M, 0.14),
}
UNDERFRAME_Z_M = 1.25 - CAR_BODY_HEIGHT_M  # underframe centre 1.25 m above top of rail
COLORS = {
    "car_body": (0.55, 0.58, 0.62, 1.0),
    "tank": (0.75, 0.78, 0.82, 0.35),
    "free_surface": (0.15, 0.45, 0.95, 0.9),
    "bolster": (0.85, 0.45, 0.15, 1.0),
    "side_frame": (0.25, 0.25, 0.3, 1.0),
    "wedge": (0.95, 0.8, 0.1, 1.0),
    "wheelset": (0.4, 0.4, 0.42, 1.0),
    "rail": (0.7, 0.7, 0.72, 1.0),
    "contact_force": (0.9, 0.1, 0.1, 1.0),
    "flange_force": (1.0, 0.0, 1.0, 1.0),
    "label": (1.0, 1.0, 1.0, 1.0),
}
_QUARTER_Y = axis_quaternion(1, math.pi / 2)  # cylinder axis (marker z) along x
_QUARTER_X = axis_quaternion(0, math.pi / 2)  # cylinder axis along y


@dataclass
class StepRecords:
    """The decoded records of one step index (None: the run has no such topic)."""

    track_input: Any
    vehicle_state: Any = None
    wheel_rail: Any = None
    slosh_wrench: Any = None
    cargo: Any = None
    #: the cargo's free-surface shapes (None: the chord between the wall elevations)
    surface_table: SurfaceTable | None = None
    #: False when the route's rails are drawn once (ROUTE_TOPIC), not around the car
    local_rails: bool = True
    #: shown in the label: why something is drawn in a simpler form
    note: str = ""


def _tuple(values) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def _tank(cargo) -> tuple[float, float, float | None, np.ndarray | None]:
    """Radius, length, fill ratio and section centres of the tank (SPEC 2.1 without cargo)."""
    if cargo is None:
        return DEFAULT_TANK_RADIUS_M, DEFAULT_TANK_LENGTH_M, None, None
    radius = float(cargo.radius) or DEFAULT_TANK_RADIUS_M
    length = float(cargo.length) or DEFAULT_TANK_LENGTH_M
    return radius, length, float(cargo.fill_ratio), np.asarray(cargo.section_position, float)


def free_surface_triangles(
    length: float,
    z0: float,
    section_position: np.ndarray,
    point_y: np.ndarray,
    elevation: np.ndarray,
) -> np.ndarray:
    """Points (tank frame, origin O) of the free surface of n sections, each L/n long at
    x_j: over every interval (y_p, y_p+1) two triangles of the quad at heights
    z0 + eta_j(y_p) (``elevation`` (n, P)), x_j -/+ L/(2n); 6 (P - 1) points per section."""
    elevation = np.atleast_2d(np.asarray(elevation, dtype=float))
    count, points = elevation.shape
    positions = np.asarray(section_position, dtype=float)
    if positions.size != count:
        positions = np.zeros(count)
    half = 0.5 * length / count
    y = np.broadcast_to(np.asarray(point_y, dtype=float), (count, points))
    z = z0 + elevation
    x_rear = np.broadcast_to((positions - half)[:, None], (count, points))
    x_front = np.broadcast_to((positions + half)[:, None], (count, points))
    rear = np.stack((x_rear, y, z), axis=-1)  # (n, P, 3)
    front = np.stack((x_front, y, z), axis=-1)
    # quad (rear p, front p, front p+1, rear p+1) as two triangles, counter-clockwise from +z
    corners = (
        rear[:, :-1],
        front[:, :-1],
        front[:, 1:],
        rear[:, :-1],
        front[:, 1:],
        rear[:, 1:],
    )
    return np.stack(corners, axis=2).reshape(-1, 3)


def drawn_surface(
    table: SurfaceTable | None, radius: float, fill_ratio: float, wrench
) -> tuple[np.ndarray, np.ndarray, str]:
    """(y, eta, note) of one SloshWrench as drawn: at most SURFACE_DRAW_POINTS of the
    table's points (both walls kept); the chord and a note naming the field when the
    wrench's amplitudes do not fit the table."""
    _, half_width = mean_surface(radius, fill_ratio)
    note = ""
    try:
        y, eta = surface_profiles(table, half_width, wrench)
    except FreeSurfaceError as error:
        y, eta = surface_profiles(None, half_width, wrench)
        note = f"free surface drawn as the chord: {error}"
    if y.size > SURFACE_DRAW_POINTS:
        keep = np.unique(np.round(np.linspace(0, y.size - 1, SURFACE_DRAW_POINTS)).astype(int))
        y, eta = y[keep], eta[:, keep]
    return y, eta, note


def rail_lines(x, y, heading, cant) -> tuple[np.ndarray, np.ndarray]:
    """(left, right) rail polylines (k, 3) at +/-0.75 m along the canted track frame's y
    axis from centre-line points (x, y) at top of rail."""
    x = np.asarray(x, dtype=float)
    frame = quaternion_multiply(
        axis_quaternion(2, np.asarray(heading, dtype=float)),
        axis_quaternion(0, cant_angle(cant)),
    )
    centre = np.column_stack((x, np.asarray(y, dtype=float), np.zeros_like(x)))
    lateral = rotate(frame, np.array([0.0, 1.0, 0.0]))  # the quaternion's y column
    return centre + RAIL_HALF_SPACING_M * lateral, centre - RAIL_HALF_SPACING_M * lateral


def _rail_markers(left: np.ndarray, right: np.ndarray) -> list[Marker]:
    return [
        Marker(
            "rail",
            index,
            ros_cdr.LINE_STRIP,
            scale=(0.07, 0.0, 0.0),
            color=COLORS["rail"],
            points=rail,
        )
        for index, rail in enumerate((left, right))
    ]


def route_markers(centre_line: dict, stamp_ns: int) -> bytes:
    """ROUTE_TOPIC's MarkerArray: the two rails (ns ``rail``, ids 0 left, 1 right) of the
    whole route from its centre line (``s``, ``x``, ``y``, ``heading``, ``cant`` in the
    world frame, tankcar_track.route_centre_line)."""
    left, right = rail_lines(
        centre_line["x"], centre_line["y"], centre_line["heading"], centre_line["cant"]
    )
    return ros_cdr.marker_array(_rail_markers(left, right), stamp_ns, WORLD_FRAME)


def wheel_ratios(wheel_rail) -> tuple[list[float], list[float]]:
    """(Q - Q0)/Q0 [4.18] and Y/Q per wheel (NaN where Q <= 0: the wheel has lifted; NaN
    unloading only for a non-positive static load, which the vehicle never publishes)."""
    lateral = np.asarray(wheel_rail.lateral_force, float)
    vertical = np.asarray(wheel_rail.vertical_force, float)
    static = np.asarray(wheel_rail.static_vertical_force, float)
    unloading = np.full(8, np.nan)
    y_over_q = np.full(8, np.nan)
    loaded, lifted = static > 0.0, vertical > 0.0
    unloading[loaded] = (vertical[loaded] - static[loaded]) / static[loaded]
    y_over_q[lifted] = lateral[lifted] / vertical[lifted]
    return unloading.tolist(), y_over_q.tolist()


def build_frame(
    records: StepRecords, pose: tuple[float, float, float], stamp_ns: int
) -> list[tuple[str, bytes]]:
    """The visual topics of one step as (topic, CDR payload), in VISUAL_TOPICS order."""
    track = records.track_input
    point_s = np.asarray(track.s, float)
    route = local_route(point_s, track.curvature, track.cant, pose, RAIL_MARGIN_M, RAIL_MARGIN_M)
    state = records.vehicle_state
    poses = body_poses(route, point_s, None if state is None else state.position)
    markers: list[Marker] = []
    out: list[tuple[str, bytes]] = []
    surface_note = records.note
    radius, length, fill_ratio, sections = _tank(records.cargo)

    if records.local_rails:  # the local route, cant applied about the centre line
        markers += _rail_markers(*rail_lines(route.x, route.y, route.heading, route.cant))

    body_q = poses.orientation
    body_p = poses.position
    if state is not None:
        car_q = body_q[0]
        car_p = body_p[0]
        markers.append(
            Marker(
                "car_body",
                0,
                ros_cdr.CUBE,
                _tuple(car_p + rotate(car_q, np.array([0.0, 0.0, UNDERFRAME_Z_M]))),
                _tuple(car_q),
                SHAPES["underframe"],
                COLORS["car_body"],
            )
        )
        tank_o = car_p + rotate(car_q, np.array([0.0, 0.0, TANK_AXIS_HEIGHT_M - CAR_BODY_HEIGHT_M]))
        markers.append(
            Marker(
                "car_body",
                1,
                ros_cdr.CYLINDER,
                _tuple(tank_o),
                _tuple(quaternion_multiply(car_q, _QUARTER_Y)),
                (2 * radius, 2 * radius, length),
                COLORS["tank"],
            )
        )
        wrench = records.slosh_wrench
        if wrench is not None and fill_ratio is not None and len(wrench.wall_elevation_left):
            point_y, elevation, frame_note = drawn_surface(
                records.surface_table, radius, fill_ratio, wrench
            )
            surface_note = "; ".join(n for n in (surface_note, frame_note) if n)
            markers.append(
                Marker(
                    "free_surface",
                    0,
                    ros_cdr.TRIANGLE_LIST,
                    _tuple(tank_o),
                    _tuple(car_q),
                    color=COLORS["free_surface"],
                    points=free_surface_triangles(
                        length, mean_surface(radius, fill_ratio)[0], sections, point_y, elevation
                    ),
                )
            )
        # every body at once (numpy), then plain lists for the encoder
        wheelsets = [b for b, nominal in enumerate(BODY_NOMINAL) if nominal[0] == "wheelset"]
        axle_q = quaternion_multiply(body_q[wheelsets], _QUARTER_X).tolist()
        hub_offsets = np.array([[0.0, RAIL_HALF_SPACING_M, 0.0], [0.0, -RAIL_HALF_SPACING_M, 0.0]])
        hubs = (
            body_p[wheelsets][:, None, :]
            + rotate(body_q[wheelsets][:, None, :], hub_offsets[None, :, :])
        ).tolist()
        positions, orientations = body_p.tolist(), body_q.tolist()
        counters: dict[str, int] = {}
        for body in range(1, len(positions)):
            kind = BODY_NOMINAL[body][0]
            index = counters.get(kind, 0)
            counters[kind] = index + 1
            if kind == "wheelset":
                markers.append(
                    Marker(
                        "wheelset",
                        3 * index,
                        ros_cdr.CYLINDER,
                        positions[body],
                        axle_q[index],
                        SHAPES["axle"],
                        COLORS["wheelset"],
                    )
                )
                for side_index in (0, 1):
                    markers.append(
                        Marker(
                            "wheelset",
                            3 * index + 1 + side_index,
                            ros_cdr.CYLINDER,
                            hubs[index][side_index],
                            axle_q[index],
                            SHAPES["wheel"],
                            COLORS["wheelset"],
                        )
                    )
                continue
            markers.append(
                Marker(
                    kind,
                    index,
                    ros_cdr.CUBE,
                    positions[body],
                    orientations[body],
                    SHAPES[kind],
                    COLORS[kind],
                )
            )

    contacts = records.wheel_rail
    if contacts is not None:
        wheel_s = np.repeat(point_s[:4], 2)
        x, y, heading, cant = route.at(wheel_s)
        frame = quaternion_multiply(
            axis_quaternion(2, heading), axis_quaternion(0, cant_angle(cant))
        )
        side = np.tile([RAIL_HALF_SPACING_M, -RAIL_HALF_SPACING_M], 4)
        start_local = np.column_stack((np.zeros(8), side, np.zeros(8)))  # on the rail
        force_local = np.column_stack(
            (
                np.zeros(8),
                np.asarray(contacts.lateral_force, float),
                np.asarray(contacts.vertical_force, float),
            )
        )
        base = np.column_stack((x, y, np.zeros(8)))
        start = base + rotate(frame, start_local)
        end = start + rotate(frame, force_local * FORCE_SCALE_M_PER_N)
        flange = np.asarray(contacts.flange_contact, bool)
        for wheel in range(8):
            markers.append(
                Marker(
                    "contact_force",
                    wheel,
                    ros_cdr.ARROW,
                    scale=(0.04, 0.09, 0.15),
                    color=COLORS["flange_force" if flange[wheel] else "contact_force"],
                    points=np.stack((start[wheel], end[wheel])),
                )
            )

    roll = "" if state is None else f", roll {math.degrees(state.car_body_roll):+.2f} deg"
    markers.append(
        Marker(
            "label",
            0,
            ros_cdr.TEXT_VIEW_FACING,
            (float(pose[0]), float(pose[1]), 5.0),  # above the car body point
            scale=(0.0, 0.0, 0.5),
            color=COLORS["label"],
            text=(
                f"t {track.t_ns * 1e-9:.2f} s, s {track.distance:.1f} m, "
                f"{track.speed * 3.6:.1f} km/h{roll}"
                + (f"\n{surface_note}" if surface_note else "")
            ),
        )
    )
    out.append((MARKERS_TOPIC, ros_cdr.marker_array(markers, stamp_ns, WORLD_FRAME)))
    if state is not None:
        poses_list = list(zip(body_p.tolist(), body_q.tolist(), strict=True))
        out.append((BODY_POSES_TOPIC, ros_cdr.pose_array(stamp_ns, WORLD_FRAME, poses_list)))
        out.append(
            (
                CAR_BODY_POSE_TOPIC,
                ros_cdr.pose_stamped(stamp_ns, WORLD_FRAME, *poses_list[0]),
            )
        )
        for topic, child, origin in (
            (CAR_BODY_TRANSFORM_TOPIC, CAR_BODY_FRAME, poses_list[0][0]),
            (TANK_TRANSFORM_TOPIC, TANK_FRAME, _tuple(tank_o)),
        ):
            out.append(
                (
                    topic,
                    ros_cdr.transform_stamped(
                        stamp_ns, WORLD_FRAME, child, origin, poses_list[0][1]
                    ),
                )
            )
    wrench = records.slosh_wrench
    if wrench is not None:
        out.append(
            (
                SLOSH_WRENCH_TOPIC,
                ros_cdr.wrench_stamped(
                    stamp_ns,
                    TANK_FRAME,
                    (wrench.force_x, wrench.force_y, wrench.force_z),
                    (wrench.moment_x, wrench.moment_y, wrench.moment_z),
                ),
            )
        )
    if contacts is not None:
        unloading, y_over_q = wheel_ratios(contacts)
        out.append((UNLOADING_TOPIC, ros_cdr.float64_multi_array(WHEEL_LABEL, unloading)))
        out.append((Y_OVER_Q_TOPIC, ros_cdr.float64_multi_array(WHEEL_LABEL, y_over_q)))
    return out
