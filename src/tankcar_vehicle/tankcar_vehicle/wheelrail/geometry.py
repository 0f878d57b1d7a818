"""Contact geometry of a wheel on its rail: placement of the profiles and the contact search.

Frames (SPEC 1): track frame x along the track, y to the left, z up, origin on the centre line
at top-of-rail height. Everything here is written for the LEFT wheel on the LEFT rail; the
right side is handled by mirroring (y -> -y, roll -> -roll, see :class:`WheelsetGeometry`), so
one :class:`SideGeometry` serves both sides of a symmetric wheelset and asymmetric (worn)
profiles just use two of them.

Wheel placement. The wheel profile point at profile coordinate s (m, toward the field side)
lies at axle-lateral coordinate xi = d_w + s from the wheelset centre, with d_w = back_to_back/2
+ (distance of the tape circle from the flange back, 70 mm for S1002), and at rolling radius
r = r0 + F(s). For a wheelset at lateral displacement y and roll phi (positive lifts the left
wheel), the yaw-free cross-section through the axle is the exact contact line of a body of
revolution, and its points are in the track frame

    Y = y + xi cos(phi) + r sin(phi),      Z = z_c + xi sin(phi) - r cos(phi).

Yaw is neglected in the geometry (the contact point lead of a yawed wheelset is second order in
the yaw angle; documented in docs/wheelrail.md). The vertical gap to the rail surface Z_r(Y) is
g = Z - Z_r(Y); a vertical displacement dz of the wheelset adds dz to every g, so the contact
locations depend only on (y, phi) and the table in :mod:`.contact_table` is two-dimensional.

Rail placement. The rail profile (a vertical rail; a file canted by its authors is turned back
when it is read, see :func:`.profiles.read_simpack_profile`) is turned by the rail inclination
(the head leans toward the track centre, so the field side rises) and placed with its top at
Z = 0 and its gauge face, at the gauge measuring depth 14 mm below the top (EN 13848-1), at
Y = gauge/2. Because the placement follows the turn, the pivot of the turn does not matter: a
turn about any other point differs by a translation, which the placement removes.

Contact points. The wheel is split into a tread zone (s >= zone_boundary) and a flange zone
(s < zone_boundary); the minimum of g in each zone is a contact candidate, refined by a
parabola through the three samples around it. A flange-zone candidate counts only when it is a
genuine (interior) local minimum; a tread-zone minimum sitting on the zone boundary counts only
when the flange zone has no contact of its own (then it is the same contact seen from its edge).
Two candidates with negative gap are a two-point contact.

Curvatures. The transverse curvatures a candidate carries are the ones Hertz uses: each
profile's curvature averaged over an arc of +/- ``curvature_smoothing`` around the point
(:func:`patch_mean_curvature`), i.e. across the contact patch rather than on its centre line.
Both profiles are chains of arcs and polynomials whose curvature jumps at the joints (UIC60:
R300 to R80 at 10.2 mm from the crown); a patch 8-28 mm wide that straddles a joint does not
see the jump, while Hertz fed the pointwise value does (its load at a given approach jumps by
35 % within 0.02 mm of lateral displacement there; docs/wheelrail.md "Curvature across the
patch"). The placement, contact angle and rolling radius stay pointwise.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tankcar_cosim.units import MM

from .profiles import Profile, ProfileError, ProfileSamples

ZONE_TREAD = 0
ZONE_FLANGE = 1
ZONE_NAMES = ("tread", "flange")

#: Quantities of one contact candidate, in the left-side frame, at vertical displacement z = 0.
CANDIDATE_FIELDS = (
    "gap",  # vertical gap Z - Z_rail at z = 0, m (negative: penetration)
    "wheel_lateral",  # wheel profile coordinate s of the point, m
    "track_lateral",  # Y of the point in the track frame, m
    "track_vertical",  # Z of the point (rail surface) at z = 0, m
    "contact_angle",  # atan(dZ_rail/dY) at the point, track frame, rad (positive to the flange)
    "rolling_radius",  # r0 + F(s), m
    "wheel_curvature",  # convex transverse curvature of the wheel (patch mean, see below), 1/m
    "rail_curvature",  # convex transverse curvature of the rail (patch mean), 1/m
    "valid",  # 1.0 if the candidate is a contact point (may still have positive gap)
)


@dataclass
class GeometryParameters:
    """Placement of a wheelset on its track (SI units)."""

    nominal_rolling_radius: float = 0.475  # r0 at the tape circle, m (SPEC/lead)
    back_to_back: float = 1.360  # flange back spacing, m (SPEC 2.6)
    gauge: float = 1.435  # track gauge, m
    rail_inclination: float = 1.0 / 40.0  # tan of the rail cant angle (0 or 1/40, 1/20 ...)
    gauge_measuring_depth: float = 14.0 * MM  # below the top of rail, EN 13848-1
    tape_circle_from_flange_back: float = 70.0 * MM  # S1002 (EN 13715)
    wheel_spacing: float = 0.1 * MM  # sampling of the wheel profile for the search, m
    rail_spacing: float = 0.01 * MM  # resolution of the rail surface table, m
    zone_boundary: float = -35.0 * MM  # s between the flange zone and the tread zone, m
    wheel_range: tuple[float, float] = (-68.0 * MM, 58.0 * MM)  # searched part of the wheel, m
    rail_depth_max: float = 20.0 * MM  # deepest rail point that can carry a contact, m
    # Half-length (arc length along each profile, m) over which the transverse curvature that
    # enters Hertz is averaged: the curvature across the contact patch, not on its centre
    # line (:func:`patch_mean_curvature`); 0: pointwise. WheelRailParameters sets 4 mm.
    curvature_smoothing: float = 0.0

    def validate(self) -> None:
        checks = {
            "nominal_rolling_radius": self.nominal_rolling_radius > 0.1,
            "back_to_back": 1.0 < self.back_to_back < self.gauge,
            "gauge": 1.0 < self.gauge < 2.0,
            "rail_inclination": 0.0 <= self.rail_inclination <= 0.2,
            "gauge_measuring_depth": 0.0 < self.gauge_measuring_depth < 0.03,
            "wheel_spacing": 0.0 < self.wheel_spacing <= 1.0 * MM,
            "rail_spacing": 0.0 < self.rail_spacing <= self.wheel_spacing,
            "rail_depth_max": self.gauge_measuring_depth < self.rail_depth_max < 0.05,
            "wheel_range": self.wheel_range[0] < self.zone_boundary < self.wheel_range[1],
            "curvature_smoothing": 0.0 <= self.curvature_smoothing <= 20.0 * MM,
        }
        for name, ok in checks.items():
            value = getattr(self, name)
            if not (ok and np.all(np.isfinite(value))):
                raise ProfileError(f"wheel-rail geometry parameter '{name}' out of range: {value}")


@dataclass(frozen=True)
class RailSurface:
    """The placed rail as Z_r(Y) on a uniform grid in Y (left rail, track frame)."""

    lateral_start: float
    spacing: float
    height: np.ndarray
    slope_angle: np.ndarray
    convex_curvature: np.ndarray

    @property
    def lateral_end(self) -> float:
        return self.lateral_start + self.spacing * (self.height.size - 1)

    def evaluate(self, lateral: np.ndarray):
        """Z_r, slope angle and convex curvature at Y by linear interpolation.

        Outside the rail head the height is -1 m (no rail), so the gap there is large.
        """
        position = (lateral - self.lateral_start) / self.spacing
        index = np.clip(position.astype(np.int64), 0, self.height.size - 2)
        weight = np.clip(position - index, 0.0, 1.0)
        outside = (position < 0.0) | (position > self.height.size - 1)

        def lerp(values):
            return values[index] * (1.0 - weight) + values[index + 1] * weight

        height = np.where(outside, -1.0, lerp(self.height))
        return height, lerp(self.slope_angle), lerp(self.convex_curvature)


def patch_mean_curvature(samples: ProfileSamples, half_length: float) -> ProfileSamples:
    """The samples with their curvature averaged over the arc [s - w, s + w] around each point.

    With theta = atan(dh/dq) the tangent angle and s the arc length, the curvature is
    d theta / ds, so its mean over the arc is the secant form

        kappa_w(s) = (theta(s + w) - theta(s - w)) / (2 w)

    (the window is cut at the ends of the sampled curve and divided by its actual length).
    w = 0 returns the samples unchanged.
    """
    if half_length <= 0.0:
        return samples
    slope = np.tan(samples.slope_angle)
    step = np.diff(samples.lateral) * np.sqrt(1.0 + (0.5 * (slope[1:] + slope[:-1])) ** 2)
    arc = np.concatenate(([0.0], np.cumsum(step)))
    low = np.maximum(arc - half_length, arc[0])
    high = np.minimum(arc + half_length, arc[-1])
    theta = samples.slope_angle
    mean = (np.interp(high, arc, theta) - np.interp(low, arc, theta)) / (high - low)
    return ProfileSamples(samples.lateral, samples.height, samples.slope_angle, mean)


def place_rail(rail: Profile, params: GeometryParameters) -> RailSurface:
    """Turn the rail by its inclination and place it (left rail, track frame)."""
    samples = patch_mean_curvature(rail.sample(params.rail_spacing), params.curvature_smoothing)
    cant = np.arctan(params.rail_inclination)
    # Profile frame (q toward the field, h down) -> track (Y = q, Z = -h), turned by +cant
    # about x, which lifts the field side (the head leans toward the track centre).
    lateral = samples.lateral * np.cos(cant) + samples.height * np.sin(cant)
    vertical = samples.lateral * np.sin(cant) - samples.height * np.cos(cant)
    slope_angle = -samples.slope_angle + cant
    curvature = samples.curvature
    vertical = vertical - vertical.max()
    # Gauge face: walking from the crown toward the gauge side (-Y), the first point at the
    # measuring depth (found on the parametric curve, so a vertical flank is no problem).
    crown = int(np.argmax(vertical))
    below = np.flatnonzero(vertical[:crown] <= -params.gauge_measuring_depth)
    if below.size == 0:
        raise ProfileError(
            f"rail profile {rail.name}: gauge side does not reach the gauge measuring depth"
        )
    k = int(below[-1])
    gauge_face = np.interp(-params.gauge_measuring_depth, vertical[k : k + 2], lateral[k : k + 2])
    # The part a wheel can reach from above: between the outermost points on either side
    # (an overhanging flank under a steep inclination is cut off) and above rail_depth_max.
    window = slice(int(np.argmin(lateral)), int(np.argmax(lateral)) + 1)
    lateral, vertical = lateral[window], vertical[window]
    slope_angle, curvature = slope_angle[window], curvature[window]
    usable = vertical >= -params.rail_depth_max
    first, last = np.flatnonzero(usable)[[0, -1]]
    window = slice(first, last + 1)
    lateral, vertical = lateral[window], vertical[window]
    slope_angle, curvature = slope_angle[window], curvature[window]
    # A flank that is vertical after the inclination (1/20 on a 1:20 flank) keeps only its top
    # point: a point is kept if it lies strictly left of every later point.
    later_minimum = np.minimum.accumulate(lateral[::-1])[::-1]
    keep = np.append(lateral[:-1] < later_minimum[1:] - 1e-12, True)
    lateral, vertical = lateral[keep], vertical[keep]
    slope_angle, curvature = slope_angle[keep], curvature[keep]
    if lateral.size < 10 or vertical.max() < -1e-6:
        raise ProfileError(
            f"rail profile {rail.name}: running surface is not a function of the lateral "
            f"coordinate after the inclination {params.rail_inclination}"
        )
    lateral = lateral + (params.gauge / 2.0 - gauge_face)
    grid = np.arange(lateral[0], lateral[-1], params.rail_spacing)
    return RailSurface(
        lateral_start=float(grid[0]),
        spacing=params.rail_spacing,
        height=np.interp(grid, lateral, vertical),
        slope_angle=np.interp(grid, lateral, slope_angle),
        convex_curvature=np.interp(grid, lateral, curvature),
    )


class SideGeometry:
    """One wheel profile on one rail profile, in the left-side frame (see module docstring)."""

    def __init__(self, wheel: Profile, rail: Profile, params: GeometryParameters | None = None):
        self.params = params or GeometryParameters()
        self.params.validate()
        p = self.params
        self.wheel_profile = wheel
        self.rail_profile = rail
        self.wheel: ProfileSamples = patch_mean_curvature(
            wheel.sample(p.wheel_spacing, *p.wheel_range), p.curvature_smoothing
        )
        if self.wheel.lateral.size < 10:
            raise ProfileError(f"wheel profile {wheel.name}: too few points in wheel_range")
        self.rail = place_rail(rail, p)
        self.tape_circle_lateral = p.back_to_back / 2.0 + p.tape_circle_from_flange_back
        self._axle_lateral = self.tape_circle_lateral + self.wheel.lateral
        self._radius = p.nominal_rolling_radius + self.wheel.height
        # Index of the first tread-zone sample; flange zone is [0, split).
        self._split = int(np.searchsorted(self.wheel.lateral, p.zone_boundary))
        if not 3 <= self._split <= self.wheel.lateral.size - 3:
            raise ProfileError("zone_boundary leaves a contact zone with fewer than 3 samples")
        self.height_offset = 0.0
        # z = 0 is the centred wheelset just touching its rail (SPEC is silent; decision in doc).
        self.height_offset = -float(np.min(self.search(np.zeros(1), np.zeros(1))["gap"][0]))

    # ----------------------------------------------------------------------------------------
    def gap_function(self, lateral_displacement, roll):
        """Vertical gap g (m) at z = 0 for every wheel sample: arrays of shape (P, M)."""
        y = np.asarray(lateral_displacement, dtype=float).reshape(-1, 1)
        phi = np.asarray(roll, dtype=float).reshape(-1, 1)
        cos_phi, sin_phi = np.cos(phi), np.sin(phi)
        track_lateral = y + self._axle_lateral * cos_phi + self._radius * sin_phi
        track_vertical = (
            self.params.nominal_rolling_radius
            + self._axle_lateral * sin_phi
            - self._radius * cos_phi
            + self.height_offset
        )
        rail_height, _, _ = self.rail.evaluate(track_lateral)
        return track_vertical - rail_height, track_lateral

    def search(self, lateral_displacement, roll, chunk: int = 512) -> dict[str, np.ndarray]:
        """Direct contact search for poses (y, phi) (1-D arrays of equal length P).

        Returns a dict of arrays of shape (P, 2) (zone tread, zone flange) for every name in
        :data:`CANDIDATE_FIELDS`, in the left-side frame at z = 0.
        """
        y = np.atleast_1d(np.asarray(lateral_displacement, dtype=float))
        phi = np.atleast_1d(np.asarray(roll, dtype=float))
        if y.shape != phi.shape or y.ndim != 1:
            raise ValueError("search: lateral_displacement and roll must be 1-D, same length")
        out = {name: np.empty((y.size, 2)) for name in CANDIDATE_FIELDS}
        for start in range(0, y.size, chunk):
            part = slice(start, start + chunk)
            result = self._search_chunk(y[part], phi[part])
            for name in CANDIDATE_FIELDS:
                out[name][part] = result[name]
        return out

    def _search_chunk(self, y, phi):
        gap, _ = self.gap_function(y, phi)
        samples = gap.shape[1]
        split = self._split
        rows = np.arange(y.size)
        flange_index = np.argmin(gap[:, :split], axis=1)
        tread_index = split + np.argmin(gap[:, split:], axis=1)
        flange_interior = (flange_index >= 1) & (flange_index <= split - 2)
        tread_on_boundary = tread_index <= split
        tread_valid = ~tread_on_boundary | ~flange_interior
        # A flange-zone minimum that is interior is a local minimum of the whole gap function.
        flange_valid = flange_interior
        results = {}
        for zone, index, valid in (
            (ZONE_TREAD, tread_index, tread_valid),
            (ZONE_FLANGE, flange_index, flange_valid),
        ):
            index = np.clip(index, 1, samples - 2)
            left, centre, right = gap[rows, index - 1], gap[rows, index], gap[rows, index + 1]
            curvature = left - 2.0 * centre + right
            safe = np.where(curvature > 1e-15, curvature, 1.0)
            offset = np.where(curvature > 1e-15, 0.5 * (left - right) / safe, 0.0)
            offset = np.clip(offset, -0.5, 0.5)
            minimum = centre - 0.125 * (left - right) * offset
            results[zone] = self._describe(index, offset, minimum, y, phi, valid)
        return {
            name: np.stack([results[ZONE_TREAD][name], results[ZONE_FLANGE][name]], axis=1)
            for name in CANDIDATE_FIELDS
        }

    def _describe(self, index, offset, gap, y, phi, valid):
        """Contact quantities at fractional wheel-sample position index + offset."""
        base = np.where(offset < 0.0, index - 1, index)
        weight = np.where(offset < 0.0, 1.0 + offset, offset)

        def lerp(values):
            return values[base] * (1.0 - weight) + values[base + 1] * weight

        wheel_lateral = lerp(self.wheel.lateral)
        radius = self.params.nominal_rolling_radius + lerp(self.wheel.height)
        axle_lateral = self.tape_circle_lateral + wheel_lateral
        track_lateral = y + axle_lateral * np.cos(phi) + radius * np.sin(phi)
        rail_height, rail_angle, rail_curvature = self.rail.evaluate(track_lateral)
        # Wheel surface slope in the track frame: the profile rises toward the flange (F' < 0
        # on the tread gives a positive angle), turned by the roll.
        wheel_angle = -lerp(self.wheel.slope_angle) + phi
        return {
            "gap": gap,
            "wheel_lateral": wheel_lateral,
            "track_lateral": track_lateral,
            "track_vertical": rail_height,
            # At a minimum of the vertical gap the two tangents coincide; the wheel's is smooth
            # across the rail table and is used (they differ by O(sample spacing)).
            "contact_angle": wheel_angle,
            "rolling_radius": radius,
            "wheel_curvature": -lerp(self.wheel.curvature),
            "rail_curvature": rail_curvature,
            "valid": valid.astype(float),
        }


class WheelsetGeometry:
    """Both wheels of a wheelset: the left side directly, the right side mirrored.

    Mirroring: the right wheel on the right rail at (y, phi, rail lateral shift e) is the left
    geometry at (-y, -phi, -e); its lateral track coordinates and contact angles change sign.
    Contact angles are reported in the "flange-positive" sense on both sides (the left-side
    frame value), which is what Nadal's formula uses.
    """

    def __init__(self, left: SideGeometry, right: SideGeometry | None = None):
        self.left = left
        self.right = right if right is not None else left

    @classmethod
    def from_profiles(cls, wheel: Profile, rail: Profile, params: GeometryParameters | None = None):
        return cls(SideGeometry(wheel, rail, params))

    def sides(self):
        """(side geometry, mirror sign) for left (+1) and right (-1)."""
        return ((self.left, 1.0), (self.right, -1.0))
