"""The macro step's Python glue reuses what does not change between steps; results stay
bit for bit those of building everything afresh every step.

``MultibodySystem.reuse_step_arrays`` (default True) keeps the multi-rate split (body mask,
fast/slow contact and spring indices) and, for the single-rate step, the unused placeholder
arrays of ``multirate_arrays`` between macro steps; ``kernel_model_arrays()`` of the whole
model hands out the arrays themselves. The oracle is the previous path, kept selectable:
``reuse_step_arrays = False`` builds every array again each step (docs/vehicle_on_track.md,
"Performance"). Same arithmetic on the same numbers, so the runs must agree exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from tankcar_vehicle import track_kernel
from tankcar_vehicle.drive import drive
from tankcar_vehicle.on_track import TankCarOnTrack

pytestmark = pytest.mark.skipif(not track_kernel.AVAILABLE, reason="numba not installed")
TrackCore = pytest.importorskip("tankcar_track.core").TrackCore

#: As test_vehicle_track_fused.py: rest on the tangent, a 3 mm lateral kick, then the
#: 300-1/11 crossover 1 m ahead of the front wheelset at 17 m/s.
CROSSOVER = {
    "gauge": 1.435,
    "car": {"bogie_centre_distance": 9.13, "wheel_base": 1.85},
    "route": [
        {"type": "tangent", "length": 12.0},
        {"type": "crossover", "switch": "300-1/11", "track_spacing": 5.0, "direction": "left"},
        {"type": "tangent", "length": 100.0},
    ],
    "irregularities": [
        {"type": "single", "direction": "lateral", "rails": "both", "shape": "half_sine",
         "amplitude_mm": 3.0, "wavelength": 1.0, "position": 11.2}
    ],
    "speed": {"type": "constant", "speed": 17.0},
}  # fmt: skip
WHEEL_FIELDS = ("vertical_force", "lateral_force", "longitudinal_creep_force")


def _run(
    integrator: str,
    reuse: bool,
    duration_s: float = 0.1,
    compiled_start=True,
    checks_in_python=True,
):
    car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded", "integrator": integrator})
    assert car.use_fused
    car.system.reuse_step_arrays = reuse
    car.frame.compiled_start_step = compiled_start
    car.frame.checks_in_python = checks_in_python
    rows = []

    def observe(k, c):
        wheel = c.wheel_rail()
        tank = c.tank_motion()
        state = c.vehicle_state()
        rows.append(
            np.concatenate(
                [wheel[f] for f in WHEEL_FIELDS]
                + [np.array(list(tank.values())), state["position"], state["velocity"]]
            )
        )

    drive(car, TrackCore.from_dict(CROSSOVER), duration_s, observe=observe)
    integ = car.vehicle.integrator
    contacts = car.system.contacts
    return (
        np.array(rows),
        integ.q.copy(),
        integ.u.copy(),
        contacts.stretch.copy(),
        contacts.slipping.copy(),
    )


@pytest.mark.parametrize("integrator", ["symplectic_euler", "multirate"])
def test_reused_step_arrays_give_bit_identical_runs(integrator):
    """0.1 s (50 macro steps) through the kick: every wheel force, tank motion and body
    state of every step, the end state and the friction state equal the fresh-arrays run
    exactly (np.array_equal, no tolerance)."""
    reused, fresh = _run(integrator, True), _run(integrator, False)
    assert reused[0].shape[0] == 50 and np.all(np.isfinite(reused[0]))
    assert np.abs(reused[0][:, :8]).max() > 1e4  # wheel loads are there (not all zero)
    for a, b in zip(reused, fresh, strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("integrator", ["symplectic_euler", "multirate"])
def test_compiled_frame_step_gives_bit_identical_runs(integrator):
    """TrackFrame.start_step's route evaluation, step preparation and frame scalars in one
    compiled call (track_kernel.frame_step) against the Python sequence it replaces
    (_relative_route, _prepare_step, compiled_arrays; ``compiled_start_step = False``): the
    same 0.1 s through the kick, every output and the end state equal exactly."""
    compiled, python = _run(integrator, True), _run(integrator, True, compiled_start=False)
    assert np.abs(compiled[0][:, :8]).max() > 1e4
    for a, b in zip(compiled, python, strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("compiled_start", [True, False])
def test_track_input_checks_on_floats_give_bit_identical_runs(compiled_start):
    """start_step's point-spacing and cant checks and the front cant angle on Python floats
    (``checks_in_python``, default) against their numpy form: the same 0.1 s through the
    kick, every output and the end state equal exactly."""
    floats = _run("symplectic_euler", True, compiled_start=compiled_start)
    numpy_form = _run(
        "symplectic_euler", True, compiled_start=compiled_start, checks_in_python=False
    )
    assert np.abs(floats[0][:, :8]).max() > 1e4
    for a, b in zip(floats, numpy_form, strict=True):
        assert np.array_equal(a, b)


@pytest.mark.parametrize("checks_in_python", [True, False])
@pytest.mark.parametrize(
    "field, change, message",
    [
        ("s", lambda s: s + np.array([0.0, 0.0, 0.01, 0.0, 0.0]), "point spacing"),
        ("cant", lambda c: np.full(5, 1.6), "exceeds the rail-centre distance"),
        ("cant_rate", lambda c: np.array([0.0, np.nan, 0.0, 0.0, 0.0]), "cant_rate"),
    ],
)
def test_bad_track_input_is_named_by_both_check_forms(checks_in_python, field, change, message):
    """A TrackInput whose points do not match the wheelsets, whose cant exceeds the
    rail-centre distance or that holds NaN is refused with the same error by both forms,
    on the first step and on a later one."""
    from tankcar_vehicle.track_frame import TrackInputError

    for later in (False, True):
        car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded"})
        car.frame.checks_in_python = checks_in_python
        car.initialize()
        track = TrackCore.from_dict(CROSSOVER)
        track.initialize(0)
        record = track.do_step(0, 0, 2_000_000, None)
        if later:
            car.do_step(2e-3, record)
            record = track.do_step(1, 2_000_000, 2_000_000, None)
        setattr(record, field, change(np.array(getattr(record, field), float)))
        with pytest.raises(TrackInputError, match=message):
            car.frame.start_step(car.vehicle.integrator.t, record)


def test_compiled_frame_step_equals_the_python_sequence_in_a_canted_curve():
    """Frame by frame in a canted, decelerated transition and with F on the route itself
    (frame_window 0): the packed base, rate, accel arrays, the frame scalars, the path and
    the bodies' route quantities of frame_step equal those of the Python sequence exactly."""
    from tankcar_vehicle.track_frame import TrackFrame

    body_x = np.array([4.565, 0.0, -4.565, 5.49, 3.64, -3.64, -5.49])
    point_x = np.array([5.49, 3.64, -3.64, -5.49, 0.0])
    for window in (None, 0.0):
        frames = [TrackFrame(body_x, point_x, frame_window=window) for _ in range(2)]
        frames[1].compiled_start_step = False
        for k in range(40):
            s_c = 20.0 + 0.5 * k
            s = s_c + point_x
            ramp = np.clip((s - 25.0) / 10.0, 0.0, 1.0)  # a 10 m transition into 1/600 m
            record = dict(
                distance=s_c, speed=17.0 - 0.02 * k, acceleration=-0.4,
                s=s, curvature=ramp / 600.0, curvature_rate=np.full(5, 17.0 / 6000.0),
                cant=0.07 * ramp, cant_rate=np.full(5, 0.119), **{
                    f"{d}_irregularity{rate}_{side}": 1e-3 * np.sin(s + j)
                    for j, (d, side, rate) in enumerate(
                        (d, side, rate) for d in ("lateral", "vertical")
                        for side in ("left", "right") for rate in ("", "_rate")
                    )
                },
            )  # fmt: skip
            for frame in frames:
                frame.start_step(0.002 * k, record)
            compiled, python = (frame.compiled_arrays() for frame in frames)
            for a, b in zip(compiled, python, strict=True):
                assert np.array_equal(a, b)
            assert frames[0].path == frames[1].path
            assert frames[0]._car == frames[1]._car
            for name in ("_body_heading", "_point_offset", "_body_kappa_slope"):
                assert np.array_equal(getattr(frames[0], name), getattr(frames[1], name))
        assert abs(frames[0].path["cant_angle"]) > 1e-3  # the transition is in it


def test_whole_model_arrays_equal_the_indexed_form_with_the_same_numba_types():
    """kernel_model_arrays() hands out the arrays themselves: the same values and numba
    types (no recompilation) as indexing every element."""
    from numba import typeof

    system = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded"}).system
    direct = system.kernel_model_arrays()
    every_contact = np.arange(system.contacts.count)
    every_spring = np.arange(system.springs.count)
    indexed = system.kernel_model_arrays(every_contact, every_spring, system.gravity)
    assert len(direct) == len(indexed) == 26
    for a, b in zip(direct, indexed, strict=True):
        assert np.array_equal(a, b)
        assert typeof(a) == typeof(b)


def test_reused_split_follows_a_change_and_hands_out_copies():
    """The cached split is made again when the fast body kinds change, and the public
    accessors return copies (changing them leaves the cache alone)."""
    system = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded"}).system
    mask = system.fast_bodies()
    expected = mask.copy()
    names = system.bodies.names
    assert mask.sum() == sum("wedge" in n or "bolster" in n for n in names)
    mask[:] = False
    system.multirate_partition()[0][:] = -1
    assert np.array_equal(system.fast_bodies(), expected)
    fast_c = system.multirate_partition()[0]
    assert fast_c.min() >= 0
    system.fast_body_kinds = ("wedge",)
    only_wedges = system.fast_bodies()
    assert only_wedges.sum() == sum("wedge" in n for n in names) < expected.sum()
    assert system.multirate_partition()[0].size < fast_c.size


def test_same_array_is_a_bit_for_bit_comparison():
    """system.same_array, the test of a remembered evaluation: True only for the same
    shape, dtype and bits."""
    from tankcar_vehicle.system import same_array

    a = np.linspace(-1.0, 1.0, 114)
    assert same_array(a, a.copy())
    b = a.copy()
    b[57] = np.nextafter(b[57], 2.0)  # one ulp
    assert not same_array(a, b)
    assert not same_array(a, a[:-1])
    assert not same_array(a.reshape(2, 57), a.reshape(57, 2))
    assert not same_array(np.zeros(3), np.zeros(3, dtype=np.float32))
    flags = np.array([True, False, True])
    assert same_array(flags, flags.copy()) and not same_array(flags, ~flags)


def _switched_run(reuse: bool, switch: bool, duration_s: float = 0.06):
    """The multi-rate car 0.06 s through the kick; with ``switch`` the wedges' friction goes
    off and the centre plates' damping off after 0.02 s (ContactSet.set_friction,
    set_damping), in the middle of the run, where cached copies would go stale."""
    car = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded", "integrator": "multirate"})
    car.system.reuse_step_arrays = reuse
    rows = []

    def observe(k, c):
        if switch and k == 10:
            c.system.contacts.set_friction(False, ["wedge"])
            c.system.contacts.set_damping(False, ["centre_plate"])
        rows.append(c.wheel_rail()["vertical_force"].copy())

    drive(car, TrackCore.from_dict(CROSSOVER), duration_s, observe=observe)
    integ = car.vehicle.integrator
    return np.array(rows), integ.q.copy(), integ.u.copy(), car.system.contacts.stretch.copy()


def test_multirate_arrays_are_made_again_only_when_the_elements_change():
    """With reuse_step_arrays the multi-rate element copies are one tuple handed out again
    while nothing changed, and a new one, equal to a fresh build, after every switch of
    friction or damping, a direct write announced by ``changed()``, a rebound array or
    another cycle count."""
    system = TankCarOnTrack.from_dict({"vehicle": "tankcar_loaded"}).system
    first = system.multirate_arrays(3)
    assert system.multirate_arrays(3) is first

    def fresh_equal(arrays, cycles):
        reference = system._multirate_arrays(cycles)
        assert arrays[0] == reference[0]
        for part, ref in zip(arrays[1:], reference[1:], strict=True):
            if isinstance(part, tuple):
                for x, y in zip(part, ref, strict=True):
                    assert np.array_equal(x, y)
            else:
                assert np.array_equal(part, ref)

    fresh_equal(first, 3)
    contacts, springs = system.contacts, system.springs
    changes = (
        lambda: contacts.set_friction(False, ["wedge"]),
        lambda: contacts.set_damping(False, ["centre_plate"]),
        lambda: (contacts.stiffness.__imul__(1.5), contacts.changed()),
        lambda: (springs.free_deflection.__iadd__(1e-4), springs.changed()),
        lambda: setattr(contacts, "mu_static", contacts.mu_static * 0.5),
    )
    previous = first
    for change in changes:
        change()
        arrays = system.multirate_arrays(3)
        assert arrays is not previous
        fresh_equal(arrays, 3)
        assert system.multirate_arrays(3) is arrays
        previous = arrays
    other = system.multirate_arrays(4)
    assert other is not previous and other[0] == 4
    system.reuse_step_arrays = False
    assert system.multirate_arrays(4) is not system.multirate_arrays(4)


def test_friction_switched_mid_run_reaches_the_reused_multirate_arrays():
    """Friction and damping switched off in the middle of a multi-rate run: the reused
    arrays give the fresh-arrays run bit for bit, and the switch changes the run (so a
    stale copy could not pass)."""
    reused, fresh = _switched_run(True, True), _switched_run(False, True)
    for a, b in zip(reused, fresh, strict=True):
        assert np.array_equal(a, b)
    unswitched = _switched_run(True, False)
    assert np.array_equal(reused[0][:10], unswitched[0][:10])
    assert not np.array_equal(reused[0][11:], unswitched[0][11:])
