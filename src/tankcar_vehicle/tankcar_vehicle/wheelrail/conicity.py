"""Rigid-contact diagnostics: rolling-radius difference, contact angles, equivalent conicity.

For a lateral displacement y of a wheelset on straight, perfect track the rigid wheelset takes
the roll phi and height z at which both wheels just touch their rails (zero gap, no
penetration): min g_left(y, phi) + z = 0 and min g_right(y, phi) + z = 0. The governing contact
of each wheel is the one that touches; its rolling radius and contact angle give the
rolling-radius difference Delta r(y) = r_left - r_right and the contact-angle functions.

Equivalent conicity, EN 15302 by harmonic linearisation of Delta r (the first Fourier
coefficient of Delta r along a sinusoidal wheelset motion y = A sin(theta)):

    lambda_e(A) = 1 / (2 pi A) * integral_0^{2 pi} Delta r(A sin(theta)) sin(theta) d(theta)

which for a linear Delta r = 2 lambda y returns lambda. :func:`klingel_conicity` gives the
alternative of EN 15302's nonlinear kinematic-oscillation method (the wavelength of the
undamped Klingel motion y'' = -Delta r(y) / (2 e0 r0) with amplitude A, turned back into a
conicity with Klingel's formula L = 2 pi sqrt(e0 r0 / lambda)).

:func:`kinematic_conicity` and :func:`harmonic_conicity` work on a bare tabulated Delta r
function (lateral displacement, Delta r, both in m), so a published Delta r (the EN 15302 Annex
E reference cases) can be fed to them directly, and they handle an asymmetric wheelset (unequal
wheel diameters or profiles): the oscillation then runs between two turning points that are not
symmetric about y = 0, around the equilibrium where Delta r = 0. :func:`kinematic_conicity` is
EN 15302 Annex B (integration of the nonlinear kinematic equation, Klingel's formula on the
wavelength) with the amplitude taken as half the distance between the turning points;
:func:`klingel_conicity` is its special case with turning points at +-A about y = 0.

:func:`flangeway_clearance` is the static counterpart of :func:`flange_contact_onset`: the
lateral play of the centred wheelset between its flange and the rail gauge face, read off the
two profiles at the gauge measuring depth (no contact search, no roll).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from tankcar_cosim.units import MM

from .geometry import ZONE_FLANGE, SideGeometry, WheelsetGeometry, place_rail


class ConicityError(ValueError):
    """Bad input to the conicity diagnostics (the message names the parameter)."""


@dataclass(frozen=True)
class RigidContactFunctions:
    """Rigid-contact quantities over lateral displacements (arrays of shape (P,)); SI units."""

    lateral_displacement: np.ndarray
    roll: np.ndarray
    vertical: np.ndarray
    rolling_radius_left: np.ndarray
    rolling_radius_right: np.ndarray
    contact_angle_left: np.ndarray  # flange-positive sense on each wheel
    contact_angle_right: np.ndarray
    wheel_lateral_left: np.ndarray  # contact point on the wheel profile, s
    wheel_lateral_right: np.ndarray
    flange_left: np.ndarray  # bool: the touching contact is on the flange
    flange_right: np.ndarray

    @property
    def rolling_radius_difference(self) -> np.ndarray:
        return self.rolling_radius_left - self.rolling_radius_right

    @classmethod
    def from_rolling_radius_difference(
        cls, lateral_displacement, rolling_radius_difference, nominal_rolling_radius
    ) -> RigidContactFunctions:
        """A tabulated Delta r(y) (measured, or from another code) as contact functions:
        r_l,r = r0 +- Delta r / 2; roll, angles and contact points zero, no flange contact."""
        y = np.asarray(lateral_displacement, dtype=float)
        half = 0.5 * np.asarray(rolling_radius_difference, dtype=float)
        if half.shape != y.shape:
            raise ValueError(
                f"rolling_radius_difference has shape {half.shape}, lateral_displacement {y.shape}"
            )
        zeros = np.zeros_like(y)
        flags = np.zeros_like(y, dtype=bool)
        r0 = float(nominal_rolling_radius)
        return cls(y, zeros, zeros, r0 + half, r0 - half, zeros, zeros, zeros, zeros, flags, flags)


def _touching(side, y, phi):
    """Minimum valid gap per pose and the candidate quantities of that contact."""
    result = side.search(y, phi)
    gap = np.where(result["valid"] > 0.5, result["gap"], np.inf)
    zone = np.argmin(gap, axis=1)
    rows = np.arange(y.size)
    return gap[rows, zone], {name: value[rows, zone] for name, value in result.items()}, zone


def rigid_contact_functions(
    geometry: WheelsetGeometry,
    lateral_displacement,
    iterations: int = 40,
    tolerance=1e-9,
    roll: bool = True,
) -> RigidContactFunctions:
    """Roll, height and the governing contacts of the rigid wheelset at each y (m).

    With ``roll=False`` the wheelset is only shifted, not rolled: each wheel is lowered onto
    its own rail at phi = 0 and its governing contact is the minimum gap there (the usual
    simplification of conicity programs, and what reproduces the EN 15302 Annex E reference
    Delta r functions, see docs/wheelrail.md); ``roll`` is then zero and ``vertical`` the mean
    of the two wheels' drops.
    """
    y = np.atleast_1d(np.asarray(lateral_displacement, dtype=float))
    if y.ndim != 1 or not np.all(np.isfinite(y)):
        raise ConicityError("lateral_displacement must be a finite 1-D array (m)")
    left, right = geometry.left, geometry.right
    phi = np.zeros_like(y)
    if not roll:
        iterations = 0
    # Roll residual r(phi) = g_left(y, phi) - g_right(-y, -phi): the lever arms give a slope of
    # about d_l + d_r, but on a flange the roll also pushes the flange into the rail, so the
    # slope varies; secant steps (lever-arm slope as the fallback) converge in ~10 iterations.
    lever_slope = left.tape_circle_lateral + right.tape_circle_lateral
    previous_phi = previous_residual = None
    active = np.ones(y.size, dtype=bool)
    for _ in range(iterations):
        gap_left, _, _ = _touching(left, y[active], phi[active])
        gap_right, _, _ = _touching(right, -y[active], -phi[active])
        residual = np.full(y.size, 0.0)
        residual[active] = gap_left - gap_right
        slope = np.full(y.size, lever_slope)
        if previous_phi is not None:
            change = phi - previous_phi
            with np.errstate(divide="ignore", invalid="ignore"):
                secant = (residual - previous_residual) / change
            usable = np.abs(change) > 1e-12
            usable &= np.isfinite(secant) & (secant > 0.02 * lever_slope)
            usable &= secant < 5.0 * lever_slope
            slope = np.where(usable, secant, slope)
        previous_phi, previous_residual = phi.copy(), residual
        phi = phi - np.where(active, residual / slope, 0.0)
        active = np.abs(residual) > tolerance
        if not np.any(active):
            break
    gap_left, contact_left, zone_left = _touching(left, y, phi)
    gap_right, contact_right, zone_right = _touching(right, -y, -phi)
    if not (np.all(np.isfinite(gap_left)) and np.all(np.isfinite(gap_right))):
        raise ConicityError("lateral_displacement beyond the contact region of the profiles")
    return RigidContactFunctions(
        lateral_displacement=y,
        roll=phi,
        vertical=-0.5 * (gap_left + gap_right),
        rolling_radius_left=contact_left["rolling_radius"],
        rolling_radius_right=contact_right["rolling_radius"],
        contact_angle_left=contact_left["contact_angle"],
        contact_angle_right=contact_right["contact_angle"],
        wheel_lateral_left=contact_left["wheel_lateral"],
        wheel_lateral_right=contact_right["wheel_lateral"],
        flange_left=zone_left == ZONE_FLANGE,
        flange_right=zone_right == ZONE_FLANGE,
    )


def _check_amplitude(amplitude, functions: RigidContactFunctions):
    amplitude = float(amplitude)
    y = functions.lateral_displacement
    if not (amplitude > 0.0 and -amplitude >= y.min() - 1e-12 and amplitude <= y.max() + 1e-12):
        raise ConicityError(
            f"amplitude {amplitude / MM:.3f} mm must be > 0 and inside the tabulated "
            f"lateral displacements [{y.min() / MM:.2f}, {y.max() / MM:.2f}] mm"
        )
    return amplitude


def equivalent_conicity(functions: RigidContactFunctions, amplitude, samples: int = 2048):
    """EN 15302 equivalent conicity by harmonic linearisation of Delta r at amplitude A (m)."""
    amplitude = _check_amplitude(amplitude, functions)
    theta = (np.arange(samples) + 0.5) * (2.0 * np.pi / samples)
    delta_r = np.interp(
        amplitude * np.sin(theta),
        functions.lateral_displacement,
        functions.rolling_radius_difference,
    )
    # Midpoint rule on a periodic integrand is spectrally accurate for smooth Delta r.
    return float(np.mean(delta_r * np.sin(theta)) / amplitude)


def klingel_conicity(
    functions: RigidContactFunctions,
    amplitude,
    nominal_rolling_radius: float,
    half_contact_distance: float = 0.75,
    samples: int = 2048,
):
    """Conicity from the wavelength of the nonlinear Klingel motion at amplitude A (m).

    y'' = -Delta r(y) / (2 e0 r0) (derivative along the track) has the potential
    V(y) = int_0^y Delta r / (2 e0 r0); the quarter wavelength from 0 to A is
    int_0^A dy / sqrt(2 (V(A) - V(y))) = int_0^{pi/2} A cos(t) dt / sqrt(2 (V(A) - V(A sin t))).
    Both half-cycles are used, so an asymmetric Delta r is averaged.
    """
    amplitude = _check_amplitude(amplitude, functions)
    y = functions.lateral_displacement
    scale = 2.0 * half_contact_distance * nominal_rolling_radius
    increments = 0.5 * (
        functions.rolling_radius_difference[1:] + functions.rolling_radius_difference[:-1]
    )
    potential = np.concatenate([[0.0], np.cumsum(increments * np.diff(y))]) / scale
    potential -= np.interp(0.0, y, potential)
    t = (np.arange(samples) + 0.5) * (0.5 * np.pi / samples)
    wavelength = 0.0
    for sign in (1.0, -1.0):
        turning = np.interp(sign * amplitude, y, potential)
        drop = turning - np.interp(sign * amplitude * np.sin(t), y, potential)
        if np.any(drop <= 0.0):
            raise ConicityError("Delta r is not restoring over the amplitude; no oscillation")
        quarter = np.sum(amplitude * np.cos(t) / np.sqrt(2.0 * drop)) * (0.5 * np.pi / samples)
        wavelength += 2.0 * quarter
    return float(scale / 2.0 * (2.0 * np.pi / wavelength) ** 2)


def flange_contact_onset(
    functions: RigidContactFunctions,
    geometry: WheelsetGeometry | None = None,
    resolution: float = 0.001 * MM,
    roll: bool = True,
) -> float:
    """Smallest |y| (m) at which a touching contact lies on the flange (either wheel).

    Bracketed on the tabulated lateral displacements; with ``geometry`` the bracket is refined
    by bisection to ``resolution`` (``roll`` as the functions were computed, see
    :func:`rigid_contact_functions`). NaN if no flange contact occurs in the tabulated range.
    """
    y = functions.lateral_displacement
    flange = functions.flange_left | functions.flange_right
    if not np.any(flange):
        return float("nan")
    onsets = []
    for sign in (1.0, -1.0):
        side = sign * y >= 0.0
        on_flange = side & flange
        if not np.any(on_flange):
            continue
        first = float(np.min(np.abs(y[on_flange])))
        clear = side & ~flange & (np.abs(y) < first)
        last_clear = float(np.max(np.abs(y[clear]))) if np.any(clear) else 0.0
        if geometry is not None:
            low, high = last_clear, first
            while high - low > resolution:
                middle = 0.5 * (low + high)
                probe = rigid_contact_functions(geometry, np.array([sign * middle]), roll=roll)
                if probe.flange_left[0] or probe.flange_right[0]:
                    high = middle
                else:
                    low = middle
            first = high
        onsets.append(first)
    return float(min(onsets))


def linearised_circular_arc_conicity(
    side: SideGeometry, nominal_rolling_radius: float
) -> tuple[float, float]:
    """Small-amplitude conicity lambda0 and roll slope sigma = phi / y of the centred contact.

    Near the centred contact both profiles are circular arcs: the wheel's transverse radius
    R_w = (1 + F'^2)^1.5 / F'' at the contact point s0 (positive: concave, S1002 tread) and the
    rail's radius R_r there. Keeping the two arcs in contact while the wheelset moves by y and
    rolls by phi gives, to first order (derivation in docs/wheelrail.md, "Equivalent conicity:
    checks"; the structure of A.H. Wickens' 1965 linearisation of circular-arc profiles):

        phi = sigma y,    sigma = d0 / (l - r0 d0)
        Delta r = 2 lambda0 y,   lambda0 = d0 R_w / (R_w - R_r) * (1 + sigma (r0 + R_r + l d0))

    with d0 the contact angle, l the lateral distance of the contact point from the wheelset
    centre, r0 the nominal radius. Only the centred contact enters (s0, d0 and the rail
    curvature from the search at y = 0, F', F'' from the wheel profile), not Delta r, so it is
    an independent check of :func:`rigid_contact_functions` and the conicity evaluations.
    """
    centred = side.search(np.zeros(1), np.zeros(1))
    k = int(np.argmin(np.where(centred["valid"][0] > 0.5, centred["gap"][0], np.inf)))
    s0 = centred["wheel_lateral"][0, k]
    d0 = centred["contact_angle"][0, k]
    # The rail's own arc radius at the point (the profile geometry), not the patch-mean
    # curvature that Hertz uses (GeometryParameters.curvature_smoothing).
    pointwise = place_rail(side.rail_profile, replace(side.params, curvature_smoothing=0.0))
    rail_radius = 1.0 / pointwise.evaluate(centred["track_lateral"][:, k])[2][0]
    _, slope, second = side.wheel_profile.evaluate(np.array([s0]))
    wheel_radius = (1.0 + slope[0] ** 2) ** 1.5 / second[0]
    lever = side.tape_circle_lateral + s0
    r0 = nominal_rolling_radius
    sigma = d0 / (lever - r0 * d0)
    factor = 1.0 + sigma * (r0 + rail_radius + lever * d0)
    return float(d0 * wheel_radius / (wheel_radius - rail_radius) * factor), float(sigma)


def flangeway_clearance(side: SideGeometry, depth: float | None = None) -> float:
    """Lateral play (m) between the flange and the rail of the centred wheelset at a depth.

    With the wheelset centred and unrolled (y = 0, phi = 0, z = 0, so the tread just touches),
    the wheel point of the flange flank that lies ``depth`` below the top of the rail (default:
    the gauge measuring depth, 14 mm, EN 13848-1) and the rail's gauge side at the same depth
    are a horizontal distance c apart:

        c = Y_rail(-depth) - (d_w + s*),   F(s*) - h = depth,

    with F the wheel profile (radius increase over r0), h the height datum offset of the side
    (``SideGeometry.height_offset``, so the tape circle is h above the rail top) and d_w the
    lateral position of the tape circle. For the nominal pair at the gauge measuring depth
    Y_rail = gauge / 2 by construction, so c = (gauge - back_to_back) / 2 - (flange thickness
    measured at that depth). This is the "flangeway clearance" a tread-to-flange transition is
    usually quoted by; the rigid contact reaches the flange a little earlier (see
    docs/wheelrail.md), because the wheelset rolls toward the flanging side on the way.

    The flank point s* is found by bisection on the flange flank, between the flange tip
    (the maximum of F) and the tread/flange zone boundary, where F is monotonic.
    """
    params = side.params
    depth = params.gauge_measuring_depth if depth is None else float(depth)
    if not (np.isfinite(depth) and 0.0 < depth < params.rail_depth_max):
        raise ConicityError(
            f"depth must be in (0, rail_depth_max = {params.rail_depth_max / MM:.1f} mm), "
            f"got {depth!r}"
        )
    wheel = side.wheel
    flank = wheel.lateral < params.zone_boundary
    tip = int(np.argmax(np.where(flank, wheel.height, -np.inf)))
    low, high = float(wheel.lateral[tip]), float(params.zone_boundary)

    def below_rail_top(s):
        return float(side.wheel_profile.evaluate(np.array([s]))[0][0]) - side.height_offset

    if not below_rail_top(high) < depth < below_rail_top(low):
        raise ConicityError(
            f"depth {depth / MM:.2f} mm is not reached on the flange flank of "
            f"{side.wheel_profile.name} (flank spans {below_rail_top(high) / MM:.2f} to "
            f"{below_rail_top(low) / MM:.2f} mm below the rail top)"
        )
    for _ in range(60):  # F decreases from the tip (low) to the zone boundary (high)
        middle = 0.5 * (low + high)
        if below_rail_top(middle) > depth:
            low = middle
        else:
            high = middle
    flank_point = 0.5 * (low + high)
    rail = side.rail
    crown = int(np.argmax(rail.height))
    gauge_side_lateral = rail.lateral_start + rail.spacing * np.arange(crown + 1)
    gauge_side_height = rail.height[: crown + 1]
    if not gauge_side_height[0] <= -depth:
        raise ConicityError(f"rail profile does not reach {depth / MM:.2f} mm on its gauge side")
    rail_lateral = float(np.interp(-depth, gauge_side_height, gauge_side_lateral))
    return rail_lateral - (side.tape_circle_lateral + flank_point)


# --------------------------------------------------------------------------------------------
# Conicity of a bare tabulated Delta r function (EN 15302 Annex B; harmonic linearisation)
# --------------------------------------------------------------------------------------------


def _delta_r_table(lateral, delta_r):
    """Validated (y, Delta r) arrays: 1-D, finite, same length >= 3, y strictly increasing."""
    y = np.asarray(lateral, dtype=float)
    d = np.asarray(delta_r, dtype=float)
    if y.ndim != 1 or y.shape != d.shape or y.size < 3:
        raise ConicityError(
            "lateral and delta_r must be 1-D arrays of equal length >= 3 "
            f"(got shapes {y.shape} and {d.shape})"
        )
    if not (np.all(np.isfinite(y)) and np.all(np.isfinite(d))):
        raise ConicityError("lateral and delta_r must be finite (no NaN or inf)")
    if not np.all(np.diff(y) > 0.0):
        raise ConicityError("lateral must be strictly increasing")
    return y, d


class _RestoringPotential:
    """V(y) = int Delta r dy of a piecewise-linear Delta r, with its single valley.

    Delta r is linear between the table points, so V is exactly piecewise quadratic: on
    [y_k, y_k+1], V = V_k + d_k t + m_k t^2 / 2 with t = y - y_k. The wheelset's kinematic
    motion y'' = -Delta r / (2 e0 r0) is a motion in this potential; the equilibrium is its
    minimum. Delta r must be restoring (<= 0 left of the valley, >= 0 right of it).
    """

    def __init__(self, lateral, delta_r):
        self.y, self.d = _delta_r_table(lateral, delta_r)
        self.h = np.diff(self.y)
        self.m = np.diff(self.d) / self.h
        self.v = np.concatenate([[0.0], np.cumsum(0.5 * (self.d[1:] + self.d[:-1]) * self.h)])
        scale = float(np.max(np.abs(self.d)))
        if scale == 0.0:
            raise ConicityError("delta_r is zero everywhere: no restoring motion, no conicity")
        tolerance = 1e-9 * scale
        negative = np.flatnonzero(self.d < -tolerance)
        positive = np.flatnonzero(self.d > tolerance)
        if negative.size == 0 or positive.size == 0 or negative[-1] > positive[0]:
            raise ConicityError(
                "delta_r is not restoring: it must be <= 0 below and >= 0 above one "
                "equilibrium (change sign once, from negative to positive, with increasing y)"
            )
        # Valley: between the last negative and the first positive table point; a zero plateau
        # (a cylindrical band of the profiles) is a flat valley, whose middle is taken.
        low, high = int(negative[-1]), int(positive[0])
        if high == low + 1:  # sign change inside one segment
            self.equilibrium = float(self.y[low] - self.d[low] / self.m[low])
        else:
            self.equilibrium = float(0.5 * (self.y[low + 1] + self.y[high - 1]))
        self.minimum = self.value(np.array([self.equilibrium]))[0]

    def value(self, y):
        k = np.clip(np.searchsorted(self.y, y, side="right") - 1, 0, self.h.size - 1)
        t = y - self.y[k]
        return self.v[k] + self.d[k] * t + 0.5 * self.m[k] * t * t

    def turning_point(self, level, side):
        """y on the rising (side +1) or falling (side -1) branch where V = level."""
        if side > 0:
            start = int(np.searchsorted(self.y, self.equilibrium, side="right"))
            above = np.flatnonzero(self.v[start:] >= level)
            if above.size == 0:
                return None
            k = start + int(above[0]) - 1  # level is reached in segment k (y_k, y_k+1]
        else:
            stop = int(np.searchsorted(self.y, self.equilibrium, side="left"))
            above = np.flatnonzero(self.v[:stop] >= level)
            if above.size == 0:
                return None
            k = int(above[-1])  # level is reached in segment k [y_k, y_k+1)
        # Solve V_k + d_k t + m_k t^2 / 2 = level on this segment (the root inside it).
        a, b, c = 0.5 * self.m[k], self.d[k], self.v[k] - level
        if abs(a) * self.h[k] < 1e-12 * max(abs(b), 1e-300):
            t = -c / b
        else:
            root = np.sqrt(max(b * b - 4.0 * a * c, 0.0))
            candidates = np.array([(-b + root) / (2.0 * a), (-b - root) / (2.0 * a)])
            inside = (candidates >= -1e-12 * self.h[k]) & (candidates <= self.h[k] * (1 + 1e-12))
            if not np.any(inside):  # rounding at a segment end
                t = float(np.clip(candidates[np.argmin(np.abs(candidates))], 0.0, self.h[k]))
            else:
                roots = candidates[inside]
                t = float(roots.max() if side > 0 else roots.min())
        return float(self.y[k] + t)

    def turning_points(self, amplitude):
        """(y1, y2, level) with V(y1) = V(y2) = level and (y2 - y1) / 2 = amplitude."""
        ceiling = min(self.v[0], self.v[-1])

        def span(level):
            return self.turning_point(level, +1) - self.turning_point(level, -1)

        if not ceiling > self.minimum or span(ceiling) < 2.0 * amplitude:
            largest = 0.5 * span(ceiling) if ceiling > self.minimum else 0.0
            raise ConicityError(
                f"amplitude {amplitude / MM:.3f} mm exceeds the largest oscillation the "
                f"tabulated delta_r allows ({largest / MM:.3f} mm: one turning point would "
                "leave the table)"
            )
        low, high = self.minimum, ceiling
        for _ in range(200):  # the span grows monotonically with the level
            middle = 0.5 * (low + high)
            if span(middle) < 2.0 * amplitude:
                low = middle
            else:
                high = middle
            if high - low <= 1e-15 * (abs(high) + abs(self.minimum)):
                break
        level = 0.5 * (low + high)
        return self.turning_point(level, -1), self.turning_point(level, +1), level


def kinematic_conicity(lateral, delta_r, amplitude, samples: int = 4096) -> float:
    """EN 15302 Annex B equivalent conicity of a tabulated Delta r at amplitude A (m).

    Delta r(y) = r_1 - r_2 (the wheel toward which y points minus the other), linear between
    the table points. The undamped kinematic (Klingel) motion y'' = -Delta r(y) / (2 e0 r0)
    conserves psi^2 e0 r0 + V(y), V = int Delta r dy (psi = dy/dx, the yaw); it runs between the
    turning points y1 < y_eq < y2 with V(y1) = V(y2) = C, and the amplitude is A = (y2 - y1) / 2.
    Its wavelength is L = 2 sqrt(e0 r0) I, I = int_y1^y2 dy / sqrt(C - V(y)); the conicity is
    Klingel's formula solved for it, tan(gamma_e) = 4 pi^2 e0 r0 / L^2 = (pi / I)^2, so e0 and r0
    cancel (EN 15302:2008 Annex B; the same steps as the Annex's wavelength integration, here
    exact for the piecewise-linear Delta r up to the quadrature).

    The integral is split at the equilibrium and each branch substituted y = y_eq + (y_t - y_eq)
    sin(theta), which removes the inverse-square-root singularity at the turning point; midpoint
    rule with ``samples`` points per branch. For Delta r = 2 lambda y it returns lambda; for a
    cone pair of different slopes on the two sides (2a y, 2b y) it returns
    4 / (1/sqrt(a) + 1/sqrt(b))^2 (tests).
    """
    amplitude = float(amplitude)
    if not (np.isfinite(amplitude) and amplitude > 0.0):
        raise ConicityError(f"amplitude must be > 0 (m), got {amplitude!r}")
    potential = _RestoringPotential(lateral, delta_r)
    y1, y2, level = potential.turning_points(amplitude)
    centre = potential.equilibrium
    theta = (np.arange(samples) + 0.5) * (0.5 * np.pi / samples)
    integral = 0.0
    for turning in (y1, y2):
        reach = turning - centre
        y = centre + reach * np.sin(theta)
        drop = level - potential.value(y)
        if np.any(drop <= 0.0):
            raise ConicityError("delta_r is not restoring between the turning points")
        integral += abs(reach) * np.sum(np.cos(theta) / np.sqrt(drop)) * (0.5 * np.pi / samples)
    return float((np.pi / integral) ** 2)


def harmonic_conicity(
    lateral, delta_r, amplitude, samples: int = 2048, about_equilibrium: bool = True
) -> float:
    """Harmonic linearisation of a tabulated Delta r at amplitude A (m).

    The wheelset is assumed to move as y = y_c + A sin(theta); the conicity is the first
    Fourier coefficient, lambda = 1/(2 pi A) int Delta r(y_c + A sin t) sin t dt. With
    ``about_equilibrium`` the centre y_c is the bias at which the mean of Delta r over the
    cycle vanishes (the wheelset oscillates about the position where it rolls straight, which
    for an asymmetric pair is not y = 0); without it y_c = 0, which is
    :func:`equivalent_conicity`. For Delta r = 2 lambda (y - y0) it returns lambda at any A.
    """
    y, d = _delta_r_table(lateral, delta_r)
    amplitude = float(amplitude)
    if not (np.isfinite(amplitude) and amplitude > 0.0):
        raise ConicityError(f"amplitude must be > 0 (m), got {amplitude!r}")
    theta = (np.arange(samples) + 0.5) * (2.0 * np.pi / samples)
    wave = amplitude * np.sin(theta)

    def mean_delta_r(centre):
        return float(np.mean(np.interp(centre + wave, y, d)))

    low, high = y[0] + amplitude, y[-1] - amplitude
    if not low <= high:
        raise ConicityError(
            f"amplitude {amplitude / MM:.3f} mm does not fit in the tabulated lateral range"
        )
    centre = 0.0
    if about_equilibrium:
        slack = 1e-12 * float(np.max(np.abs(d)))
        if not (mean_delta_r(low) <= slack and mean_delta_r(high) >= -slack):
            raise ConicityError(
                f"amplitude {amplitude / MM:.3f} mm does not fit: no centre in "
                f"[{low / MM:.3f}, {high / MM:.3f}] mm makes the mean delta_r vanish"
            )
        for _ in range(100):
            centre = 0.5 * (low + high)
            if mean_delta_r(centre) < 0.0:
                low = centre
            else:
                high = centre
        centre = 0.5 * (low + high)
    elif not (y[0] - 1e-12 <= -amplitude and amplitude <= y[-1] + 1e-12):
        raise ConicityError(
            f"amplitude {amplitude / MM:.3f} mm is outside the tabulated lateral range"
        )
    return float(np.mean(np.interp(centre + wave, y, d) * np.sin(theta)) / amplitude)
