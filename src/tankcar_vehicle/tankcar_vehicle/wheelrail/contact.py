"""Wheel-rail contact forces on whole wheelsets: the entry point the vehicle model calls.

``WheelRailContact(params).evaluate(pose, velocity, forward_speed, track)`` takes W wheelsets at
once (W = 4 for the tank car) and returns, per wheelset, the force and moment of both rails on
it (track-following frame, moment about the wheelset centre) and, per wheel and per contact,
the diagnostics of SPEC 2.6 (Y, Q, N, creep forces, creepages, contact angle, flange flag,
penetration). Each wheel has up to two contacts (tread zone, flange zone; see .geometry).

Per contact (SPEC 2.6; equations in the modules named):
1. geometry: table lookup (or direct search) at (y - e_rail, phi), mirrored for the right side;
   vertical gap g = g0(y, phi) + z - z_rail; elastic normal approach delta = -g cos(gamma) if
   g < 0, so a wheel lifts (N = 0) when the gap opens and can climb its flange (.geometry,
   .contact_table);
2. Hertz: A = cos(gamma - phi) / (2 r) (wheel in the rolling direction, straight rail),
   B = (k_wheel + k_rail) / 2 across, each profile's curvature averaged over +/-
   ``curvature_smoothing`` of arc around the point (.geometry.patch_mean_curvature), N(delta),
   semi-axes a, b (.hertz);
3. Kalker's C11, C22, C23 at a/b and nu (.kalker);
4. creepages from the kinematics (.creepage);
5. tangential forces by the creep law ``creep_law``, saturated at mu N: FASTSIM (.fastsim,
   default) or FaStrip (.fastrip);
6. force on the wheel F = N n + Fx e1 + Fy e2, moment (P - C) x F + Mz n.

There is no internal state: both creep laws are steady-state, so evaluate() is a pure function
of its inputs and may be called at any integrator sub-step.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, fields
from fractions import Fraction
from functools import lru_cache
from pathlib import Path

import numpy as np

from tankcar_cosim.units import MM

from .contact_table import ContactTable, TableGrid
from .creepage import angular_velocity, centre_velocity, creepages
from .fastrip import fastrip
from .fastsim import fastsim
from .geometry import ZONE_FLANGE, GeometryParameters, SideGeometry
from .hertz import HertzSolver, curvature_ratio_of_eccentricity
from .kalker import ASPECT_RATIO_MAX, ASPECT_RATIO_MIN, KalkerCoefficients
from .profiles import (
    UIC60_CROWN_HALF_WIDTH_SPEC_MM,
    Profile,
    S1002Profile,
    UIC60Profile,
    read_simpack_profile,
)
from .result import pack

#: Creep laws of ``WheelRailParameters.creep_law``; the index is the compiled kernel's law code.
CREEP_LAWS = ("fastsim", "fastrip")

POSE_FIELDS = ("x", "y", "z", "roll", "pitch", "yaw")  # m, m, m, rad, rad, rad
VELOCITY_FIELDS = ("x_rate", "y_rate", "z_rate", "roll_rate", "spin_rate", "yaw_rate")
TRACK_FIELDS = (
    "rail_lateral_left",  # lateral position of the left rail (alignment), m, +y
    "rail_lateral_right",
    "rail_vertical_left",  # vertical position of the left rail (level), m, +z
    "rail_vertical_right",
    "rail_lateral_rate_left",  # d/dt of the above under the moving wheelset, m/s
    "rail_lateral_rate_right",
    "rail_vertical_rate_left",
    "rail_vertical_rate_right",
    "curvature",  # 1/m, positive for a left-hand curve
)
SIDES = ("left", "right")
#: Kernel status codes: which input held a NaN or inf.
KERNEL_STATUS = {1: "wheelset_pose", 2: "wheelset_velocity", 3: "forward_speed", 4: "track_inputs"}
SIDE_SIGN = np.array([1.0, -1.0])


class WheelRailParameterError(ValueError):
    """A wheel-rail parameter is missing, unknown or out of range (named in the message)."""


class WheelRailInputError(ValueError):
    """An evaluate() input has the wrong shape or is not finite (named in the message)."""


def parse_inclination(value, name: str = "rail_inclination") -> float:
    """Rail inclination as a number (0.025) or a string "1/40", "1:40", "0"; ``name`` is the
    parameter named in the error."""
    if isinstance(value, str):
        text = value.strip().replace(":", "/")
        try:
            number = float(Fraction(text))
        except (ValueError, ZeroDivisionError) as error:
            raise WheelRailParameterError(
                f"{name}: cannot read {value!r} (use e.g. 1/40 or 0.025)"
            ) from error
    else:
        try:
            number = float(value)
        except (TypeError, ValueError) as error:
            raise WheelRailParameterError(f"{name}: cannot read {value!r}") from error
    if not 0.0 <= number <= 0.2:
        raise WheelRailParameterError(f"{name} must be in [0, 0.2], got {value!r}")
    return number


@dataclass
class WheelRailParameters:
    """Parameters of the contact module; keys of the YAML block, SI unless suffixed."""

    wheel_profile: str = "S1002"  # "S1002" or a path to a SIMPACK .prw file
    # "UIC60" (= "60E1", the Manchester benchmark rail), "UIC60-SPEC" (SPEC 2.6's printed arc
    # ends) or a path to a SIMPACK .prr file
    rail_profile: str = "UIC60"
    # Right-hand pair if it differs (measured/worn profiles), each in its own side's profile
    # frame (q toward that side's field side); None: the mirror image of the left pair.
    right_wheel_profile: str | None = None
    right_rail_profile: str | None = None
    rail_inclination: float = 1.0 / 40.0
    # Cant already in the rail profile file's points (e.g. "1/40" for MBench_UIC60_v3.prr),
    # turned back on reading (both rails); rail_inclination is then the inclination as laid.
    rail_profile_inclination: float = 0.0
    gauge: float = 1.435
    back_to_back: float = 1.360
    nominal_rolling_radius: float = 0.475
    friction_tread: float = 0.25
    friction_flange: float = 0.25
    young_modulus: float = 210.0e9
    poisson_ratio: float = 0.28
    # Tangential contact law: "fastsim" (FASTSIM, .fastsim) or "fastrip" (FaStrip, .fastrip),
    # each with its own grid of cells along the rolling direction and strips across.
    creep_law: str = "fastsim"
    fastsim_cells: int = 10
    fastsim_strips: int = 10
    fastrip_cells: int = 10
    fastrip_strips: int = 6  # even: no strip on the line y = 0 of a pure spin
    minimum_speed: float = 1.0  # m/s, floor of the creepage reference speed
    # Half-length of the arc over which each profile's transverse curvature is averaged for
    # Hertz (GeometryParameters.curvature_smoothing, docs/wheelrail.md "Curvature across the
    # patch"): the semi-axis across the loaded car's tread patch at its static load.
    curvature_smoothing: float = 4.0 * MM
    use_table: bool = True
    table_lateral_max: float = 40.0 * MM
    table_lateral_step: float = 0.1 * MM
    table_roll_max: float = 0.05
    table_roll_step: float = 0.0025
    backend: str = "numba"  # "numba" (fast path) or "numpy" (reference)

    @classmethod
    def from_dict(cls, values: dict | None) -> WheelRailParameters:
        values = dict(values or {})
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise WheelRailParameterError(
                f"unknown wheel-rail parameter(s) {unknown}; known: {sorted(known)}"
            )
        params = cls(**values)
        params.validate()
        # A grid of the creep law not selected does nothing: say so rather than ignore it.
        defaults = cls()
        for law in CREEP_LAWS:
            if law == params.creep_law:
                continue
            for name in (f"{law}_cells", f"{law}_strips"):
                if name in values and values[name] != getattr(defaults, name):
                    warnings.warn(
                        f"wheel-rail parameter {name} = {values[name]!r} has no effect with "
                        f"creep_law {params.creep_law!r} (set creep_law: {law} to use it)",
                        stacklevel=2,
                    )
        return params

    def validate(self) -> None:
        self.rail_inclination = parse_inclination(self.rail_inclination)
        self.rail_profile_inclination = parse_inclination(
            self.rail_profile_inclination, "rail_profile_inclination"
        )
        positive = (
            "gauge",
            "back_to_back",
            "nominal_rolling_radius",
            "young_modulus",
            "minimum_speed",
            "table_lateral_max",
            "table_lateral_step",
            "table_roll_max",
            "table_roll_step",
        )
        value = self.curvature_smoothing
        if not (isinstance(value, int | float) and 0.0 <= value <= 20.0 * MM):
            raise WheelRailParameterError(
                f"curvature_smoothing must be in [0, 0.02] m, got {value!r}"
            )
        for name in positive:
            value = getattr(self, name)
            if not (isinstance(value, int | float) and np.isfinite(value) and value > 0):
                raise WheelRailParameterError(f"{name} must be a finite number > 0, got {value!r}")
        for name in ("friction_tread", "friction_flange"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and 0.0 <= value <= 2.0):
                raise WheelRailParameterError(f"{name} must be in [0, 2], got {value!r}")
        if not 0.0 <= self.poisson_ratio < 0.5:
            raise WheelRailParameterError(
                f"poisson_ratio must be in [0, 0.5), got {self.poisson_ratio!r}"
            )
        if self.creep_law not in CREEP_LAWS:
            raise WheelRailParameterError(
                f"creep_law must be one of {list(CREEP_LAWS)}, got {self.creep_law!r}"
            )
        for name in ("fastsim_cells", "fastsim_strips", "fastrip_cells", "fastrip_strips"):
            value = getattr(self, name)
            if not (isinstance(value, int) and 1 <= value <= 200):
                raise WheelRailParameterError(
                    f"{name} must be an integer in [1, 200], got {value!r}"
                )
        if self.backend not in ("numba", "numpy"):
            raise WheelRailParameterError(
                f"backend must be 'numba' or 'numpy', got {self.backend!r}"
            )
        if not self.back_to_back < self.gauge:
            raise WheelRailParameterError("back_to_back must be smaller than gauge")

    @property
    def creep_law_code(self) -> int:
        """Index of ``creep_law`` in CREEP_LAWS (the compiled kernel's law code)."""
        return CREEP_LAWS.index(self.creep_law)

    def creep_grid(self) -> tuple[int, int]:
        """(cells, strips) of the active creep law."""
        if self.creep_law == "fastrip":
            return int(self.fastrip_cells), int(self.fastrip_strips)
        return int(self.fastsim_cells), int(self.fastsim_strips)

    def geometry_parameters(self) -> GeometryParameters:
        return GeometryParameters(
            nominal_rolling_radius=self.nominal_rolling_radius,
            back_to_back=self.back_to_back,
            gauge=self.gauge,
            rail_inclination=self.rail_inclination,
            curvature_smoothing=self.curvature_smoothing,
        )


def load_profile(spec: str | Profile, kind: str, inclination: float = 0.0) -> Profile:
    """A profile from a name, a SIMPACK file path, or a Profile.

    Names: wheel "S1002"; rail "UIC60" or "60E1" (R300 crown arc to 10.5 mm, the Manchester
    benchmark rail) and "UIC60-SPEC" (R300 to 10.228 mm as printed in SPEC 2.6). These and a
    Profile object are vertical rails; ``inclination`` (tan) is the cant already contained in
    a rail file's points, turned back on reading (:func:`.profiles.read_simpack_profile`).
    """
    if inclination != 0.0 and (kind != "rail" or not Path(str(spec)).is_file()):
        raise WheelRailParameterError(
            f"rail_profile_inclination {inclination!r} applies to a rail profile file only; "
            f"{kind}_profile {str(spec)!r} is not one (the named profiles are vertical rails)"
        )
    if isinstance(spec, Profile):
        return spec
    if kind == "wheel" and str(spec).upper() == "S1002":
        return S1002Profile()
    if kind == "rail" and str(spec).upper() in ("UIC60", "60E1"):
        return UIC60Profile()
    if kind == "rail" and str(spec).upper() == "UIC60-SPEC":
        return UIC60Profile(crown_half_width=UIC60_CROWN_HALF_WIDTH_SPEC_MM * MM, name="UIC60-SPEC")
    path = Path(spec)
    if not path.is_file():
        raise WheelRailParameterError(f"{kind}_profile: no such profile name or file {spec!r}")
    return read_simpack_profile(path, inclination=inclination)


@lru_cache(maxsize=8)
def _cached_side(
    wheel: str,
    rail: str,
    rail_profile_inclination: float,
    geometry_key: tuple,
    grid_key: tuple | None,
):
    geometry = GeometryParameters(*geometry_key)
    rail_profile = load_profile(rail, "rail", rail_profile_inclination)
    side = SideGeometry(load_profile(wheel, "wheel"), rail_profile, geometry)
    table = ContactTable(side, TableGrid(*grid_key)) if grid_key is not None else None
    return side, table


class WheelRailContact:
    """Wheel-rail contact for W wheelsets (see the module docstring)."""

    def __init__(self, params: dict | WheelRailParameters | None = None):
        if isinstance(params, WheelRailParameters):
            params.validate()
            self.params = params
        else:
            self.params = WheelRailParameters.from_dict(params)
        p = self.params
        geometry = p.geometry_parameters()
        geometry_key = tuple(getattr(geometry, f.name) for f in fields(GeometryParameters))
        grid_key = (
            (
                -p.table_lateral_max,
                p.table_lateral_max,
                p.table_lateral_step,
                p.table_roll_max,
                p.table_roll_step,
            )
            if p.use_table
            else None
        )
        left = _cached_side(
            str(p.wheel_profile),
            str(p.rail_profile),
            p.rail_profile_inclination,
            geometry_key,
            grid_key,
        )
        right_wheel = p.wheel_profile if p.right_wheel_profile is None else p.right_wheel_profile
        right_rail = p.rail_profile if p.right_rail_profile is None else p.right_rail_profile
        right = _cached_side(
            str(right_wheel), str(right_rail), p.rail_profile_inclination, geometry_key, grid_key
        )
        # Each side in its own left-side frame; identical pairs share one cached object. The
        # datum z = 0 is per side (each centred wheel just touches its rail), which for an
        # asymmetric pair equals a vertical rail offset of the difference (< 0.2 mm for S1002).
        self.sides = (left[0], right[0])
        self.tables = (left[1], right[1])
        self.hertz = HertzSolver(p.young_modulus, p.poisson_ratio)
        self.kalker = KalkerCoefficients(p.poisson_ratio)
        # Limit the ellipse to the Kalker table's 0.1 <= a/b <= 10 via the curvature ratio.
        eccentricity_squared = 1.0 - (1.0 / ASPECT_RATIO_MAX) ** 2
        self.max_curvature_ratio = float(curvature_ratio_of_eccentricity(eccentricity_squared))
        self.friction = np.array([p.friction_tread, p.friction_flange])
        self._kernel = None
        if p.backend == "numba" and p.use_table:
            try:
                from .kernel import NumbaContactKernel
            except ImportError as error:  # numba not installed: same results, ~50x slower
                warnings.warn(
                    f"wheel-rail contact: numba unavailable ({error}); using the numpy path",
                    RuntimeWarning,
                    stacklevel=2,
                )
            else:
                self._kernel = NumbaContactKernel(self)

    # ----------------------------------------------------------------------------------------
    @staticmethod
    def _as_array(name, value, columns, count=None):
        array = value
        if not (isinstance(array, np.ndarray) and array.dtype == np.float64):
            array = np.asarray(value, dtype=float)
        if array.ndim == 1 and array.shape[0] == columns:
            array = array[None, :]
        if array.ndim != 2 or array.shape[1] != columns:
            raise WheelRailInputError(f"{name} must have shape (W, {columns}), got {array.shape}")
        if count is not None and array.shape[0] != count:
            raise WheelRailInputError(f"{name} has {array.shape[0]} rows, expected {count}")
        # One reduction instead of an elementwise test: NaN and inf survive the sum.
        if not np.isfinite(np.add.reduce(array, axis=None)):
            if not np.all(np.isfinite(array)):
                raise WheelRailInputError(f"{name} contains NaN or inf")
        return np.ascontiguousarray(array)

    def _inputs(self, pose, velocity, forward_speed, track):
        pose = self._as_array("wheelset_pose", pose, len(POSE_FIELDS))
        count = pose.shape[0]
        velocity = self._as_array("wheelset_velocity", velocity, len(VELOCITY_FIELDS), count)
        if isinstance(track, dict):
            missing = [name for name in TRACK_FIELDS if name not in track]
            if missing:
                raise WheelRailInputError(f"track_inputs is missing {missing}")
            track = np.stack(
                [np.broadcast_to(np.asarray(track[n], float), (count,)) for n in TRACK_FIELDS],
                axis=1,
            )
        elif track is None:
            track = np.zeros((count, len(TRACK_FIELDS)))
        track = self._as_array("track_inputs", track, len(TRACK_FIELDS), count)
        if isinstance(forward_speed, float | int) and not isinstance(forward_speed, bool):
            speed = np.full(count, float(forward_speed))
        else:
            speed = np.array(np.broadcast_to(np.asarray(forward_speed, dtype=float), (count,)))
        if not np.isfinite(np.add.reduce(speed)):
            raise WheelRailInputError("forward_speed contains NaN or inf")
        return pose, velocity, speed, track

    def evaluate(self, wheelset_pose, wheelset_velocity, forward_speed, track_inputs=None):
        """Contact forces for W wheelsets.

        wheelset_pose (W, 6): x, y, z, roll, pitch, yaw of each wheelset relative to the track
        frame (m, rad); z = 0 is the centred wheelset just touching the rails.
        wheelset_velocity (W, 6): x', y', z', roll rate, spin rate Omega about the axle
        (positive rolling forward, nominal V / r0), yaw rate (m/s, rad/s).
        forward_speed: V of the track frame along the track, scalar or (W,) (m/s).
        track_inputs (W, 9) or dict with TRACK_FIELDS (None: perfect straight track).
        """
        if self._kernel is not None:
            fast = self._plain_arrays(wheelset_pose, wheelset_velocity, forward_speed, track_inputs)
            if fast is not None:
                # Shapes are right; the kernel tests finiteness on the fly (status > 0 names
                # the offending input) instead of four extra numpy reductions per call.
                result, status = self._kernel.evaluate(*fast)
                if status == 0:
                    return result
            pose, velocity, speed, track = self._inputs(
                wheelset_pose, wheelset_velocity, forward_speed, track_inputs
            )
            result, status = self._kernel.evaluate(pose, velocity, speed, track)
            if status != 0:  # unreachable after _inputs; kept so no bad number slips through
                raise WheelRailInputError(f"{KERNEL_STATUS[status]} contains NaN or inf")
            return result
        pose, velocity, speed, track = self._inputs(
            wheelset_pose, wheelset_velocity, forward_speed, track_inputs
        )
        return self._evaluate_numpy(pose, velocity, speed, track)

    @staticmethod
    def _plain_arrays(pose, velocity, forward_speed, track):
        """The inputs as they are if they already have the kernel's layout, else None."""

        def plain(array, columns):
            return (
                type(array) is np.ndarray
                and array.dtype == np.float64
                and array.ndim == 2
                and array.shape[1] == columns
                and array.flags.c_contiguous
            )

        if not (plain(pose, 6) and plain(velocity, 6) and plain(track, 9)):
            return None
        count = pose.shape[0]
        if velocity.shape[0] != count or track.shape[0] != count:
            return None
        if type(forward_speed) is float:
            speed = np.full(count, forward_speed)
        elif type(forward_speed) is np.ndarray and forward_speed.shape == (count,):
            speed = forward_speed.astype(np.float64, copy=False)
        else:
            return None
        return pose, velocity, speed, track

    # ----------------------------------------------------------------------------------------
    def candidates(self, pose, track):
        """Contact candidates of every wheel, arrays (W, 2 sides, 2 zones), left-side frames."""
        count = pose.shape[0]
        y, z, roll = pose[:, 1], pose[:, 2], pose[:, 3]
        per_side = []
        outside = np.zeros((count, 2), dtype=bool)
        for index, sign in enumerate(SIDE_SIGN):
            rail_lateral = track[:, 0 + index]
            rail_vertical = track[:, 2 + index]
            y_side = sign * (y - rail_lateral)
            roll_side = sign * roll
            table = self.tables[index]
            if table is not None:
                values, outside[:, index] = table.lookup(y_side, roll_side)
            else:
                values = self.sides[index].search(y_side, roll_side)
            values = dict(values)
            values["gap"] = values["gap"] + (z - rail_vertical)[:, None]
            values["roll_side"] = np.repeat(roll_side[:, None], 2, axis=1)
            per_side.append(values)
        stacked = {
            name: np.stack([per_side[0][name], per_side[1][name]], axis=1) for name in per_side[0]
        }
        return stacked, outside

    def _evaluate_numpy(self, pose, velocity, speed, track):
        p = self.params
        count = pose.shape[0]
        cand, outside = self.candidates(pose, track)
        sign = SIDE_SIGN[None, :, None]
        valid = cand["valid"] > 0.5
        gamma = cand["contact_angle"]  # left-frame sense
        roll_side = cand["roll_side"]
        radius = cand["rolling_radius"]
        penetration = np.where(valid & (cand["gap"] < 0.0), -cand["gap"] * np.cos(gamma), 0.0)

        # Lever P - C: in the side frame from the profile point, mirrored back, turned by yaw.
        axle_lateral = self.sides[0].tape_circle_lateral + cand["wheel_lateral"]
        lever_lateral = sign * (axle_lateral * np.cos(roll_side) + radius * np.sin(roll_side))
        lever_vertical = axle_lateral * np.sin(roll_side) - radius * np.cos(roll_side)
        yaw = pose[:, 5][:, None, None]
        lever = np.stack(
            [-lever_lateral * np.sin(yaw), lever_lateral * np.cos(yaw), lever_vertical], axis=-1
        )

        # Hertz.
        curvature_x = 0.5 * np.cos(gamma - roll_side) / radius
        curvature_y = 0.5 * (cand["wheel_curvature"] + cand["rail_curvature"])
        curvature_y = np.clip(
            curvature_y,
            curvature_x / self.max_curvature_ratio,
            curvature_x * self.max_curvature_ratio,
        )
        ellipse = self.hertz.solve_penetration(curvature_x, curvature_y, penetration)
        normal_force = ellipse["normal_force"]
        a, b = ellipse["a"], ellipse["b"]
        aspect = np.clip(
            np.where(b > 0.0, a / np.where(b > 0.0, b, 1.0), 1.0),
            ASPECT_RATIO_MIN,
            ASPECT_RATIO_MAX,
        )
        c11, c22, c23 = self.kalker(aspect)

        # Creepages.
        curvature = track[:, 8]
        v_centre = centre_velocity(pose[:, 1], velocity[:, 0:3], speed, curvature)
        omega = angular_velocity(
            pose[:, 3], pose[:, 5], velocity[:, 3], velocity[:, 4], velocity[:, 5], speed, curvature
        )
        rail_velocity = np.zeros((count, 2, 1, 3))
        rail_velocity[:, :, 0, 1] = track[:, 4:6]
        rail_velocity[:, :, 0, 2] = track[:, 6:8]
        reference = np.maximum(np.abs(speed), p.minimum_speed)[:, None, None]
        (xi, eta, spin), (e1, e2, normal) = creepages(
            lever,
            sign * gamma,
            v_centre[:, None, None, :],
            omega[:, None, None, :],
            rail_velocity,
            reference,
        )
        mu = np.broadcast_to(self.friction[None, None, :], gamma.shape)
        cells, strips = p.creep_grid()
        contact_state = (a.ravel(), b.ravel(), xi.ravel(), eta.ravel(), spin.ravel())
        loads = (normal_force.ravel(), mu.ravel(), self.hertz.shear_modulus)
        kalker = (c11.ravel(), c22.ravel(), c23.ravel())
        if p.creep_law == "fastrip":
            fx, fy, mz = fastrip(*contact_state, *loads, p.poisson_ratio, *kalker, cells, strips)
        else:
            fx, fy, mz = fastsim(*contact_state, *loads, *kalker, cells, strips)
        fx, fy, mz = (v.reshape(gamma.shape) for v in (fx, fy, mz))
        contact_force = normal_force[..., None] * normal + fx[..., None] * e1 + fy[..., None] * e2
        contact_moment = np.cross(lever, contact_force) + mz[..., None] * normal
        per_contact = {
            "normal_force": normal_force,
            "penetration": penetration,
            "longitudinal_creep_force": fx,
            "lateral_creep_force": fy,
            "spin_moment": mz,
            "longitudinal_creepage": xi,
            "lateral_creepage": eta,
            "spin_creepage": spin,
            "semi_axis_a": a,
            "semi_axis_b": b,
            "contact_angle": gamma,
            "rolling_radius": radius,
            "track_lateral": pose[:, 1][:, None, None] + lever_lateral,
        }
        return self._assemble(pose, contact_force, contact_moment, per_contact, outside)

    def _assemble(self, pose, contact_force, contact_moment, per_contact, outside):
        """Sums and per-wheel diagnostics from per-contact results (numpy reference path)."""
        wheel_force = contact_force.sum(axis=2)  # (W, 2, 3) on the wheel
        flange = per_contact["normal_force"][:, :, ZONE_FLANGE] > 0.0
        # Governing contact: the flange contact when it carries load, else the tread one.
        governing = np.where(flange, ZONE_FLANGE, 0)[..., None]

        def pick(values):
            return np.take_along_axis(values, governing, axis=2)[..., 0]

        wheel = {
            "lateral_force": -SIDE_SIGN[None, :] * wheel_force[..., 1],
            "vertical_force": wheel_force[..., 2],
            "normal_force": per_contact["normal_force"].sum(axis=2),
            "longitudinal_creep_force": per_contact["longitudinal_creep_force"].sum(axis=2),
            "lateral_creep_force": per_contact["lateral_creep_force"].sum(axis=2),
            "contact_angle": pick(per_contact["contact_angle"]),
            "flange_contact": flange.astype(float),
            "penetration": per_contact["penetration"].max(axis=2),
            "longitudinal_creepage": pick(per_contact["longitudinal_creepage"]),
            "lateral_creepage": pick(per_contact["lateral_creepage"]),
            "spin_creepage": pick(per_contact["spin_creepage"]),
            "rolling_radius": pick(per_contact["rolling_radius"]),
        }
        return pack(
            pose,
            wheel_force.sum(axis=1),
            contact_moment.sum(axis=(1, 2)),
            outside,
            wheel,
            per_contact,
        )
