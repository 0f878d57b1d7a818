"""The tank car running on the track: free wheelsets, wheel-rail forces, moving frame, cargo.

    car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded", "wheelrail": {...}})
    car.set_cargo_rigid_part(mass, centre_rel_O, inertia)     # CargoProperties, optional
    car.initialize()                                          # static equilibrium on the rails
    car.do_step(dt_s, track_input, tank_wrench=(F_tank, M_tank))   # TrackInput(k), SloshWrench(k)
    car.tank_motion(), car.wheel_rail(), car.vehicle_state()  # outputs at t_k+1 (plain dicts)

Frames (docs/vehicle_on_track.md): the core's reference frame is the track-following frame F
of the car body point (track_frame.py); wheel-rail quantities are in each wheelset's local
track frame; tank motion is absolute, in tank axes (TankMotion.msg).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from tankcar_cosim.messages import TankMotion, payload_fields
from tankcar_cosim.yaml_numbers import safe_load

from . import track_kernel
from .bodies import DOF_PER_BODY
from .integrator import INTEGRATORS
from .kinematics import angle_rates, cross3, rotation_matrices
from .params import VehicleParameterError, VehicleParameters, config_path
from .speed_guide import SpeedGuide
from .system import Kinematics, same_array
from .track_frame import (
    CAR_BODY_POINT,
    DEFAULT_RAIL_CENTRE_DISTANCE,
    FrameTransport,
    TrackFrame,
    local_rotations,
)
from .vehicle import DEFAULT_FAST_SUBSTEP_S, DEFAULT_SUBSTEP_S, TankCarVehicle
from .wheelrail import WheelRailContact
from .wheelrail.contact import KERNEL_STATUS, WheelRailInputError
from .wheelrail.result import RESULT_WIDTH, WHEEL_COLUMNS, ContactResult
from .wheelrail_coupling import WHEELSET_NAMES, WheelRailCoupling

CONFIG_KEYS = (
    "vehicle",
    "variant",
    "overrides",
    "integrator",
    "substep_s",
    "fast_substep_s",
    "wheelrail",
    "rail_inclination",
    "friction",
    "rail_centre_distance",
    "frame_window",
)
#: ``vehicle.integrator`` of a run (integrator.INTEGRATORS) and the default ``substep_s`` of
#: each. The multi-rate step passes the accuracy guard against the reference but not yet the
#: frictionless energy test, so it is an option, not the default (docs/vehicle.md,
#: "Multi-rate step").
DEFAULT_INTEGRATOR = "symplectic_euler"
DEFAULT_SUBSTEPS = {"symplectic_euler": DEFAULT_SUBSTEP_S, "multirate": 5.0e-4}
#: Wheel-rail defaults of the tank-car studies (SPEC 2.6): no rail inclination, mu 0.25.
WHEELRAIL_DEFAULTS = {"rail_inclination": 0.0, "friction_tread": 0.25, "friction_flange": 0.25}
SIDE_SIGN = np.array([1.0, -1.0])  # left, right
WHEEL_SIDE_SIGN = np.tile(SIDE_SIGN, 4)  # w1l, w1r, ..., w4r
#: track_kernel.tank_motion's output order (TankMotion.msg fields but forward_speed).
TANK_MOTION_FIELDS = tuple(n for n in payload_fields(TankMotion) if n != "forward_speed")


def _zyx_angles(rotation: np.ndarray) -> np.ndarray:
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll), for (..., 3, 3)."""
    roll = np.arctan2(rotation[..., 2, 1], rotation[..., 2, 2])
    pitch = -np.arcsin(np.clip(rotation[..., 2, 0], -1.0, 1.0))
    yaw = np.arctan2(rotation[..., 1, 0], rotation[..., 0, 0])
    return np.stack([roll, pitch, yaw], axis=-1)


def vehicle_parameters(name: str, variant: str = "", overrides: dict | None = None):
    """Vehicle file (shipped name or path), a shipped variant file's own keys on top, then
    ``overrides`` (nested dict, e.g. {"geometry": {"bogie_centre_distance_m": 8.65}})."""
    path = Path(name)
    params = (
        VehicleParameters.from_file(path)
        if path.suffix in (".yaml", ".yml") or path.exists()
        else VehicleParameters.from_config(name)
    )
    if variant:
        with open(config_path(variant), encoding="utf-8") as handle:
            own = safe_load(handle) or {}
        if not isinstance(own, dict):
            raise VehicleParameterError(f"variant '{variant}': not a vehicle parameter file")
        own.pop("extends", None)  # its own keys only, on top of the chosen car
        own.pop("name", None)
        params = params.override(own)
    if overrides:
        if not isinstance(overrides, dict):
            raise VehicleParameterError("vehicle 'overrides' must be a mapping")
        params = params.override(overrides)
    return params


class TankCarOnTrack:
    """The 114-DoF car with free wheelsets on the rails of a route given by TrackInput."""

    def __init__(
        self,
        vehicle: TankCarVehicle,
        wheelrail: dict | None = None,
        rail_centre_distance: float = DEFAULT_RAIL_CENTRE_DISTANCE,
        frame_window: float | None = None,
    ):
        self.vehicle = vehicle
        system = vehicle.system
        self.system = system
        self.rolling_radius = vehicle.params.quantity("geometry.wheel_radius_m", positive=True)
        params = dict(WHEELRAIL_DEFAULTS)
        params.update(wheelrail or {})
        params.setdefault("nominal_rolling_radius", self.rolling_radius)
        self.contact = WheelRailContact(params)
        bodies = system.bodies
        self.wheelset_index = np.array([bodies.index(n) for n in WHEELSET_NAMES])
        ref = bodies.reference_position
        point_x = np.concatenate((ref[self.wheelset_index, 0], [0.0]))
        self.frame = TrackFrame(
            ref[:, 0], point_x, rail_centre_distance, system.gravity, frame_window=frame_window
        )
        self.transport = FrameTransport(system, self.frame)
        self.coupling = WheelRailCoupling(system, self.contact, self.frame, self.rolling_radius)
        self.guide = SpeedGuide(system)
        self.static_wheel_load: np.ndarray | None = None
        self.static_settlement: np.ndarray | None = None
        self.car_body = bodies.index("car_body")
        self._tank_axis_point = vehicle.tank_axis_point()
        self.step_count = 0
        self._evaluated_state = self._evaluated_rates = None
        self._fused: tuple | None = None
        #: run the sub-steps in the fused compiled loop (track_kernel.integrate_on_track);
        #: False: the Python sub-step loop with the three callbacks (the reference path)
        self.use_fused = bool(
            track_kernel.AVAILABLE and system.use_compiled and self.contact._kernel is not None
        )

    @classmethod
    def from_dict(cls, config: dict | None) -> TankCarOnTrack:
        """From the scenario's ``vehicle:`` section (keys: CONFIG_KEYS, docs)."""
        config = dict(config or {})
        unknown = sorted(set(config) - set(CONFIG_KEYS))
        if unknown:
            raise VehicleParameterError(
                f"vehicle configuration: unknown key(s) {', '.join(unknown)}; "
                f"known: {', '.join(CONFIG_KEYS)}"
            )
        integrator = config.get("integrator", DEFAULT_INTEGRATOR)
        if integrator not in INTEGRATORS:
            raise VehicleParameterError(
                f"vehicle parameter 'integrator' must be one of {', '.join(INTEGRATORS)}, "
                f"got {integrator!r}"
            )
        substep = config.get("substep_s", DEFAULT_SUBSTEPS[integrator])
        fast_substep = config.get("fast_substep_s", DEFAULT_FAST_SUBSTEP_S)
        for key, value in (("substep_s", substep), ("fast_substep_s", fast_substep)):
            if not (
                isinstance(value, (int, float))
                and not isinstance(value, bool)
                and math.isfinite(value)
                and value > 0
            ):
                raise VehicleParameterError(f"vehicle parameter '{key}' must be > 0, got {value}")
        params = vehicle_parameters(
            str(config.get("vehicle", "tankcar_loaded")),
            str(config.get("variant", "") or ""),
            config.get("overrides"),
        )
        wheelrail = dict(config.get("wheelrail") or {})
        if "rail_inclination" in config:
            wheelrail["rail_inclination"] = config["rail_inclination"]
        if "friction" in config:
            mu = config["friction"]
            if not (isinstance(mu, (int, float)) and 0 < mu < 1):
                raise VehicleParameterError(
                    f"vehicle parameter 'friction' must be in (0, 1), got {mu}"
                )
            wheelrail["friction_tread"] = wheelrail["friction_flange"] = float(mu)
        rcd = config.get("rail_centre_distance", DEFAULT_RAIL_CENTRE_DISTANCE)
        window = config.get("frame_window")  # m; None: the bogie centre distance
        vehicle = TankCarVehicle(
            params,
            substep=float(substep),
            integrator=integrator,
            fast_substep=float(fast_substep),
        )
        return cls(vehicle, wheelrail, float(rcd), window)

    # ---- setup ---------------------------------------------------------------------------
    def set_cargo_rigid_part(self, mass, centre_tank_frame, inertia) -> None:
        """The rigid part of CargoProperties (before initialize): replaces the file's cargo."""
        inertia = np.asarray(inertia, float)
        if inertia.shape == (9,):
            inertia = inertia.reshape(3, 3)
        self.vehicle.set_cargo_rigid_part(
            float(mass), np.asarray(centre_tank_frame, float), inertia
        )

    def initialize(self) -> dict:
        """Static equilibrium with the wheelsets on the rails, at rest, t = 0.

        The core's equilibrium is found with the wheelsets held at the just-touching height;
        then each wheelset's Hertz settlement delta_i (sum of Q equal to the wheelset's load,
        Q ~ delta^1.5) is solved, every body is lowered by the mean settlement and each
        wheelset by its own, and the wheelsets are freed.
        """
        vehicle = self.vehicle
        vehicle.initialize()
        loads = vehicle.wheelset_loads()
        settlement = np.full(4, 1e-4)
        pose = np.zeros((4, 6))
        for _ in range(30):
            pose[:, 2] = -settlement
            result = self.contact.evaluate(pose, np.zeros((4, 6)), 0.0, None)
            q_sum = result.vertical_force.sum(axis=1)
            settlement *= (loads / q_sum) ** (2.0 / 3.0)
            if np.max(np.abs(q_sum / loads - 1.0)) < 1e-10:
                break
        integ = vehicle.integrator
        qb = integ.q.reshape(-1, DOF_PER_BODY)
        qb[:, 2] -= settlement.mean()
        qb[self.wheelset_index, 2] += settlement.mean() - settlement
        self.static_settlement = settlement
        self.system.set_prescribed([])
        self.system.frame_transport = self.transport
        self.system.external_force_sources.append(self.guide)
        self.system.external_force_sources.append(self.coupling)
        vehicle.q_static = integ.q.copy()
        self.coupling.evaluate(integ.t, self._kinematics())
        self.static_wheel_load = self.coupling.last_result.vertical_force.reshape(-1).copy()
        return self.outputs()

    def _kinematics(self):
        integ = self.vehicle.integrator
        return Kinematics(self.system, integ.q, integ.u)

    # ---- stepping ------------------------------------------------------------------------
    def do_step(self, t_span: float, track_input, tank_wrench=None) -> dict:
        """Integrate over [t_k, t_k + t_span] with TrackInput(k) and the tank wrench (held)."""
        integ = self.vehicle.integrator
        if integ is None:
            raise RuntimeError("call initialize() before do_step()")
        # the sub-step path is the flag's choice; the fused loop computes the car's own
        # three force terms only, so anything else attached is an error there, not ignored
        system = self.system
        if self.use_fused and not self._own_callbacks_only():
            raise RuntimeError(
                "the fused on-track loop (use_fused) computes the car's own speed guide, "
                "wheel-rail forces and frame transport only; another external force source "
                "or frame transport is attached: set use_fused = False to run the Python "
                "sub-step loop with every callback"
            )
        system.forget_evaluation()  # the frame (a force callback's state) changes now
        first = not self.frame.started
        omega_before = None if first else self.frame.omega(integ.t)
        self.frame.start_step(integ.t, track_input)
        if omega_before is not None:
            self._keep_absolute_velocities(omega_before - self.frame.omega(integ.t))
        if first:  # start rolling: the equilibrium was found at rest
            integ.u.reshape(-1, DOF_PER_BODY)[self.wheelset_index, 4] = (
                self.frame.speed / self.rolling_radius
            )
        if tank_wrench is not None:
            self.vehicle.set_tank_wrench(*tank_wrench)
        system.compiled_loop = self._fused_substeps if self.use_fused else None
        self.vehicle.do_step(t_span)
        self.step_count += 1
        return self.outputs()

    def _own_callbacks_only(self) -> bool:
        system = self.system
        return (
            system.frame_transport is self.transport
            and len(system.external_force_sources) == 2
            and system.external_force_sources[0] is self.guide
            and system.external_force_sources[1] is self.coupling
        )

    def _fused_substeps(self, count: int, h: float, q, u, t_start: float, t_end: float) -> None:
        """``system.compiled_loop``: the macro step's sub-steps in track_kernel's fused loop
        (same sequence as the Python loop with the three callbacks); its final evaluation
        (dt = 0, at t_end) is kept for the outputs: ``system.remember_evaluation`` for the
        tank motion, ``coupling.last_result`` for WheelRailContacts."""
        system, contacts = self.system, self.system.contacts
        if not system.free.all():
            raise RuntimeError("fused on-track loop: every body must be free (no prescribed)")
        kern = self.contact._kernel
        multirate = system.multirate_arrays(self.vehicle.integrator.fast_cycles(h))
        end, guide = self._fused_arrays()
        status, step = track_kernel.integrate_on_track(
            count,
            h,
            q,
            u,
            float(t_start),
            float(t_end),
            system.body_arrays(),
            system.kernel_model_arrays(),
            contacts.stretch,
            contacts.slipping,
            system.external_wrench,
            self.frame.compiled_arrays(),
            (self.coupling.index, self.coupling.nominal_x, self.coupling.rolling_radius),
            (kern.table, kern.consts, kern.hertz_table, kern.kalker_table, kern.cells, kern.strips),
            guide,
            multirate,
            tuple(end.values()),
        )
        if status != 0:
            raise WheelRailInputError(
                f"{KERNEL_STATUS[status]} contains NaN or inf at sub-step {step} of the step "
                f"from t = {t_start:.6f} s (integration diverged?)"
            )
        contact_result = dict(
            point=end["point"],
            normal_force=end["normal_force"],
            friction=end["friction"],
            new_stretch=end["new_stretch"],
            new_slipping=end["new_slipping"],
            energy=float(end["energy"][0]),
        )
        spring_result = dict(energy=0.0, wrench_local=end["spring_wrench"], point=None)
        # the integrator's do_step sets t = t_end after this call: remember at t_end
        system.remember_evaluation(
            t_end, q, u, 0.0, (end["wrench"], contact_result, spring_result), end["rotation"]
        )
        coupling = self.coupling
        coupling.last_result = ContactResult(end["contact"], end["pose"])
        coupling.last_time = t_end
        coupling.last_inputs = coupling.last_rotation = None
        self._evaluated_state, self._evaluated_rates = q.copy(), u.copy()

    def _fused_arrays(self) -> tuple:
        """(end arrays, guide row) of the fused loop, made once per car. The end arrays are
        the loop's final evaluation, which the outputs read (``remember_evaluation``,
        ``coupling.last_result``): they hold the last step's and are overwritten by the
        next one."""
        if self._fused is None:
            system = self.system
            nb, n, w = system.bodies.count, system.contacts.count, self.wheelset_index.size
            end = dict(
                wrench=np.empty((nb, 6)),
                rotation=np.empty((nb, 3, 3)),
                contact=np.empty((w, RESULT_WIDTH)),
                pose=np.empty((w, 6)),
                normal_force=np.empty(n),
                friction=np.empty((n, 2)),
                point=np.empty((n, 3)),
                new_stretch=np.empty((n, 2)),
                new_slipping=np.empty(n, dtype=np.bool_),
                spring_wrench=np.empty((system.springs.count, 6)),
                energy=np.empty(1),
            )
            self._fused = (end, np.empty(len(track_kernel.GUIDE_FIELDS)))
        guide, row = self.guide, self._fused[1]
        row[:] = (guide.index, guide._reference_x, guide.stiffness, guide.damping)
        return self._fused

    def _keep_absolute_velocities(self, omega_change: np.ndarray) -> None:
        """The frame's rotation rate Omega jumps where curvature or cant rate jumps (switch
        points, transition ends). Absolute velocities v_F + Omega x r + v_rel and angular
        velocities Omega + w_rel must not: v_rel += dOmega x r, w_rel += R^T dOmega with
        dOmega = Omega_before - Omega_after (no spurious impulse on the car)."""
        if not np.any(omega_change):
            return
        integ = self.vehicle.integrator
        kin = self._kinematics()
        ub = integ.u.reshape(-1, DOF_PER_BODY)
        ub[:, :3] += cross3(omega_change, kin.position)
        ub[:, 3:] += np.einsum("nji,j->ni", kin.rotation, omega_change)

    def outputs(self) -> dict:
        integ = self.vehicle.integrator
        return dict(t=integ.t, q=integ.q.reshape(-1, DOF_PER_BODY).copy(), u=integ.u.copy())

    # ---- outputs -------------------------------------------------------------------------
    def tank_motion(self) -> dict:
        """TankMotion.msg quantities at the current time (absolute, tank axes, no gravity).

        With ``use_fused``: track_kernel.tank_motion on the forces of the current state (the
        fused loop's final evaluation when the state is the step's end); otherwise
        ``tank_motion_reference`` (same equations in numpy, through vehicle.tank_motion)."""
        if not self.use_fused:
            return self.tank_motion_reference()
        integ = self.vehicle.integrator
        system = self.system
        wrench = system.evaluated_wrench(integ.t, integ.q, integ.u, 0.0)
        self._evaluated_state, self._evaluated_rates = integ.q.copy(), integ.u.copy()
        bodies = system.bodies
        out = np.empty(12)
        track_kernel.tank_motion(
            self.car_body,
            integ.q,
            integ.u,
            wrench,
            bodies.mass,
            bodies.inertia,
            bodies.inertia_inverse,
            bodies.reference_position,
            self._tank_axis_point,
            self._time_in_step(integ.t),
            self.frame.compiled_arrays()[0],
            out,
        )
        values = dict(zip(TANK_MOTION_FIELDS, out.tolist(), strict=True))
        values["forward_speed"] = self.frame.speed + self.frame.acceleration * self._time_in_step(
            integ.t
        )
        return values

    def _time_in_step(self, t: float) -> float:
        """tau = t - t_k of the frame (TrackFrame.state)."""
        return t - self.frame.t0 if self.frame.started else 0.0

    def tank_motion_reference(self) -> dict:
        """TankMotion.msg quantities (the numpy reference of ``tank_motion``)."""
        st = self.frame.state(self.vehicle.integrator.t)
        rel = self.vehicle.tank_motion()  # relative to F; includes the transport forces
        integ = self.vehicle.integrator
        self._evaluated_state, self._evaluated_rates = integ.q.copy(), integ.u.copy()
        rot = rotation_matrices(rel["angles"][None])[0]
        omega, omega_dot = st["omega"], st["omega_dot"]
        r, v = rel["position"], rot @ rel["velocity_tank"]
        a_transport = (
            st["origin_acceleration"]
            + cross3(omega_dot, r)
            + cross3(omega, cross3(omega, r))
            + 2.0 * cross3(omega, v)
        )
        acceleration = rel["acceleration_tank"] + rot.T @ a_transport
        omega_b = rot.T @ omega
        angular_velocity = rel["angular_velocity_body"] + omega_b
        angular_acceleration = (
            rel["angular_acceleration_body"]
            + rot.T @ omega_dot
            - cross3(rel["angular_velocity_body"], omega_b)
        )
        phi_c = st["frame_cant_angle"]  # F's roll from the horizontal
        absolute = local_rotations(np.array([phi_c]), np.zeros(1))[0] @ rot
        roll, pitch, yaw = _zyx_angles(absolute)
        yaw -= st["point_d_psi"][CAR_BODY_POINT]  # from the track tangent at O, not from F
        return dict(
            longitudinal_acceleration=float(acceleration[0]),
            lateral_acceleration=float(acceleration[1]),
            vertical_acceleration=float(acceleration[2]),
            roll=float(roll),
            pitch=float(pitch),
            yaw=float(yaw),
            roll_rate=float(angular_velocity[0]),
            pitch_rate=float(angular_velocity[1]),
            yaw_rate=float(angular_velocity[2]),
            roll_acceleration=float(angular_acceleration[0]),
            pitch_acceleration=float(angular_acceleration[1]),
            yaw_acceleration=float(angular_acceleration[2]),
            forward_speed=float(st["speed"]),
        )

    def wheel_rail(self) -> dict:
        """WheelRailContacts.msg quantities: forces of the rail on the wheel, local track
        frame, Y positive left, Q positive up; wheels w1l, w1r, ..., w4r."""
        integ = self.vehicle.integrator
        coupling = self.coupling
        if (
            coupling.last_time == integ.t
            and self._evaluated_state is not None
            and same_array(self._evaluated_state, integ.q)
            and same_array(self._evaluated_rates, integ.u)
        ):
            result = coupling.last_result  # tank_motion() evaluated this very state
        else:
            result, _ = coupling.evaluate(integ.t, self._kinematics())

        # per wheel (w1l, w1r, ..., w4r) columns of the packed result (wheelrail.result);
        # transposed copy: one row per WHEEL_COLUMNS entry, wheels in message order
        table = result.wheel.reshape(-1, len(WHEEL_COLUMNS)).T.copy()
        column = {name: table[k] for k, name in enumerate(WHEEL_COLUMNS)}
        pose = result.pose
        return dict(
            # the module's Y is the wheel on the rail toward the field side: rail on wheel,
            # +y, is -Y on the left wheel and +Y on the right one
            lateral_force=-column["lateral_force"] * WHEEL_SIDE_SIGN,
            # the module's Q is the wheel on the rail, downward: the same number upward
            vertical_force=column["vertical_force"],
            static_vertical_force=self.static_wheel_load.copy(),
            normal_force=column["normal_force"],
            longitudinal_creep_force=column["longitudinal_creep_force"],
            lateral_creep_force=column["lateral_creep_force"],
            contact_angle=column["contact_angle"],
            flange_contact=column["flange_contact"] > 0.5,
            longitudinal_creepage=column["longitudinal_creepage"],
            lateral_creepage=column["lateral_creepage"],
            spin_creepage=column["spin_creepage"],
            wheelset_lateral_displacement=pose[:, 1].copy(),
            wheelset_yaw=pose[:, 5].copy(),
            angle_of_attack=pose[:, 5].copy(),
        )

    def vehicle_state(self) -> dict:
        """VehicleState.msg quantities: every body relative to the local track frame at its
        nominal position (offset, heading and cant of the route there).

        With ``use_fused``: track_kernel.vehicle_state; otherwise ``vehicle_state_reference``
        (same equations in numpy)."""
        if not self.use_fused:
            return self.vehicle_state_reference()
        integ, frame = self.vehicle.integrator, self.frame
        tau = self._time_in_step(integ.t)
        a = frame.acceleration
        speed = frame.speed + a * tau
        distance = frame.distance + frame.speed * tau + 0.5 * a * tau * tau
        _, base, rate, accel, offsets = frame.compiled_arrays()
        bodies = self.system.bodies
        position = np.empty(bodies.dof)
        velocity = np.empty(bodies.dof)
        spin = np.empty(self.wheelset_index.size)
        lateral = track_kernel.vehicle_state(
            integ.q,
            integ.u,
            bodies.reference_position,
            bodies.spins,
            base,
            rate,
            accel,
            offsets,
            tau,
            self.wheelset_index,
            distance - frame.s_start,
            speed,
            self.rolling_radius,
            self.car_body,
            position,
            velocity,
            spin,
        )
        return dict(
            distance=float(distance),
            speed=float(speed),
            position=position,
            velocity=velocity,
            wheelset_spin_rate=spin,
            car_body_roll=float(position[6 * self.car_body + 3]),
            car_body_lateral_displacement=float(lateral),
        )

    def vehicle_state_reference(self) -> dict:
        """VehicleState.msg quantities (the numpy reference of ``vehicle_state``)."""
        integ = self.vehicle.integrator
        st = self.frame.state(integ.t)
        kin = self._kinematics()
        ref = self.system.bodies.reference_position
        rot_local = local_rotations(st["body_d_phi"], st["body_d_psi"])
        origin = np.zeros_like(ref)
        origin[:, 0] = ref[:, 0]
        origin[:, 1] = st["body_offset"]
        arm = kin.position - origin
        ref_local = ref.copy()
        ref_local[:, 0] = 0.0
        position = np.empty((ref.shape[0], 6))
        position[:, :3] = np.einsum("nji,nj->ni", rot_local, arm) - ref_local
        position[:, 3:] = _zyx_angles(np.einsum("nji,njk->nik", rot_local, kin.rotation))
        w_local = np.zeros_like(ref)
        w_local[:, 0] = st["body_d_phi_rate"]
        w_local[:, 2] = st["body_d_psi_rate"]
        origin_rate = np.zeros_like(ref)
        origin_rate[:, 1] = st["body_offset_rate"]
        velocity = np.empty_like(position)
        velocity[:, :3] = np.einsum(
            "nji,nj->ni", rot_local, kin.velocity - origin_rate - cross3(w_local, arm)
        )
        velocity[:, 3:] = angle_rates(kin.angles, kin.omega_body) - w_local
        ws = self.wheelset_index
        spin = kin.total_omega_body[ws, 1].copy()
        travelled = st["distance"] - self.frame.s_start
        qb = integ.q.reshape(-1, DOF_PER_BODY)
        position[ws, 4] = qb[ws, 4] - travelled / self.rolling_radius
        velocity[ws, 4] = spin - st["speed"] / self.rolling_radius
        i = self.car_body
        point = kin.position[i] + kin.rotation[i] @ (-ref[i])  # reference point, rail top
        lateral = (rot_local[i].T @ (point - origin[i]))[1]
        return dict(
            distance=float(st["distance"]),
            speed=float(st["speed"]),
            position=position.reshape(-1),
            velocity=velocity.reshape(-1),
            wheelset_spin_rate=spin,
            car_body_roll=float(position[i, 3]),
            car_body_lateral_displacement=float(lateral),
        )
