"""Hertz curvatures across the contact patch (docs/wheelrail.md, "Curvature across the patch").

The profiles are chains of arcs (UIC60: R300, R80, R13) and polynomials whose curvature jumps
at the joints. Hertz fed the pointwise curvature makes the wheel load at a given approach jump
where the contact point crosses a joint; the loaded car's wheels rang at their contact
resonance after every such crossing (docs/vehicle_on_track.md, "Raw wheel loads"). The
curvature that enters Hertz is each profile's mean over +/- curvature_smoothing of arc.
"""

import math

import numpy as np
import pytest

from tankcar_vehicle.wheelrail.contact import WheelRailContact, WheelRailParameters
from tankcar_vehicle.wheelrail.geometry import patch_mean_curvature
from tankcar_vehicle.wheelrail.profiles import UIC60Profile

MM = 1e-3


def test_patch_mean_is_the_arc_length_weighted_curvature_of_the_uic60_arcs():
    """Closed form on the UIC60 head (R300 crown to q = 10.5 mm, then R80): on the crown arc
    the arc length is s = R1 asin(q / R1), and the mean curvature over [s - w, s + w] is
    1/R1 away from the joint and ((s_j - s + w) / R1 + (s + w - s_j) / R2) / 2w where the
    window reaches over the joint s_j; the R80 arc's middle keeps 1/R2."""
    rail = UIC60Profile()
    half = 4.0 * MM
    samples = patch_mean_curvature(rail.sample(0.01 * MM, 0.0, 30.0 * MM), half)
    crown, middle = 300.0 * MM, 80.0 * MM
    joint = crown * math.asin(10.5 * MM / crown)
    for q_mm in (5.0, 6.0, 7.0, 8.0, 9.0, 10.0):
        q = q_mm * MM
        s = crown * math.asin(q / crown)
        over = max(0.0, s + half - joint)
        expected = ((2.0 * half - over) / crown + over / middle) / (2.0 * half)
        actual = np.interp(q, samples.lateral, samples.curvature)
        assert actual == pytest.approx(expected, rel=2e-3), q_mm
    # The R80 arc's middle (18 mm): more than w from both joints (10.5 and 25.988 mm).
    assert np.interp(18.0 * MM, samples.lateral, samples.curvature) == pytest.approx(
        1.0 / middle, rel=1e-3
    )
    # w = 0: the samples unchanged.
    raw = rail.sample(0.01 * MM, 0.0, 30.0 * MM)
    assert patch_mean_curvature(raw, 0.0) is raw


def _hertz_constant_across_the_joint(curvature_smoothing):
    """N / delta^1.5 of the right wheel's tread contact for a wheelset moved left by 4-7 mm at
    roll 1.02 mrad and a fixed height (the loaded car's wheelset 3 in the 300 m reverse curve of
    the crossover): the right wheel's contact crosses the rail's R300/R80 joint at y = 6.0 mm."""
    contact = WheelRailContact(
        {"rail_inclination": 0.0, "curvature_smoothing": curvature_smoothing, "use_table": False}
    )
    lateral = np.arange(4.0, 7.0, 0.02) * MM
    pose = np.zeros((lateral.size, 6))
    pose[:, 1], pose[:, 2], pose[:, 3] = lateral, 0.33 * MM, 1.02e-3
    velocity = np.zeros((lateral.size, 6))
    velocity[:, 4] = 17.0 / 0.475
    result = contact.evaluate(pose, velocity, 17.0)
    load = result.contact["normal_force"][:, 1, 0]
    approach = result.contact["penetration"][:, 1, 0]
    assert np.all(load > 0.0) and np.all(result.contact["normal_force"][:, 1, 1] == 0.0)
    return load / approach**1.5


def test_hertz_load_is_continuous_where_the_contact_crosses_a_rail_arc_joint():
    """With the default patch-mean curvature (4 mm) the Hertz constant N / delta^1.5 changes by
    less than 3 % per 0.02 mm of lateral displacement across the joint (measured 1.9 %: it
    rises from 87 to 132 GN/m^1.5 over 0.6 mm); with the pointwise curvature it jumps by more
    than 50 % within one such step (measured 290 %: B = (k_wheel + k_rail) / 2 falls from 2.9
    to 0.2 1/m, the near-conformal S1002 tread on the R300 crown). Direct contact search."""
    assert WheelRailParameters().curvature_smoothing == pytest.approx(4.0 * MM)
    smooth = _hertz_constant_across_the_joint(4.0 * MM)
    pointwise = _hertz_constant_across_the_joint(0.0)
    assert np.max(np.abs(np.diff(smooth)) / smooth[:-1]) < 0.03
    assert np.max(np.abs(np.diff(pointwise)) / pointwise[:-1]) > 0.50


def test_a_short_window_gives_back_the_pointwise_curvature_of_both_profiles():
    """Invariant of the secant form: as w -> 0, (theta(s + w) - theta(s - w)) / 2w tends to
    d theta / ds = h'' / (1 + h'^2)^1.5, the profiles' own signed curvature. Checked on the
    S1002 wheel (which the arc closed form above does not cover) and the UIC60 rail, away
    from the joints where the pointwise curvature jumps (points whose neighbours within
    0.5 mm differ by more than 1 % of the largest curvature are left out)."""
    from tankcar_vehicle.wheelrail.profiles import S1002Profile

    for profile in (S1002Profile(), UIC60Profile()):
        samples = profile.sample(0.05 * MM)
        mean = patch_mean_curvature(samples, 0.1 * MM).curvature
        kappa = samples.curvature
        scale = float(np.max(np.abs(kappa)))
        span = 10  # 0.5 mm of 0.05 mm samples
        padded = np.pad(kappa, span, mode="edge")
        windows = np.lib.stride_tricks.sliding_window_view(padded, 2 * span + 1)
        smooth = (windows.max(axis=1) - windows.min(axis=1)) < 0.01 * scale
        smooth[:span] = smooth[-span:] = False
        assert smooth.sum() > 0.8 * smooth.size, profile.name
        np.testing.assert_allclose(mean[smooth], kappa[smooth], rtol=0, atol=2e-3 * scale)
