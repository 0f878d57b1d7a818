"""Track-following frame of the vehicle on the route (SPEC 1, 2.6, 4.1; docs/vehicle_on_track.md).

The multibody equations are written relative to ONE rigid frame F that moves along the route
with the car body reference point (route distance s_c(t)) on a smoothed copy of the route:
the moving average of the centre line over [s_c - a, s_c + a] (2a = frame_window, default
the bogie centre distance). With H = int kappa ds, Y = int H ds, Z = int Y ds of the route:

    F's lateral position  Ybar = (Z(s_c + a) - Z(s_c - a)) / 2a
    F's heading           Hbar = (Y(s_c + a) - Y(s_c - a)) / 2a       (dYbar/ds = Hbar)
    F's path curvature    kbar = (H(s_c + a) - H(s_c - a)) / 2a       (dHbar/ds = kbar)
    F's cant angle        phibar, the window mean of the cant angle phi = -asin(cant / b)

(positive cant lifts the right rail, i.e. a negative roll; b = distance of the rail-head
centres). Origin on that path at top of rail, x along its tangent, y left, z normal to the
plane rolled by phibar. The path is C2 (position, heading and curvature continuous) and a
function of s_c alone: a curvature step of the route reaches F only as a kink of its rotation
rate, and F's heading is exactly the one the local frames below are measured from (issue 15:
an F assumed on the route heading while it turned with the curvature at t_k made the track
jump sideways under every wheelset at once when the car body point crossed a step). Its
motion, in F axes:

    origin acceleration  a0 = (dv/dt, v^2 kbar cos(phibar), -v^2 kbar sin(phibar))
    angular velocity     Omega = (phibar', v kbar sin(phibar), v kbar cos(phibar))
    gravity              g_F = (0, -g sin(phibar), -g cos(phibar))

(derivation: F = Rz(Hbar) Rx(phibar); a_world = dv/dt t + v^2 kbar n, expressed in F.)
Every body of mass m, inertia I (body axes), position r and velocity v_rel in F gets the
transport (d'Alembert) force and moment

    F_tr = m (g_F - g_ref) - m (a0 + Omega' x r + Omega x (Omega x r) + 2 Omega x v_rel)
    M_tr = -I R^T Omega' + I (w_f x Omega_b) - Omega_b x I w - w_f x I Omega_b - Omega_b x I Omega_b

with Omega_b = R^T Omega, w the body's angular velocity relative to F (spin included), w_f that
of its (non-spinning) frame, g_ref = (0, 0, -g) the gravity the core already applies. This is
exact for a rigid moving frame (Newton-Euler in a non-inertial frame).

Each body gets a LOCAL track frame at its nominal position x_b, the route's own geometry there
relative to F: lateral offset y_off = Y(s_c + x_b) - Ybar - x_b Hbar, relative heading
d_psi = H(s_c + x_b) - Hbar, relative cant angle d_phi = phi(x_b) - phibar (small relative
angles). H, Y, Z come from RouteMemory (integrated from the curvatures that the front
wheelset reports every macro step), phibar from a RouteMemory of its cant angle, phi(x_b) from
the cant at each TrackInput point. Within a macro step every quantity is extrapolated from t_k
to second order (TrackFrame._prepare_step_numpy gives the derivatives): speed with the
acceleration, curvature, cant and irregularities with their TrackInput rates,
d_psi' = v (kappa_b - kbar), y_off' = v (d_psi_b - x_b kbar) and their time derivatives.
"""

from __future__ import annotations

import math

import numpy as np

from tankcar_cosim.units import GRAVITY

from . import track_kernel
from .kinematics import cross3, rotation_matrices
from .params import VehicleParameterError

#: TrackInput point order: wheelsets 1..4, then the car body point (TrackInput.msg).
POINT_COUNT = 5
CAR_BODY_POINT = 4
#: Default distance between the rail-head centres over which cant is measured (m).
#: Decision (SPEC silent): 1.5 m, the contact-point distance of SPEC 2.1; it gives the
#: balance speed sqrt(g R cant / 1.5) = 17.0 m/s of SPEC 5 for 600 m / 0.0736 m.
DEFAULT_RAIL_CENTRE_DISTANCE = 1.5

IRREGULARITY_FIELDS = (
    "lateral_irregularity_left",
    "lateral_irregularity_right",
    "vertical_irregularity_left",
    "vertical_irregularity_right",
)
IRREGULARITY_RATE_FIELDS = (
    "lateral_irregularity_rate_left",
    "lateral_irregularity_rate_right",
    "vertical_irregularity_rate_left",
    "vertical_irregularity_rate_right",
)
TRACK_ARRAY_FIELDS = (
    ("s", "curvature", "curvature_rate", "cant", "cant_rate")
    + IRREGULARITY_FIELDS
    + IRREGULARITY_RATE_FIELDS
)

#: TrackFrame.start_step's table rows of the irregularities and their rates (contiguous)
IRREGULARITY_ROWS = slice(5, 9)
IRREGULARITY_RATE_ROWS = slice(9, 13)
assert TRACK_ARRAY_FIELDS[IRREGULARITY_ROWS] == IRREGULARITY_FIELDS
assert TRACK_ARRAY_FIELDS[IRREGULARITY_RATE_ROWS] == IRREGULARITY_RATE_FIELDS


#: The frame's own path at the car body point (TrackFrame.path): curvature and cant angle
#: of the moving-average centre line and their derivatives in the route distance.
FRAME_PATH_FIELDS = (
    "curvature",
    "curvature_slope",
    "cant_angle",
    "cant_angle_slope",
    "cant_angle_curvature",
)

#: Quantities whose rate state() reports as "<name>_rate" (rate + accel tau of the packed
#: layout).
CONSTANT_RATE_NAMES = (
    "body_d_phi",
    "body_d_psi",
    "body_offset",
    "point_d_phi",
    "point_d_psi",
    "point_offset",
)


class TrackInputError(ValueError):
    """A TrackInput value is missing, has the wrong shape or is not finite (names it)."""


def cant_angle(cant: np.ndarray | float, rail_centre_distance: float) -> np.ndarray:
    """Roll angle of the track plane, SPEC 1 sign: positive cant lifts the right rail."""
    ratio = np.asarray(cant, float) / rail_centre_distance
    if np.any(np.abs(ratio) >= 1.0):
        raise TrackInputError(f"cant {cant} m exceeds the rail-centre distance")
    return -np.arcsin(ratio)


class RouteMemory:
    """Heading and lateral position of the route centre line as functions of s.

    Curvature samples (s_j, kappa_j), s strictly increasing, linear in between, constant
    beyond the ends. Heading H(s) = int kappa ds, lateral position Y(s) = int H ds
    (small-angle, relative to the first sample) and its integral Z(s) = int Y ds (for the
    moving averages of the frame's path) are integrated exactly for that piecewise linear
    curvature (H quadratic, Y cubic, Z quartic per interval). The same memory of the cant
    angle gives its integral (TrackFrame).
    """

    def __init__(self, capacity: int = 4096):
        self._s = np.empty(capacity)
        self._kappa = np.empty(capacity)
        self._heading = np.empty(capacity)
        self._lateral = np.empty(capacity)
        self._third = np.empty(capacity)
        self.count = 0

    def add(self, s: float, kappa: float) -> None:
        if self.count and s <= self._s[self.count - 1] + 1e-9:
            return  # only points ahead of everything seen extend the memory
        if self.count == self._s.size:
            for name in ("_s", "_kappa", "_heading", "_lateral", "_third"):
                old = getattr(self, name)
                new = np.empty(2 * old.size)
                new[: old.size] = old
                setattr(self, name, new)
        j = self.count
        if j == 0:
            heading = lateral = third = 0.0
        else:
            d = s - self._s[j - 1]
            k0, k1 = self._kappa[j - 1], kappa
            h0, y0 = self._heading[j - 1], self._lateral[j - 1]
            slope = (k1 - k0) / d
            heading = h0 + k0 * d + 0.5 * slope * d * d
            lateral = y0 + h0 * d + 0.5 * k0 * d * d + slope * d**3 / 6.0
            third = self._third[j - 1] + y0 * d + 0.5 * h0 * d * d + k0 * d**3 / 6.0
            third += slope * d**4 / 24.0
        self._s[j], self._kappa[j] = s, kappa
        self._heading[j], self._lateral[j], self._third[j] = heading, lateral, third
        self.count += 1

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(H(s), Y(s)) at the route distances s."""
        _, heading, lateral, _, _ = self.evaluate_all(s)
        return heading, lateral

    def evaluate_all(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """(kappa(s), H(s), Y(s), Z(s), dkappa/ds(s)) at the route distances s."""
        if self.count == 0:
            raise TrackInputError("route memory is empty: no TrackInput seen yet")
        n = self.count
        S, K, H, Y = self._s[:n], self._kappa[:n], self._heading[:n], self._lateral[:n]
        Z = self._third[:n]
        s = np.atleast_1d(np.asarray(s, float))
        if track_kernel.AVAILABLE and s.ndim == 1:
            out = [np.empty_like(s) for _ in range(5)]
            track_kernel.route_evaluate_all(S, K, H, Y, Z, s, *out)
            return tuple(out)
        j = np.clip(np.searchsorted(S, s, side="right") - 1, 0, n - 1)
        d = s - S[j]
        slope = np.zeros_like(d)
        inside = (j < n - 1) & (d >= 0)
        jj = j[inside]
        slope[inside] = (K[jj + 1] - K[jj]) / (S[jj + 1] - S[jj])
        value = K[j] + slope * d
        heading = H[j] + K[j] * d + 0.5 * slope * d * d
        lateral = Y[j] + H[j] * d + 0.5 * K[j] * d * d + slope * d**3 / 6.0
        third = Y[j] * d + 0.5 * H[j] * d * d + K[j] * d**3 / 6.0 + slope * d**4 / 24.0
        return value, heading, lateral, Z[j] + third, slope


def _array(record, name: str) -> np.ndarray:
    try:
        value = np.asarray(getattr(record, name) if not isinstance(record, dict) else record[name])
    except (AttributeError, KeyError) as error:
        raise TrackInputError(f"TrackInput has no field '{name}'") from error
    value = value.astype(float)
    if value.shape != (POINT_COUNT,):
        raise TrackInputError(
            f"TrackInput.{name} must have {POINT_COUNT} values, got {value.shape}"
        )
    if not np.all(np.isfinite(value)):
        raise TrackInputError(f"TrackInput.{name} holds non-finite values")
    return value


def _arrays(record, names) -> dict:
    """``{name: _array(record, name)}`` checked at once (one table, one finiteness test);
    on any problem the fields are checked one by one so that the error names the field."""
    return _table(record, names)[0]


def _table(record, names) -> tuple[dict, np.ndarray]:
    """(``_arrays(record, names)``, the same values as one (len(names), POINT_COUNT) table
    whose rows the dictionary's arrays are)."""
    rows = []
    for name in names:
        try:
            rows.append(getattr(record, name) if not isinstance(record, dict) else record[name])
        except (AttributeError, KeyError) as error:
            raise TrackInputError(f"TrackInput has no field '{name}'") from error
    try:
        table = np.array(rows, dtype=float)
    except (TypeError, ValueError):
        table = None
    if (
        table is None
        or table.shape != (len(rows), POINT_COUNT)
        or not math.isfinite(float(np.add.reduce(table, axis=None)))
    ):
        values = {name: _array(record, name) for name in names}
        table = np.array([values[name] for name in names])
    return dict(zip(names, table, strict=True)), table


def _scalar(record, name: str) -> float:
    try:
        value = float(getattr(record, name) if not isinstance(record, dict) else record[name])
    except (AttributeError, KeyError) as error:
        raise TrackInputError(f"TrackInput has no field '{name}'") from error
    if not math.isfinite(value):
        raise TrackInputError(f"TrackInput.{name} is not finite: {value}")
    return value


class TrackFrame:
    """Motion of the frame F and the local track frames of the bodies over one macro step.

    body_x: nominal x of each body in F (its reference position); point_x: nominal x of the
    five TrackInput points (wheelsets 1..4, car body point = 0).
    """

    def __init__(
        self,
        body_x: np.ndarray,
        point_x: np.ndarray,
        rail_centre_distance: float = DEFAULT_RAIL_CENTRE_DISTANCE,
        gravity: float = GRAVITY,
        point_tolerance: float = 2e-3,
        frame_window: float | None = None,
    ):
        if not (math.isfinite(rail_centre_distance) and rail_centre_distance > 0):
            raise VehicleParameterError(
                f"rail_centre_distance must be > 0 m, got {rail_centre_distance}"
            )
        self.body_x = np.asarray(body_x, float)
        self.point_x = np.asarray(point_x, float)
        self.frame_window = self._check_window(frame_window)
        self.rail_centre_distance = float(rail_centre_distance)
        self.gravity = float(gravity)
        self.point_tolerance = point_tolerance
        self.memory = RouteMemory()
        self.cant_memory = RouteMemory()  # cant angle samples (their integral: frame roll)
        self._order = np.argsort(self.point_x)
        self._front = int(np.argmax(self.point_x))  # the point that extends the memory
        self._point_x_list = self.point_x.tolist()
        #: start_step's checks of the TrackInput (point spacing, cant range) and the front
        #: point's cant angle on Python floats; False: the numpy form (same numbers)
        self.checks_in_python = True
        self.started = False
        self.t0 = 0.0
        self.s_start = 0.0
        # macro-step values (at rest on tangent track until the first TrackInput)
        self.distance = 0.0
        self.speed = 0.0
        self.acceleration = 0.0
        self.values = {name: np.zeros(POINT_COUNT) for name in TRACK_ARRAY_FIELDS}
        self.values["s"] = self.point_x.copy()
        self._body_heading = np.zeros_like(self.body_x)
        self._body_offset = np.zeros_like(self.body_x)
        self._point_heading = np.zeros(POINT_COUNT)
        self._point_offset = np.zeros(POINT_COUNT)
        self._body_kappa = np.zeros_like(self.body_x)
        self._point_kappa = np.zeros(POINT_COUNT)
        self._body_kappa_slope = np.zeros_like(self.body_x)
        self._point_kappa_slope = np.zeros(POINT_COUNT)
        # the frame's own path at the car body point: curvature, its derivative in s, cant
        # angle and its derivative in s (FRAME_PATH_FIELDS)
        self.path = dict.fromkeys(FRAME_PATH_FIELDS, 0.0)
        self._cache_t = None
        self._cache = None
        self._base = None
        self._route_x = np.concatenate((self.body_x, self.point_x))
        self._slices_fixed = self._layout()
        self._accel = None
        self._step_arrays = None
        #: _prepare_step with track_kernel.prepare_step (False: its numpy form)
        self.use_compiled = track_kernel.AVAILABLE
        #: with ``use_compiled``: start_step's route evaluation, _prepare_step and the step's
        #: compiled_arrays in one call (track_kernel.frame_step); False: the Python sequence
        #: _relative_route, _prepare_step, compiled_arrays (the oracle it is tested against)
        self.compiled_start_step = True

    def _check_window(self, window: float | None) -> float:
        """Length 2a of the moving-average window of the frame's path (module docstring):
        default the distance between the bogie centres (the mean positions of the two
        wheelset pairs); at most twice the front wheelset's distance ahead of the car body
        point (the route memory ends there), at least 1 m (a short window brings back the
        sharp steps of the frame's rotation rate that the window is there to spread).
        0 puts F on the route itself at the car body point (no averaging): the default of a
        frame whose points all sit at the car body point (a lone-wheelset rig), where a
        curvature step meets the one body there anyway."""
        ahead = float(np.max(self.point_x))
        single_point = ahead < 0.5
        if window is None:
            wheelsets = np.sort(self.point_x[:CAR_BODY_POINT])
            if single_point:
                window = 0.0
            elif wheelsets.size == 4:
                window = float(wheelsets[2:].mean() - wheelsets[:2].mean())
            else:
                window = ahead
        if not (
            isinstance(window, (int, float))
            and math.isfinite(window)
            and (window == 0.0 or 1.0 <= window <= 2.0 * ahead + 1e-12)
        ):
            raise VehicleParameterError(
                f"frame_window must be 0 or between 1 m and {2.0 * ahead:.3f} m (twice the "
                f"front wheelset's distance ahead of the car body point), got {window}"
            )
        return float(window)

    # ---- macro step ----------------------------------------------------------------------
    def start_step(self, t: float, record) -> None:
        """Take TrackInput(k) at time t = t_k (seconds)."""
        values, table = _table(record, TRACK_ARRAY_FIELDS)
        distance = _scalar(record, "distance")
        speed = _scalar(record, "speed")
        acceleration = _scalar(record, "acceleration")
        # checks_in_python False: the numpy form, the reference (test_vehicle_track_glue.py)
        if self.checks_in_python:
            s = table[0].tolist()
            s_c = s[CAR_BODY_POINT]
            mismatch = max(
                abs(s_i - s_c - x_i) for s_i, x_i in zip(s, self._point_x_list, strict=True)
            )
        else:
            spacing = values["s"] - values["s"][CAR_BODY_POINT]
            mismatch = np.max(np.abs(spacing - self.point_x))
        if mismatch > self.point_tolerance:
            spacing = values["s"] - values["s"][CAR_BODY_POINT]
            raise TrackInputError(
                f"TrackInput point spacing {np.round(spacing, 4).tolist()} m does not match the "
                f"vehicle's wheelset positions {np.round(self.point_x, 4).tolist()} m "
                f"(track car.bogie_centre_distance / wheel_base vs the vehicle file's "
                f"geometry.bogie_centre_distance_m / wheelbase_m)"
            )
        front = self._front
        if self.checks_in_python and self.started:
            # only the front point's cant angle is needed; its range check and arcsin as in
            # cant_angle (same division, elementwise arcsin, exact negation)
            ratio = values["cant"] / self.rail_centre_distance
            if max(map(abs, ratio.tolist())) >= 1.0:
                cant_angle(values["cant"], self.rail_centre_distance)  # raises, names it
            phi_front = -float(np.arcsin(ratio)[front])
        else:
            phi = cant_angle(values["cant"], self.rail_centre_distance)  # range check too
            phi_front = phi[front]
        if not self.started:
            for i in self._order:  # everything under the car at the start, rear to front
                self.memory.add(values["s"][i], values["curvature"][i])
                self.cant_memory.add(values["s"][i], phi[i])
            self.s_start = distance
            self.started = True
        self.memory.add(values["s"][front], values["curvature"][front])
        self.cant_memory.add(values["s"][front], phi_front)
        self.t0, self.distance, self.speed, self.acceleration = t, distance, speed, acceleration
        self.values = values
        self._table = table
        if self.use_compiled and self.compiled_start_step:
            self._start_step_compiled()
            return
        kappa, slope, heading, offset = self._relative_route(self._route_x)  # bodies, points
        nb = self.body_x.size
        self._body_heading, self._body_offset = heading[:nb], offset[:nb]
        self._point_heading, self._point_offset = heading[nb:], offset[nb:]
        self._body_kappa, self._point_kappa = kappa[:nb], kappa[nb:]
        self._body_kappa_slope, self._point_kappa_slope = slope[:nb], slope[nb:]
        self._prepare_step()
        self._cache_t = None

    def _start_step_compiled(self) -> None:
        """_relative_route, the attributes start_step sets from it, _prepare_step and the
        step's compiled_arrays in one numba call (track_kernel.frame_step; same formulas,
        same results bit for bit: test_vehicle_track_glue.py)."""
        if self._step_arrays is None:  # scratch and outputs, made once per frame
            nx = self._route_x.size
            route = np.empty((4, nx))
            nb = self.body_x.size
            self._step_arrays = (np.empty((12, nx + 2)), route, np.empty(5))
            self._body_kappa, self._point_kappa = route[0, :nb], route[0, nb:]
            self._body_kappa_slope, self._point_kappa_slope = route[1, :nb], route[1, nb:]
            self._body_heading, self._point_heading = route[2, :nb], route[2, nb:]
            self._body_offset, self._point_offset = route[3, :nb], route[3, nb:]
            self._offsets = np.array(
                [self._slices_fixed[name].start for name in track_kernel.FRAME_OFFSETS],
                dtype=np.int64,
            )
        scratch, route, path = self._step_arrays
        val, v, a = self.values, self.speed, self.acceleration
        size = self._slices_fixed["irregularity"].stop
        base, rate, accel = np.empty(size), np.empty(size), np.empty(size)
        scalars = np.empty(len(track_kernel.FRAME_SCALARS))
        m, c = self.memory, self.cant_memory
        track_kernel.frame_step(
            (m._s, m._kappa, m._heading, m._lateral, m._third, m.count),
            (c._s, c._kappa, c._heading, c._lateral, c._third, c.count),
            float(self.distance),
            0.5 * self.frame_window,
            self._route_x,
            self.body_x.size,
            val["curvature"],
            val["curvature_rate"],
            val["cant"],
            val["cant_rate"],
            self._table[IRREGULARITY_ROWS],
            self._table[IRREGULARITY_RATE_ROWS],
            float(v),
            float(a),
            self.rail_centre_distance,
            self.body_x,
            self.point_x,
            self._order,
            float(self.t0),
            self.gravity,
            self._slices_fixed["point_d_psi"].start,
            scratch,
            route,
            path,
            base,
            rate,
            accel,
            scalars,
        )
        self.path = dict(zip(FRAME_PATH_FIELDS, path.tolist(), strict=True))
        self._slices = self._slices_fixed
        self._base, self._rate, self._accel = base, rate, accel
        self._car = tuple(float(scalars[i]) for i in (4, 5, 6, 7, 11))
        self._compiled = (scalars, base, rate, accel, self._offsets)
        self._cache_t = None

    def _relative_route(self, x: np.ndarray) -> tuple[np.ndarray, ...]:
        """The frame's path at the car body point (``self.path``) and, at the nominal
        positions x, the route's curvature, its derivative in s, and the heading and lateral
        offset relative to F.

        F follows the moving average of the route centre line over the window
        [s_c - a, s_c + a] (2a = frame_window): lateral position and heading
        Ybar = (Z(s_c + a) - Z(s_c - a)) / 2a, Hbar = (Y(s_c + a) - Y(s_c - a)) / 2a,
        curvature kbar = (H(s_c + a) - H(s_c - a)) / 2a and its derivative
        (kappa(s_c + a) - kappa(s_c - a)) / 2a; the cant angle the same way from the cant
        memory. At x: d_psi = H(s_c + x) - Hbar, y_off = Y(s_c + x) - Ybar - x Hbar."""
        a = 0.5 * self.frame_window
        s_c = self.distance
        if a == 0.0:  # F on the route itself
            kappa, heading, lateral, _, slope = self.memory.evaluate_all(np.array([s_c]))
            phi, _, _, _, phi_slope = self.cant_memory.evaluate_all(np.array([s_c]))
            self.path = dict(
                curvature=float(kappa[0]),
                curvature_slope=float(slope[0]),
                cant_angle=float(phi[0]),
                cant_angle_slope=float(phi_slope[0]),
                cant_angle_curvature=0.0,
            )
            kappa_x, heading_x, lateral_x, _, slope_x = self.memory.evaluate_all(s_c + x)
            offset = lateral_x - lateral[0] - x * heading[0]
            return kappa_x, slope_x, heading_x - heading[0], offset
        ends = np.array([s_c - a, s_c + a])
        # one evaluation of the route memory for the window ends and the positions x
        kappa, heading, lateral, third, slope = self.memory.evaluate_all(
            np.concatenate((ends, s_c + x))
        )
        kappa_e, heading_e, lateral_e, third_e = kappa[:2], heading[:2], lateral[:2], third[:2]
        phi_e, phi_int_e, _, _, phi_slope_e = self.cant_memory.evaluate_all(ends)
        width = 2.0 * a
        heading_bar = (lateral_e[1] - lateral_e[0]) / width
        lateral_bar = (third_e[1] - third_e[0]) / width
        self.path = dict(
            curvature=(heading_e[1] - heading_e[0]) / width,
            curvature_slope=(kappa_e[1] - kappa_e[0]) / width,
            cant_angle=(phi_int_e[1] - phi_int_e[0]) / width,
            cant_angle_slope=(phi_e[1] - phi_e[0]) / width,
            cant_angle_curvature=(phi_slope_e[1] - phi_slope_e[0]) / width,
        )
        kappa, heading, lateral, slope = kappa[2:], heading[2:], lateral[2:], slope[2:]
        return kappa, slope, heading - heading_bar, lateral - lateral_bar - x * heading_bar

    # ---- state within the step ------------------------------------------------------------
    #: (name, size: "points" or "bodies" or "irregularity") of the packed base/rate arrays
    PACKED_LAYOUT = (
        ("curvature", "points"),
        ("cant", "points"),
        ("cant_angle", "points"),
        ("body_d_phi", "bodies"),
        ("body_d_psi", "bodies"),
        ("body_offset", "bodies"),
        ("point_d_phi", "points"),
        ("point_d_psi", "points"),
        ("point_offset", "points"),
        ("irregularity", "irregularity"),
    )

    def _layout(self) -> dict:
        sizes = dict(points=POINT_COUNT, bodies=self.body_x.size, irregularity=4 * POINT_COUNT)
        slices, offset = {}, 0
        for name, kind in self.PACKED_LAYOUT:
            slices[name] = slice(offset, offset + sizes[kind])
            offset += sizes[kind]
        return slices

    def _prepare_step(self) -> None:
        """Pack every quantity that is linear in the time into the step into base + rate
        (layout PACKED_LAYOUT; track_kernel.prepare_step when numba is there)."""
        val, v, a = self.values, self.speed, self.acceleration
        path = self.path
        kappa_c, kappa_rate_c = path["curvature"], v * path["curvature_slope"]
        phi_c, phi_rate_c = path["cant_angle"], v * path["cant_angle_slope"]
        phi_acc_c = a * path["cant_angle_slope"] + v * v * path["cant_angle_curvature"]
        if self.use_compiled:
            self._slices = self._slices_fixed
            size = self._slices["irregularity"].stop
            self._base, self._rate, self._accel = np.empty(size), np.empty(size), np.empty(size)
            irregularity = np.array([val[f] for f in IRREGULARITY_FIELDS])
            irregularity_rate = np.array([val[r] for r in IRREGULARITY_RATE_FIELDS])
            track_kernel.prepare_step(
                val["curvature"],
                val["curvature_rate"],
                val["cant"],
                val["cant_rate"],
                irregularity,
                irregularity_rate,
                float(v),
                self.rail_centre_distance,
                self.body_x,
                self.point_x,
                self._order,
                self._body_heading,
                self._body_offset,
                self._point_heading,
                self._point_offset,
                self._body_kappa,
                self._point_kappa,
                self._body_kappa_slope,
                self._point_kappa_slope,
                float(a),
                kappa_c,
                path["curvature_slope"],
                phi_c,
                phi_rate_c,
                phi_acc_c,
                self._base,
                self._rate,
                self._accel,
            )
            self._car = (kappa_c, kappa_rate_c, phi_c, phi_rate_c, phi_acc_c)
            self._compiled = None
            return
        self._prepare_step_numpy()

    def _prepare_step_numpy(self) -> None:
        """The numpy form of _prepare_step (reference; used without numba).

        Second order in the time into the step: value = base + rate tau + accel tau^2 / 2
        with, for a body or point at x (kbar, kbar' the frame path's curvature and its
        derivative in s; kappa, kappa' the route's at s_c + x):
        d_psi' = v (kappa - kbar), d_psi'' = a (kappa - kbar) + v^2 (kappa' - kbar');
        y_off' = v (d_psi - x kbar), y_off'' = a (d_psi - x kbar) + v^2 (kappa - kbar - x kbar');
        d_phi'' = -phibar'' (TrackInput's cant carries its rate only)."""
        val, v, a = self.values, self.speed, self.acceleration
        b = self.rail_centre_distance
        phi = cant_angle(val["cant"], b)
        phi_rate = -val["cant_rate"] / (b * np.cos(phi))
        path = self.path
        kappa_c, kappa_rate_c = path["curvature"], v * path["curvature_slope"]
        kappa_slope_c = path["curvature_slope"]
        phi_c, phi_rate_c = path["cant_angle"], v * path["cant_angle_slope"]
        phi_acc_c = a * path["cant_angle_slope"] + v * v * path["cant_angle_curvature"]
        order = self._order
        px = self.point_x[order]
        body_phi = np.interp(self.body_x, px, phi[order])
        body_phi_rate = np.interp(self.body_x, px, phi_rate[order])
        body_psi_rate = v * (self._body_kappa - kappa_c)
        body_offset_rate = v * (self._body_heading - self.body_x * kappa_c)
        point_psi_rate = v * (self._point_kappa - kappa_c)
        point_offset_rate = v * (self._point_heading - self.point_x * kappa_c)
        body_psi_acc = a * (self._body_kappa - kappa_c) + v * v * (
            self._body_kappa_slope - kappa_slope_c
        )
        body_offset_acc = a * (self._body_heading - self.body_x * kappa_c) + v * v * (
            self._body_kappa - kappa_c - self.body_x * kappa_slope_c
        )
        point_psi_acc = a * (self._point_kappa - kappa_c) + v * v * (
            self._point_kappa_slope - kappa_slope_c
        )
        point_offset_acc = a * (self._point_heading - self.point_x * kappa_c) + v * v * (
            self._point_kappa - kappa_c - self.point_x * kappa_slope_c
        )
        zero_p, zero_b = np.zeros(POINT_COUNT), np.zeros_like(self.body_x)
        pieces = [  # (name, value at t_k, rate, second time derivative)
            ("curvature", val["curvature"], val["curvature_rate"], zero_p),
            ("cant", val["cant"], val["cant_rate"], zero_p),
            ("cant_angle", phi, phi_rate, zero_p),
            ("body_d_phi", body_phi - phi_c, body_phi_rate - phi_rate_c, zero_b - phi_acc_c),
            ("body_d_psi", self._body_heading, body_psi_rate, body_psi_acc),
            ("body_offset", self._body_offset, body_offset_rate, body_offset_acc),
            ("point_d_phi", phi - phi_c, phi_rate - phi_rate_c, zero_p - phi_acc_c),
            ("point_d_psi", self._point_heading, point_psi_rate, point_psi_acc),
            ("point_offset", self._point_offset, point_offset_rate, point_offset_acc),
        ]
        irregularity = np.stack([val[f] for f in IRREGULARITY_FIELDS], axis=1)
        irregularity_rate = np.stack([val[r] for r in IRREGULARITY_RATE_FIELDS], axis=1)
        base = [p[1] for p in pieces] + [irregularity.reshape(-1)]
        rate = [p[2] for p in pieces] + [irregularity_rate.reshape(-1)]
        accel = [p[3] for p in pieces] + [np.zeros(irregularity.size)]
        self._base = np.concatenate(base)
        self._rate = np.concatenate(rate)
        self._accel = np.concatenate(accel)
        self._slices = {}
        offset = 0
        for name, value, _, _ in pieces:
            self._slices[name] = slice(offset, offset + value.size)
            offset += value.size
        self._slices["irregularity"] = slice(offset, offset + irregularity.size)
        self._car = (kappa_c, kappa_rate_c, phi_c, phi_rate_c, phi_acc_c)
        self._compiled = None

    def compiled_arrays(self) -> tuple[np.ndarray, ...]:
        """(scalars, base, rate, accel, offsets) of the step for
        track_kernel.integrate_on_track: the frame path's values at t_k (layout
        track_kernel.FRAME_SCALARS), the packed quantities to second order in the time into
        the step (value = base + rate tau + accel tau^2 / 2, as in ``state``) and the start
        of each per-point quantity in them (track_kernel.FRAME_OFFSETS)."""
        if self._base is None:
            self._prepare_step()
        if self._compiled is not None:
            return self._compiled
        kappa_c0, kappa_rate_c, phi_c0, phi_rate_c, phi_acc_c = self._car
        scalars = np.array(
            [
                self.t0,
                1.0 if self.started else 0.0,
                self.speed,
                self.acceleration,
                kappa_c0,
                kappa_rate_c,
                phi_c0,
                phi_rate_c,
                self.gravity,
                self._base[self._slices["point_d_psi"].start + CAR_BODY_POINT],
                self._rate[self._slices["point_d_psi"].start + CAR_BODY_POINT],
                phi_acc_c,
            ],
            dtype=float,
        )
        offsets = np.array(
            [self._slices[name].start for name in track_kernel.FRAME_OFFSETS], dtype=np.int64
        )
        self._compiled = (scalars, self._base, self._rate, self._accel, offsets)
        return self._compiled

    def omega(self, t: float) -> np.ndarray:
        """Angular velocity Omega of F at t (F axes; ``state(t)["omega"]``, without the rest)."""
        if self._base is None:
            self._prepare_step()
        tau = t - self.t0 if self.started else 0.0
        kappa_c0, kappa_rate_c, phi_c0, phi_rate_c0, phi_acc_c = self._car
        v = self.speed + self.acceleration * tau
        kappa_c = kappa_c0 + kappa_rate_c * tau
        phi_c = phi_c0 + tau * (phi_rate_c0 + 0.5 * tau * phi_acc_c)
        phi_rate_c = phi_rate_c0 + phi_acc_c * tau
        heading_rate = v * kappa_c
        return np.array(
            [phi_rate_c, heading_rate * math.sin(phi_c), heading_rate * math.cos(phi_c)]
        )

    def state(self, t: float) -> dict:
        """Frame and local-frame quantities at time t (extrapolated from t_k with rates).

        Keys: speed, distance, omega, omega_dot, origin_acceleration, gravity (F axes, module
        docstring); per TrackInput point (5): curvature, cant, cant_angle, point_d_phi,
        point_d_psi, point_offset (+ _rate), irregularity (5, 4) (+ _rate); per body (19):
        body_d_phi, body_d_psi, body_offset (+ _rate).
        """
        if self._cache_t == t:
            return self._cache
        if self._base is None:
            self._prepare_step()
        tau = t - self.t0 if self.started else 0.0
        packed = self._base + tau * (self._rate + 0.5 * tau * self._accel)
        rate_now = self._rate + self._accel * tau
        state = {name: packed[sl] for name, sl in self._slices.items()}
        state["irregularity"] = state["irregularity"].reshape(POINT_COUNT, 4)
        for name in CONSTANT_RATE_NAMES:
            state[f"{name}_rate"] = rate_now[self._slices[name]]
        state["irregularity_rate"] = self._rate[self._slices["irregularity"]].reshape(
            POINT_COUNT, 4
        )
        kappa_c0, kappa_rate_c, phi_c0, phi_rate_c0, phi_acc_c = self._car
        a = self.acceleration
        v = self.speed + a * tau
        kappa_c = kappa_c0 + kappa_rate_c * tau
        phi_c = phi_c0 + tau * (phi_rate_c0 + 0.5 * tau * phi_acc_c)
        phi_rate_c = phi_rate_c0 + phi_acc_c * tau
        sin_c, cos_c = math.sin(phi_c), math.cos(phi_c)
        heading_rate = v * kappa_c
        heading_acc = a * kappa_c + v * kappa_rate_c
        g = self.gravity
        state.update(
            time_in_step=tau,
            speed=v,
            distance=self.distance + self.speed * tau + 0.5 * a * tau * tau,
            omega=np.array([phi_rate_c, heading_rate * sin_c, heading_rate * cos_c]),
            omega_dot=np.array(
                [
                    phi_acc_c,
                    heading_acc * sin_c + heading_rate * cos_c * phi_rate_c,
                    heading_acc * cos_c - heading_rate * sin_c * phi_rate_c,
                ]
            ),
            origin_acceleration=np.array([a, v * heading_rate * cos_c, -v * heading_rate * sin_c]),
            gravity=np.array([0.0, -g * sin_c, -g * cos_c]),
            frame_curvature=kappa_c,
            frame_cant_angle=phi_c,
        )
        self._cache_t, self._cache = t, state
        return state


class FrameTransport:
    """``system.frame_transport``: the transport terms of F on every body (module docstring)."""

    def __init__(self, system, frame: TrackFrame):
        self.system = system
        self.frame = frame
        bodies = system.bodies
        self.mass = bodies.mass
        self.inertia = bodies.inertia
        self.gravity_ref = np.array([0.0, 0.0, -system.gravity])
        self.use_compiled = track_kernel.AVAILABLE

    def __call__(self, t: float, kin) -> np.ndarray:
        st = self.frame.state(t)
        if self.use_compiled:
            out = np.empty((self.mass.size, 6))
            track_kernel.transport(
                self.mass,
                self.inertia,
                kin.position,
                np.ascontiguousarray(kin.velocity),
                kin.rotation,
                np.ascontiguousarray(kin.omega_body),
                np.ascontiguousarray(kin.total_omega_body),
                st["omega"],
                st["omega_dot"],
                st["origin_acceleration"],
                st["gravity"] - self.gravity_ref,
                out,
            )
            return out
        return self.evaluate_numpy(st, kin)

    def evaluate_numpy(self, st: dict, kin) -> np.ndarray:
        omega, omega_dot = st["omega"], st["omega_dot"]
        r, v_rel = kin.position, kin.velocity
        acc = (
            st["origin_acceleration"]
            + cross3(omega_dot, r)
            + cross3(omega, cross3(omega, r) + 2.0 * v_rel)
        )
        out = np.empty((self.mass.size, 6))
        out[:, :3] = self.mass[:, None] * (st["gravity"] - self.gravity_ref - acc)
        rot = kin.rotation
        omega_b = np.einsum("nji,j->ni", rot, omega)
        omega_dot_b = np.einsum("nji,j->ni", rot, omega_dot)
        inertia = self.inertia
        i_w = np.einsum("nij,nj->ni", inertia, kin.total_omega_body)
        i_omega = np.einsum("nij,nj->ni", inertia, omega_b)
        moment_b = (
            -np.einsum("nij,nj->ni", inertia, omega_dot_b - cross3(kin.omega_body, omega_b))
            - cross3(omega_b, i_w)
            - cross3(kin.omega_body, i_omega)
            - cross3(omega_b, i_omega)
        )
        out[:, 3:] = np.einsum("nij,nj->ni", rot, moment_b)  # world (F) axes
        return out


def local_rotations(d_phi: np.ndarray, d_psi: np.ndarray) -> np.ndarray:
    """R_local = Rz(d_psi) Rx(d_phi): orientation of local track frames relative to F."""
    angles = np.zeros((np.size(d_phi), 3))
    angles[:, 0] = d_phi
    angles[:, 2] = d_psi
    return rotation_matrices(angles)
