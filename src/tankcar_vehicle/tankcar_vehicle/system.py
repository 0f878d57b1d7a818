"""The multibody system: bodies + force elements + prescribed bodies + external wrenches.

Equations of motion of every free body i (Newton-Euler, SPEC 2.1):

    m_i dv_i/dt = F_i                         (reference frame)
    I_i domega_i/dt = M_i - omega_i x I_i omega_i   (body frame)
    dq/dt: dr/dt = v, d(angles)/dt = T(angles) omega   (kinematics.py)

F_i, M_i come from one generalized-force accumulator that every source adds into:
gravity, spring groups, point-plane contacts, the external wrench array
``external_wrench`` (n_bodies x 6: world force, world moment about the centre of mass;
held constant over a ``do_step``, e.g. the cargo's slosh wrench), and the callables in
``external_force_sources`` (evaluated every sub-step from the kinematics, e.g. the
wheel-rail forces of the next issue). ``frame_transport`` is the place for the
inertial (transport) terms of a track-following frame; None means an inertial frame.

Prescribed bodies (rig drivers, fixed side frames, wheelsets held on a rigid track in
this issue) take their motion from ``prescribed_motion(t) -> (q_rows, u_rows)``.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from tankcar_cosim.units import GRAVITY

from .bodies import DOF_PER_BODY, BodySet, RigidPart
from .elements import kernel
from .elements.contact import ContactSet
from .elements.springs import SpringGroups
from .kinematics import angle_rates, cross3, rotation_matrices


def same_array(a: np.ndarray, b: np.ndarray) -> bool:
    """The two numpy arrays hold the same bits: same shape, dtype and bytes (the test of a
    remembered evaluation, whose result is exactly that of the same bits; stricter than
    ``np.array_equal`` only where it does not matter: -0.0 and 0.0 differ). A byte
    comparison costs a quarter of ``(a == b).all()`` on these small arrays, and it is made
    eight times a macro step."""
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _same_key(a: tuple, b: tuple) -> bool:
    """Two ``MultibodySystem._multirate_key`` tuples match: equal numbers, the same split
    tuple and the same array objects (identity: an array rebound to a new object is a
    change even with equal values; the cache keeps the old objects alive, so an identity
    cannot be reused while it is compared)."""
    return a[0] == b[0] and a[1] is b[1] and all(x is y for x, y in zip(a[2], b[2], strict=True))


class SystemStateError(ValueError):
    """A state vector has the wrong size or holds non-finite values."""


class Kinematics:
    """Positions, orientations and velocities of all bodies for one (q, u)."""

    __slots__ = (
        "position",
        "angles",
        "rotation",
        "velocity",
        "omega_body",
        "omega_world",
        "total_omega_body",
    )

    def __init__(
        self,
        system: MultibodySystem,
        q: np.ndarray,
        u: np.ndarray,
        rotation: np.ndarray | None = None,
    ):
        qb = q.reshape(-1, DOF_PER_BODY)
        ub = u.reshape(-1, DOF_PER_BODY)
        self.position = system.bodies.reference_position + qb[:, :3]
        angles = qb[:, 3:].copy()
        angles[system.bodies.spins, 1] = 0.0  # wheelset spin is not an orientation
        self.angles = angles
        self.rotation = rotation_matrices(angles) if rotation is None else rotation
        self.velocity = ub[:, :3]
        self.omega_body = ub[:, 3:]
        self.total_omega_body = ub[:, 3:]
        if system.bodies.spins.any():
            # a wheelset's frame (and its adapters) does not spin: frame angular velocity
            # (wx, wz tan(phi), wz); u[4] is the total spin about the axle (bodies.py)
            spin = system.bodies.spins
            self.omega_body = self.omega_body.copy()
            self.omega_body[spin, 1] = ub[spin, 5] * np.tan(angles[spin, 0])
        self.omega_world = np.einsum("nij,nj->ni", self.rotation, self.omega_body)


class HarmonicMotion:
    """Prescribed motion q = rest + amplitude sin(omega t) of the prescribed rows (rigs).

    Recognised by the compiled sub-step loop; also callable like any prescribed motion.
    """

    def __init__(
        self, system: MultibodySystem, rest_q: np.ndarray, amplitude_q: np.ndarray, omega: float
    ):
        self.rest = np.asarray(rest_q, float).copy()
        self.amplitude = np.asarray(amplitude_q, float).copy()
        self.omega = float(omega)
        self.rows = system.prescribed.copy()

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        rest = self.rest.reshape(-1, DOF_PER_BODY)[self.rows]
        amplitude = self.amplitude.reshape(-1, DOF_PER_BODY)[self.rows]
        return (
            rest + amplitude * np.sin(self.omega * t),
            amplitude * self.omega * np.cos(self.omega * t),
        )


class MultibodySystem:
    def __init__(
        self,
        bodies: BodySet,
        springs: SpringGroups,
        contacts: ContactSet,
        prescribed: list[str] | None = None,
        gravity: float = GRAVITY,
    ):
        self.bodies = bodies
        self.springs = springs
        self.contacts = contacts
        self.gravity = gravity
        n = bodies.count
        self.prescribed = np.zeros(n, dtype=bool)
        for name in prescribed or []:
            self.prescribed[bodies.index(name)] = True
        self.prescribed_motion: Callable[[float], tuple[np.ndarray, np.ndarray]] | None = None
        self.external_wrench = np.zeros((n, 6))
        self.external_force_sources: list[Callable[[float, Kinematics], np.ndarray]] = []
        self.frame_transport: Callable[[float, Kinematics], np.ndarray] | None = None
        #: evaluate with the compiled kernel (same equations; see elements/kernel.py)
        self.use_compiled = kernel.AVAILABLE
        #: compiled replacement of the whole sub-step loop, callbacks included, called by the
        #: integrator as ``compiled_loop(count, h, q, u, t0, t_end)`` when ``use_compiled``
        #: (e.g. on_track.TankCarOnTrack's fused loop, track_kernel.integrate_on_track)
        self.compiled_loop: Callable | None = None
        self._memo = None
        #: reuse the multi-rate split (it depends on the body names and the element
        #: topology only) and, for the single-rate step, the unused placeholder arrays of
        #: ``multirate_arrays`` between macro steps; False: build them afresh every step
        #: (the reference the reuse is tested against, test_vehicle_track_glue.py)
        self.reuse_step_arrays = True
        self._split_cache: tuple | None = None
        self._single_rate_arrays: tuple | None = None
        self._multirate_cache: tuple | None = None
        self._workspace: tuple | None = None
        self._build_incidence()

    # ---- setup -------------------------------------------------------------------------
    def _build_incidence(self) -> None:
        n = self.bodies.count
        c = self.contacts
        self._contact_point_incidence = np.zeros((n, c.count))
        self._contact_point_incidence[c.point_body, np.arange(c.count)] = 1.0
        self._contact_plane_incidence = np.zeros((n, c.count))
        self._contact_plane_incidence[c.plane_body, np.arange(c.count)] = 1.0
        s = self.springs
        self._spring_upper_incidence = np.zeros((n, s.count))
        self._spring_upper_incidence[s.upper, np.arange(s.count)] = 1.0
        self._spring_lower_incidence = np.zeros((n, s.count))
        self._spring_lower_incidence[s.lower, np.arange(s.count)] = 1.0
        self.free = ~self.prescribed
        self.free_dof = np.repeat(self.free, DOF_PER_BODY)

    def set_prescribed(self, names: list[str]) -> None:
        self.prescribed[:] = False
        for name in names:
            self.prescribed[self.bodies.index(name)] = True
        self._build_incidence()

    def replace_body_mass(self, name: str, part: RigidPart) -> None:
        """Body-mass update hook (e.g. car body + cargo's rigid part declared at start).

        Must be called before the static equilibrium; local arms of all attachments of
        the body are re-expressed about the new centre of mass.
        """
        index = self.bodies.index(name)
        shift = self.bodies.replace_mass_properties(name, part)
        self.contacts.shift_body_origin(index, shift)
        self.springs.base_local_lower[self.springs.lower == index] -= shift
        self.springs.base_local_upper[self.springs.upper == index] -= shift
        self.springs.changed()

    # ---- state helpers -----------------------------------------------------------------
    def zero_state(self) -> tuple[np.ndarray, np.ndarray]:
        return np.zeros(self.bodies.dof), np.zeros(self.bodies.dof)

    def check_state(self, q: np.ndarray, u: np.ndarray) -> None:
        for name, vec in (("q", q), ("u", u)):
            if vec.shape != (self.bodies.dof,):
                raise SystemStateError(
                    f"{name} must have shape ({self.bodies.dof},), got {vec.shape}"
                )
            if not np.all(np.isfinite(vec)):
                raise SystemStateError(f"{name} holds non-finite values")

    def apply_prescribed(self, t: float, q: np.ndarray, u: np.ndarray) -> None:
        """Overwrite the rows of prescribed bodies (in place) with their motion at t."""
        if not self.prescribed.any():
            return
        qb = q.reshape(-1, DOF_PER_BODY)
        ub = u.reshape(-1, DOF_PER_BODY)
        if self.prescribed_motion is None:
            qb[self.prescribed] = self._prescribed_rest
            ub[self.prescribed] = 0.0
        else:
            q_rows, u_rows = self.prescribed_motion(t)
            qb[self.prescribed] = q_rows
            ub[self.prescribed] = u_rows

    def hold_prescribed_at(self, q: np.ndarray) -> None:
        """Prescribed bodies without a motion function stay where q puts them."""
        self._prescribed_rest = q.reshape(-1, DOF_PER_BODY)[self.prescribed].copy()

    _prescribed_rest = 0.0

    # ---- forces ------------------------------------------------------------------------
    def evaluate(
        self,
        t: float,
        q: np.ndarray,
        u: np.ndarray,
        dt: float,
        stretch: np.ndarray | None = None,
        slipping: np.ndarray | None = None,
    ):
        """Generalized forces on every body for state (q, u) and friction state.

        Returns (wrench, contact_result, spring_result, kin): wrench (n_bodies, 6) holds
        the world force and the *body-frame* moment about the centre of mass.
        """
        c = self.contacts
        if stretch is None:
            stretch, slipping = c.stretch, c.slipping
        if self._memo is not None and self.use_compiled:
            hit = self._remembered(t, q, u, dt, stretch, slipping)
            if hit is not None:
                return hit
        if self.use_compiled:
            return self._evaluate_compiled(t, q, u, dt, stretch, slipping)
        kin = Kinematics(self, q, u)
        force = np.zeros((self.bodies.count, 3))
        force[:, 2] = -self.bodies.mass * self.gravity
        moment = np.zeros((self.bodies.count, 3))
        centre = kin.position

        # spring groups: force at the upper body's base point on both bodies
        p_up, f_spring, m_spring, wrench_local, spring_energy = self.springs.evaluate(
            kin.position, kin.rotation, kin.velocity, kin.omega_world
        )
        force += self._spring_upper_incidence @ f_spring - self._spring_lower_incidence @ f_spring
        m_up = cross3(p_up - centre[self.springs.upper], f_spring) + m_spring
        m_low = cross3(p_up - centre[self.springs.lower], f_spring) + m_spring
        moment += self._spring_upper_incidence @ m_up - self._spring_lower_incidence @ m_low

        # point-plane contacts: force at the contact point on both bodies
        result = c.evaluate(
            kin.position, kin.rotation, kin.velocity, kin.omega_world, dt, stretch, slipping
        )
        f_contact = result["force"]
        point = result["point"]
        force += (
            self._contact_point_incidence @ f_contact - self._contact_plane_incidence @ f_contact
        )
        m_i = cross3(point - centre[c.point_body], f_contact)
        m_j = cross3(point - centre[c.plane_body], f_contact)
        moment += self._contact_point_incidence @ m_i - self._contact_plane_incidence @ m_j

        wrench = np.empty((self.bodies.count, 6))
        wrench[:, :3] = force
        wrench[:, 3:] = moment
        self._add_external(t, kin, wrench)
        spring_result = dict(energy=spring_energy, wrench_local=wrench_local, point=p_up)
        return wrench, result, spring_result, kin

    def remember_evaluation(self, t: float, q, u, dt: float, result: tuple, rotation) -> None:
        """Hold ``result`` = (wrench, contact_result, spring_result) of ``evaluate(t, q, u,
        dt)`` with the current friction state and external wrench (``rotation``: the bodies'
        rotation matrices, for the Kinematics made when asked), so that evaluate returns it
        for exactly those inputs instead of computing it again (the fused loop's final
        evaluation, reused by the outputs). The caller must call ``forget_evaluation`` when
        anything else that the forces depend on changes (a callback's state, e.g. a new
        TrackInput)."""
        c = self.contacts
        self._memo = (
            float(t),
            float(dt),
            q.copy(),
            u.copy(),
            c.stretch.copy(),
            c.slipping.copy(),
            self.external_wrench.copy(),
            result,
            rotation,
        )

    def forget_evaluation(self) -> None:
        self._memo = None

    def evaluated_wrench(self, t: float, q, u, dt: float) -> np.ndarray:
        """``evaluate(t, q, u, dt)[0]`` (the wrench) without making the Kinematics of a
        remembered evaluation."""
        if self._memo is not None and self.use_compiled:
            hit = self._remembered(
                t, q, u, dt, self.contacts.stretch, self.contacts.slipping, False
            )
            if hit is not None:
                return hit[0]
        return self.evaluate(t, q, u, dt)[0]

    def _remembered(self, t, q, u, dt, stretch, slipping, with_kinematics=True):
        m_t, m_dt, m_q, m_u, m_stretch, m_slipping, m_external, result, rotation = self._memo
        if (
            t == m_t
            and dt == m_dt
            and same_array(q, m_q)
            and same_array(u, m_u)
            and same_array(stretch, m_stretch)
            and same_array(slipping, m_slipping)
            and same_array(self.external_wrench, m_external)
        ):
            if with_kinematics and len(result) == 3:
                result = result + (Kinematics(self, m_q, m_u, rotation),)
                self._memo = self._memo[:7] + (result, rotation)
            return result
        return None

    def _add_external(
        self, t: float, kin: Kinematics, wrench: np.ndarray, moment_in_body_frame: bool = False
    ) -> None:
        """The generalized-force accumulator: external wrench, sources, frame terms."""
        extra = (
            np.zeros_like(self.external_wrench)
            if moment_in_body_frame
            else (self.external_wrench.copy())
        )  # the compiled kernel adds external_wrench itself
        for source in self.external_force_sources:
            extra += source(t, kin)
        if self.frame_transport is not None:
            extra += self.frame_transport(t, kin)
        wrench[:, :3] += extra[:, :3]
        if moment_in_body_frame:
            if np.any(extra[:, 3:]):
                wrench[:, 3:] += np.einsum("nji,nj->ni", kin.rotation, extra[:, 3:])
        else:
            wrench[:, 3:] += extra[:, 3:]
            wrench[:, 3:] = np.einsum("nji,nj->ni", kin.rotation, wrench[:, 3:])

    def kernel_model_arrays(self, contacts=None, springs=None, gravity=None) -> tuple:
        """The model's constant arrays in the order the compiled kernels take them
        (``kernel.evaluate_compiled`` after q, u; as the one ``model`` tuple of
        ``kernel.integrate_compiled`` and ``track_kernel.integrate_on_track``): bodies,
        gravity, springs, contacts. One place, so the kernel calls and the benchmark cannot
        drift apart. ``contacts``/``springs`` (index arrays): only
        those elements (copies); ``gravity``: another value (the multi-rate split)."""
        c, s, b = self.contacts, self.springs, self.bodies
        if contacts is None and springs is None and gravity is None:
            return self._all_model_arrays()
        ci = slice(None) if contacts is None else contacts
        si = slice(None) if springs is None else springs
        return (
            b.reference_position,
            b.mass,
            b.spins,
            self.gravity if gravity is None else float(gravity),
            s.lower[si],
            s.upper[si],
            s.base_local_lower[si],
            s.base_local_upper[si],
            s.stiffness[si],
            s.free_deflection[si],
            c.point_body[ci],
            c.plane_body[ci],
            c.point_local[ci],
            c.plane_local[ci],
            c.normal_local[ci],
            c.tangent_local[ci],
            c.stiffness[ci],
            c.damping[ci],
            c.mu_static[ci],
            c.mu_kinetic[ci],
            c.stribeck_exponent[ci],
            c.stribeck_velocity[ci],
            c.stick_stiffness[ci],
            c.stick_damping[ci],
            c.friction_enabled[ci],
            c.damping_enabled[ci],
        )

    def _all_model_arrays(self) -> tuple:
        """``kernel_model_arrays()`` of the whole model: the arrays themselves (no views),
        same order and types."""
        c, s, b = self.contacts, self.springs, self.bodies
        return (
            b.reference_position,
            b.mass,
            b.spins,
            self.gravity,
            s.lower,
            s.upper,
            s.base_local_lower,
            s.base_local_upper,
            s.stiffness,
            s.free_deflection,
            c.point_body,
            c.plane_body,
            c.point_local,
            c.plane_local,
            c.normal_local,
            c.tangent_local,
            c.stiffness,
            c.damping,
            c.mu_static,
            c.mu_kinetic,
            c.stribeck_exponent,
            c.stribeck_velocity,
            c.stick_stiffness,
            c.stick_damping,
            c.friction_enabled,
            c.damping_enabled,
        )

    # ---- multi-rate split (integrator.py, kernel.multirate_window) ------------------------
    #: Kinds of body (last part of the name) sub-cycled by the multi-rate step: the wedges
    #: (stiffest contacts on the smallest masses) and the bolsters, whose pitch on the centre
    #: plate's damping is the next limit (docs/vehicle.md, "Multi-rate step").
    fast_body_kinds: tuple[str, ...] = ("wedge", "bolster")

    def fast_bodies(self) -> np.ndarray:
        """Mask of the bodies sub-cycled by the multi-rate step: those whose name's last
        part (after the bogie prefix) starts with one of ``fast_body_kinds``."""
        return self._split()[0].copy()

    def _split(self) -> tuple:
        """(fast body mask, fast contacts, slow contacts, fast springs, slow springs), made
        again only when ``fast_body_kinds`` or the element topology changed."""
        kinds = tuple(self.fast_body_kinds)
        c, s = self.contacts, self.springs
        key = (kinds, tuple(self.bodies.names), c.point_body.tobytes(), c.plane_body.tobytes())
        key += (s.lower.tobytes(), s.upper.tobytes())
        cached = self._split_cache
        if self.reuse_step_arrays and cached is not None and cached[0] == key:
            return cached[1]
        fast = np.array(
            [name.rsplit(".", 1)[-1].startswith(kinds) for name in self.bodies.names], bool
        )
        fast_contact = fast[c.point_body] | fast[c.plane_body]
        fast_spring = fast[s.lower] | fast[s.upper]
        split = (
            fast,
            np.flatnonzero(fast_contact),
            np.flatnonzero(~fast_contact),
            np.flatnonzero(fast_spring),
            np.flatnonzero(~fast_spring),
        )
        self._split_cache = (key, split)
        return split

    def multirate_partition(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(fast contacts, slow contacts, fast spring groups, slow spring groups): the fast
        elements are those attached to a fast body (every contact and spring of a wedge or
        a bolster)."""
        return tuple(a.copy() for a in self._split()[1:])

    def multirate_arrays(self, cycles: int) -> tuple:
        """The ``multirate`` argument of the compiled loops: (cycles, fast body mask, slow
        model arrays, fast model arrays (gravity 0: it stays with the slow forces), fast
        contact indices, slow contact indices). ``cycles`` 0: the semi-implicit Euler
        sub-step (the arrays are then not used: with ``reuse_step_arrays`` the same
        placeholder tuple is handed out every step). With ``cycles`` > 0 the slow and fast
        model arrays are copies of the model's arrays; with ``reuse_step_arrays`` they are
        made again only when they can differ (``_multirate_key``: the cycle count, the
        split, the version counters of the contacts and springs, which every switch of
        friction or damping bumps, and the identity of the model's arrays), otherwise the
        tuple of the previous step is handed out again."""
        cycles = int(cycles)
        if not self.reuse_step_arrays:
            return self._multirate_arrays(cycles)
        if cycles == 0:
            if self._single_rate_arrays is None:
                self._single_rate_arrays = self._multirate_arrays(0)
            return self._single_rate_arrays
        key = self._multirate_key(cycles)
        cached = self._multirate_cache
        if cached is not None and _same_key(cached[0], key):
            return cached[1]
        arrays = self._multirate_arrays(cycles)
        self._multirate_cache = (key, arrays)
        return arrays

    def _multirate_key(self, cycles: int) -> tuple:
        """What the copies of ``multirate_arrays`` depend on: compared by value for the
        numbers, by identity for the split and the model's arrays (``_same_key``)."""
        numbers = (cycles, self.contacts.version, self.springs.version, self.gravity)
        return numbers, self._split(), self._all_model_arrays()

    def _multirate_arrays(self, cycles: int) -> tuple:
        fast, fast_c, slow_c, fast_s, slow_s = self._split()
        return (
            int(cycles),
            fast,
            self.kernel_model_arrays(slow_c, slow_s),
            self.kernel_model_arrays(fast_c, fast_s, gravity=0.0),
            fast_c,
            slow_c,
        )

    def _evaluate_compiled(self, t, q, u, dt, stretch, slipping):
        c, s, b = self.contacts, self.springs, self.bodies
        n = c.count
        wrench = np.empty((b.count, 6))
        rotation = np.empty((b.count, 3, 3))
        new_stretch = np.empty((n, 2))
        new_slipping = np.empty(n, dtype=np.bool_)
        normal_force = np.empty(n)
        friction = np.empty((n, 2))
        point = np.empty((n, 3))
        spring_wrench = np.empty((s.count, 6))
        energy = kernel.evaluate_compiled(
            q,
            u,
            *self.kernel_model_arrays(),
            stretch,
            slipping,
            float(dt),
            wrench,
            new_stretch,
            new_slipping,
            normal_force,
            friction,
            point,
            spring_wrench,
            rotation,
            self.external_wrench,
        )
        kin = Kinematics(self, q, u, rotation)
        self._add_external(t, kin, wrench, moment_in_body_frame=True)
        result = dict(
            point=point,
            normal_force=normal_force,
            friction=friction,
            new_stretch=new_stretch,
            new_slipping=new_slipping,
            energy=energy,
        )
        # spring energy is inside ``energy`` here; reported as contact+spring total
        spring_result = dict(energy=0.0, wrench_local=spring_wrench, point=None)
        return wrench, result, spring_result, kin

    def compiled_substeps_allowed(self) -> bool:
        """The whole sub-step loop may run compiled: no Python callbacks in it."""
        return (
            self.use_compiled
            and not self.external_force_sources
            and self.frame_transport is None
            and (
                self.prescribed_motion is None or isinstance(self.prescribed_motion, HarmonicMotion)
            )
        )

    def run_compiled_substeps(
        self,
        count: int,
        h: float,
        q: np.ndarray,
        u: np.ndarray,
        t0: float = 0.0,
        fast_cycles: int = 0,
    ) -> None:
        """``count`` sub-steps h in the compiled loop; ``fast_cycles`` > 0: each one a
        multi-rate step with the wedges in that many sub-cycles (kernel.multirate_window)."""
        c = self.contacts
        motion = self.prescribed_motion
        harmonic = isinstance(motion, HarmonicMotion)
        multirate = self.multirate_arrays(fast_cycles)
        kernel.integrate_compiled(
            count,
            h,
            q,
            u,
            float(t0),
            self.body_arrays(),
            self.kernel_model_arrays(),
            c.stretch,
            c.slipping,
            self.external_wrench,
            (
                harmonic,
                motion.rest if harmonic else q,
                motion.amplitude if harmonic else q,
                motion.omega if harmonic else 0.0,
            ),
            multirate,
        )

    def body_arrays(self) -> tuple:
        """The bodies' arrays the compiled integration takes (kernel.advance_elements,
        multirate_window): free rows, inertia, its inverse, mass, spin flags."""
        b = self.bodies
        return (self.free_dof, b.inertia, b.inertia_inverse, b.mass, b.spins)

    def step_workspace(self, multirate: tuple) -> tuple:
        """kernel.step_workspace for this model and ``multirate``'s split, for the Python
        sub-step loop's multi-rate windows (``advance_multirate``): made once and reused
        while the body and element counts and the split's sizes stay the same (the arrays
        are scratch: every window writes them before it reads them)."""
        key = (
            self.bodies.count,
            self.contacts.count,
            self.springs.count,
            multirate[4].shape[0],
            multirate[2][4].shape[0],
        )
        cached = self._workspace
        if cached is None or cached[0] != key:
            nb, nc, ns = key[:3]
            cached = self._workspace = (key, kernel.step_workspace(nb, nc, ns, multirate))
        return cached[1]

    def slow_wrench(self, wrench: np.ndarray, q, u, dt: float, stretch, slipping) -> np.ndarray:
        """``wrench`` (of ``evaluate(t, q, u, dt, stretch, slipping)``) less the forces of
        the fast elements (multirate_partition): the multi-rate step's slow wrench, for the
        Python sub-step loop (the compiled loops evaluate the slow elements alone)."""
        fast_c, _, fast_s, _ = self.multirate_partition()
        nf, nb = fast_c.size, self.bodies.count
        fast = np.empty((nb, 6))
        kernel.evaluate_compiled(
            q,
            u,
            *self.kernel_model_arrays(fast_c, fast_s, gravity=0.0),
            np.ascontiguousarray(stretch[fast_c]),
            np.ascontiguousarray(slipping[fast_c]),
            float(dt),
            fast,
            np.empty((nf, 2)),
            np.empty(nf, dtype=np.bool_),
            np.empty(nf),
            np.empty((nf, 2)),
            np.empty((nf, 3)),
            np.empty((fast_s.size, 6)),
            np.empty((nb, 3, 3)),
            np.zeros((nb, 6)),
        )
        return wrench - fast

    def advance_multirate(
        self, h: float, cycles: int, q, u, wrench, rotation, stretch, slipping
    ) -> None:
        """One multi-rate step h (kernel.multirate_window) of q, u and the fast contacts'
        friction state, in place; ``wrench``: the slow wrench (``slow_wrench``)."""
        arrays = self.multirate_arrays(cycles)
        kernel.multirate_window(
            float(h),
            int(cycles),
            q,
            u,
            np.ascontiguousarray(wrench),
            np.ascontiguousarray(rotation),
            self.body_arrays(),
            arrays[1],
            arrays[3],
            stretch,
            slipping,
            arrays[4],
            self.step_workspace(arrays)[2],
        )

    def advance_compiled(self, h: float, q: np.ndarray, u: np.ndarray, wrench: np.ndarray):
        """Compiled semi-implicit Euler update of q, u in place (same as accelerations +
        position_rates; see integrator.py)."""
        b = self.bodies
        kernel.advance_compiled(
            h, q, u, wrench, self.free_dof, b.inertia, b.inertia_inverse, b.mass, b.spins
        )

    def accelerations(self, wrench: np.ndarray, kin: Kinematics) -> np.ndarray:
        """du/dt for every body (prescribed rows are meaningless and ignored)."""
        acc = np.empty((self.bodies.count, 6))
        acc[:, :3] = wrench[:, :3] / self.bodies.mass[:, None]
        inertia = self.bodies.inertia
        omega_total = kin.total_omega_body
        # Euler's equations in the body (for wheelsets: non-spinning) frame:
        # I dw/dt + w_frame x (I w) = M
        gyro = cross3(kin.omega_body, np.einsum("nij,nj->ni", inertia, omega_total))
        acc[:, 3:] = np.einsum("nij,nj->ni", self.bodies.inertia_inverse, wrench[:, 3:] - gyro)
        return acc.reshape(-1)

    def position_rates(self, kin: Kinematics, u: np.ndarray) -> np.ndarray:
        ub = u.reshape(-1, DOF_PER_BODY)
        rates = np.empty_like(ub)
        rates[:, :3] = ub[:, :3]
        spin = self.bodies.spins
        omega = ub[:, 3:].copy()
        # wheelsets: frame angles from the frame rates (chi = 0, frame wy = wz tan(phi));
        # the spin angle integrates the spin relative to the frame, wy - wz tan(phi)
        omega[spin, 1] = ub[spin, 5] * np.tan(kin.angles[spin, 0])
        rates[:, 3:] = angle_rates(kin.angles, omega)
        rates[spin, 4] = ub[spin, 4] - omega[spin, 1]
        return rates.reshape(-1)

    # ---- energy ------------------------------------------------------------------------
    def energy(self, q: np.ndarray, u: np.ndarray) -> dict[str, float]:
        """Kinetic, gravitational, spring and contact (normal + stick) energy in J."""
        compiled, self.use_compiled = self.use_compiled, False  # numpy path splits energies
        try:
            _, contact, spring, kin = self.evaluate(0.0, q, u, 0.0)
        finally:
            self.use_compiled = compiled
        ub = u.reshape(-1, DOF_PER_BODY)
        kinetic = 0.5 * np.sum(self.bodies.mass * np.sum(ub[:, :3] ** 2, axis=1))
        kinetic += 0.5 * np.einsum("ni,nij,nj->", ub[:, 3:], self.bodies.inertia, ub[:, 3:])
        gravitational = float(np.sum(self.bodies.mass * self.gravity * kin.position[:, 2]))
        return dict(
            kinetic=float(kinetic),
            gravitational=gravitational,
            spring=float(spring["energy"]),
            contact=float(contact["energy"]),
            total=float(kinetic + gravitational + spring["energy"] + contact["energy"]),
        )
