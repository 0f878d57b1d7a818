"""Route geometry in curvilinear coordinates (SPEC 1, 5).

A route is a chain of segments along the route distance s. Every segment has a
curvature linear in s (tangent: 0; circular arc: constant; clothoid transition:
linear between its end values) and a cant linear in s (ramped over the
transitions). For any s the route gives

    heading  theta(s) = theta_0 + kappa_0 u + (kappa_1 - kappa_0) u^2 / (2 L),  u = s - s_0
    position x(s) = x_0 + int_0^u cos theta du',   y(s) = y_0 + int_0^u sin theta du'

in the frame of the route's start line (x along the start tangent, y to the left,
SPEC 1), so y(s) is the lateral offset of the route from its start line. Arcs and
tangents use the closed form; clothoids are integrated by Gauss-Legendre
quadrature (the integrand is entire, 24 nodes are exact to round-off for the
heading changes of railway transitions, see test_track_route).

Curvature is positive for a left-hand curve; cant is the height of the right rail
over the left one (positive in a left-hand curve, SPEC 1).

Beyond the ends the route continues with its end curvature and cant (constant,
zero derivatives), so wheelsets ahead of the car body reference point stay defined
when the body reaches the end of the route.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

_GAUSS_NODES, _GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(24)


@dataclass(frozen=True)
class Segment:
    """One route element with curvature and cant linear in s over its length."""

    kind: str  # "tangent", "arc" or "clothoid"
    length: float  # [m]
    curvature_start: float  # [1/m]
    curvature_end: float  # [1/m]
    cant_start: float  # [m]
    cant_end: float  # [m]
    label: str = ""

    @property
    def curvature_slope(self) -> float:
        """d kappa / ds over the segment [1/m^2]."""
        return (self.curvature_end - self.curvature_start) / self.length

    @property
    def cant_slope(self) -> float:
        """d cant / ds over the segment [-]."""
        return (self.cant_end - self.cant_start) / self.length


@dataclass(frozen=True)
class RouteSample:
    """Route quantities at an array of distances s (all arrays of the shape of s)."""

    s: np.ndarray  # route distance [m]
    x: np.ndarray  # position along the start line [m]
    lateral_offset: np.ndarray  # y: offset from the start line, positive left [m]
    heading: np.ndarray  # angle of the tangent to the start line [rad]
    curvature: np.ndarray  # [1/m]
    curvature_derivative: np.ndarray  # d kappa / ds [1/m^2]
    cant: np.ndarray  # [m]
    cant_derivative: np.ndarray  # d cant / ds [-]


def _advance(x0, y0, heading0, curvature0, curvature_slope, u):
    """Position and heading after a distance u along a linear-curvature element.

    Constant curvature (tangent, arc) uses the closed form written with sinc so that
    it is exact and free of cancellation for kappa -> 0:
        x = x0 + u cos(theta0 + kappa u / 2) sinc(kappa u / 2), y likewise with sin.
    Clothoids (curvature_slope != 0) use Gauss-Legendre quadrature over [0, u].
    Arguments are 1-d float arrays of one length.
    """
    heading = heading0 + curvature0 * u + 0.5 * curvature_slope * u * u
    half_turn = 0.5 * curvature0 * u
    # np.sinc(z) = sin(pi z) / (pi z)
    chord = u * np.sinc(half_turn / np.pi)
    x = x0 + chord * np.cos(heading0 + half_turn)
    y = y0 + chord * np.sin(heading0 + half_turn)
    spiral = curvature_slope != 0.0
    if spiral.any():
        us = u[spiral][:, None]
        t = 0.5 * us * (_GAUSS_NODES[None, :] + 1.0)
        theta = (
            heading0[spiral][:, None]
            + curvature0[spiral][:, None] * t
            + 0.5 * curvature_slope[spiral][:, None] * t * t
        )
        x[spiral] = x0[spiral] + 0.5 * us[:, 0] * (np.cos(theta) @ _GAUSS_WEIGHTS)
        y[spiral] = y0[spiral] + 0.5 * us[:, 0] * (np.sin(theta) @ _GAUSS_WEIGHTS)
    return x, y, heading


class Route:
    """A chain of :class:`Segment` evaluated at any route distance (vectorized).

    Construction precomputes the start distance and pose of every segment, so an
    evaluation is one ``searchsorted`` plus array arithmetic.
    """

    def __init__(self, segments: list[Segment]):
        if not segments:
            raise ValueError("a route needs at least one segment")
        self.segments = list(segments)
        for segment in self.segments:
            if not (np.isfinite(segment.length) and segment.length > 0.0):
                raise ValueError(f"{segment.label or segment.kind}: length must be positive")
        count = len(self.segments)
        self.length_of = np.array([seg.length for seg in self.segments])
        self.start_distance = np.concatenate(([0.0], np.cumsum(self.length_of)[:-1]))
        self.length = float(np.sum(self.length_of))
        curvature_start = np.array([seg.curvature_start for seg in self.segments])
        curvature_slope = np.array([seg.curvature_slope for seg in self.segments])
        # start pose of every segment, chained from (0, 0, 0)
        x = np.zeros(count + 1)
        y = np.zeros(count + 1)
        heading = np.zeros(count + 1)
        for i in range(count):
            xi, yi, hi = _advance(
                *(np.array([v]) for v in (x[i], y[i], heading[i])),
                np.array([curvature_start[i]]),
                np.array([curvature_slope[i]]),
                np.array([self.length_of[i]]),
            )
            x[i + 1], y[i + 1], heading[i + 1] = xi[0], yi[0], hi[0]
        first, last = self.segments[0], self.segments[-1]
        self.end_curvature = last.curvature_end
        self.end_cant = last.cant_end
        # Lookup table, one column per element: the segments, plus the two extensions of
        # constant curvature and cant (slopes 0) before the start and after the end.
        # Rows: start distance, x0, y0, heading0, kappa0, d kappa/ds, cant0, d cant/ds.
        before = [0.0, 0.0, 0.0, 0.0, first.curvature_start, 0.0, first.cant_start, 0.0]
        after = [
            self.length,
            x[-1],
            y[-1],
            heading[-1],
            last.curvature_end,
            0.0,
            last.cant_end,
            0.0,
        ]
        inner = [
            self.start_distance,
            x[:-1],
            y[:-1],
            heading[:-1],
            curvature_start,
            curvature_slope,
            np.array([seg.cant_start for seg in self.segments]),
            np.array([seg.cant_slope for seg in self.segments]),
        ]
        self._table = np.column_stack(
            [np.array(before), np.vstack(inner), np.array(after)]
        )  # (8, count + 2)
        self._x, self._y, self._heading = x, y, heading
        # the rows curvature_and_cant needs: start distance, kappa0, d kappa/ds, cant0, d cant/ds
        self._lookup = np.ascontiguousarray(self._table[[0, 4, 5, 6, 7]])

    @property
    def end_pose(self) -> tuple[float, float, float]:
        """(x, lateral offset, heading) at the end of the route."""
        return float(self._x[-1]), float(self._y[-1]), float(self._heading[-1])

    def evaluate(self, s) -> RouteSample:
        """Heading, curvature, cant, their s-derivatives and the position at distances s."""
        s = np.asarray(s, dtype=float)
        flat = np.atleast_1d(s).ravel()
        column = self._columns(flat)
        start, x0, y0, heading0, curvature0, curvature_slope, cant0, cant_slope = self._table[
            :, column
        ]
        u = flat - start
        x, y, heading = _advance(x0, y0, heading0, curvature0, curvature_slope, u)
        shape = s.shape
        return RouteSample(
            s=s,
            x=x.reshape(shape),
            lateral_offset=y.reshape(shape),
            heading=heading.reshape(shape),
            curvature=(curvature0 + curvature_slope * u).reshape(shape),
            curvature_derivative=curvature_slope.reshape(shape),
            cant=(cant0 + cant_slope * u).reshape(shape),
            cant_derivative=cant_slope.reshape(shape),
        )

    def _columns(self, s: np.ndarray) -> np.ndarray:
        """Table column of each distance: 0 before the start, 1..n the segments, n + 1
        after the end."""
        column = np.searchsorted(self.start_distance, s, side="right")
        column[s > self.length] = len(self.segments) + 1
        return column

    def curvature_and_cant(
        self, s: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(curvature, d curvature/ds, cant, d cant/ds) at the distances ``s`` (1-d array).

        What a track input needs, without the position and heading of :meth:`evaluate`
        (the same table and arithmetic, so the same values bit for bit; tested): one
        ``searchsorted`` and a few array operations per call.
        """
        start, curvature0, curvature_slope, cant0, cant_slope = self._lookup[:, self._columns(s)]
        u = s - start
        return (
            curvature0 + curvature_slope * u,
            curvature_slope,
            cant0 + cant_slope * u,
            cant_slope,
        )

    def breakpoints(self) -> np.ndarray:
        """Distances where one segment ends and the next starts (excluding 0 and the end)."""
        return self.start_distance[1:].copy()
