"""Compiled (numba) evaluation of all force elements: the hot loop of the integrator.

Same equations as the numpy path (kinematics.py, springs.py, contact.py, friction.py,
system.MultibodySystem.evaluate), written as plain loops over bodies, spring groups and
contacts so that numba compiles them; test_vehicle_kernel.py checks both paths agree to
round-off. Profiling showed the numpy path spends ~90 % of a sub-step in the overhead of
~100 small array operations (docs/vehicle.md, "Performance"); this removes it.

One sub-step body serves every compiled loop: ``evaluate_elements`` (the element forces,
single-rate or the multi-rate step's slow elements) then ``advance_elements`` (the
semi-implicit Euler update or the multi-rate window, and the friction state). The rig loop
``integrate_compiled`` calls the two in a row; the car on the track
(track_kernel.integrate_on_track) adds its wheel-rail, guide and frame transport terms
between them. The loops take the model as a few tuples built once (``body``: the bodies'
arrays, ``model``: kernel_model_arrays, ``multirate``: the split) and make their scratch
arrays once per call (``step_workspace``), so no sub-step and no multi-rate window
allocates.
If numba is not importable, ``AVAILABLE`` is False and the numpy path is used.
"""

from __future__ import annotations

import math

import numpy as np

from ..compiled_cache import invalidate_stale_cache

invalidate_stale_cache()  # before any cached kernel is loaded (see compiled_cache)

try:
    from numba import njit

    AVAILABLE = True
except ImportError:  # pragma: no cover - numba is optional
    AVAILABLE = False

    def njit(*args, **kwargs):
        def wrap(function):
            return function

        return wrap if not args or not callable(args[0]) else args[0]


@njit(cache=True)
def _rotation(phi, chi, psi, out):
    cf, sf = math.cos(phi), math.sin(phi)
    cc, sc = math.cos(chi), math.sin(chi)
    cp, sp = math.cos(psi), math.sin(psi)
    out[0, 0] = cp * cc
    out[0, 1] = cp * sc * sf - sp * cf
    out[0, 2] = cp * sc * cf + sp * sf
    out[1, 0] = sp * cc
    out[1, 1] = sp * sc * sf + cp * cf
    out[1, 2] = sp * sc * cf - cp * sf
    out[2, 0] = -sc
    out[2, 1] = cc * sf
    out[2, 2] = cc * cf


@njit(cache=True)
def evaluate_compiled(
    q,
    u,
    reference_position,
    mass,
    spins,
    gravity,
    s_lower,
    s_upper,
    s_base_lower,
    s_base_upper,
    s_stiffness,
    s_free,
    c_point_body,
    c_plane_body,
    c_point_local,
    c_plane_local,
    c_normal_local,
    c_tangent_local,
    c_stiffness,
    c_damping,
    c_mu_static,
    c_mu_kinetic,
    c_exponent,
    c_stribeck_velocity,
    c_stick_stiffness,
    c_stick_damping,
    c_friction_enabled,
    c_damping_enabled,
    stretch,
    slipping,
    dt,
    wrench,
    new_stretch,
    new_slipping,
    normal_force,
    friction,
    point_out,
    spring_wrench,
    rotation,
    external,
):
    """Fill ``wrench`` (world force, body-frame moment), ``rotation`` and the contact
    outputs; returns the elastic energy of the springs and contacts."""
    nb = mass.shape[0]
    position = np.empty((nb, 3))
    velocity = np.empty((nb, 3))
    omega = np.empty((nb, 3))
    for i in range(nb):
        for k in range(3):
            position[i, k] = reference_position[i, k] + q[6 * i + k]
            velocity[i, k] = u[6 * i + k]
        chi = 0.0 if spins[i] else q[6 * i + 4]
        _rotation(q[6 * i + 3], chi, q[6 * i + 5], rotation[i])
        # wheelsets: the frame (and the adapters on it) does not spin (system.Kinematics)
        wy = u[6 * i + 5] * math.tan(q[6 * i + 3]) if spins[i] else u[6 * i + 4]
        for k in range(3):
            omega[i, k] = (
                rotation[i, k, 0] * u[6 * i + 3]
                + rotation[i, k, 1] * wy
                + rotation[i, k, 2] * u[6 * i + 5]
            )
        for k in range(6):
            wrench[i, k] = 0.0
        wrench[i, 2] = -mass[i] * gravity
    energy = 0.0
    p_low = np.empty(3)
    p_up = np.empty(3)
    delta = np.empty(3)
    d = np.empty(6)
    f_local = np.empty(6)
    f_world = np.empty(3)
    m_world = np.empty(3)
    rel = np.empty((3, 3))
    # ---- spring groups ----
    for g in range(s_lower.shape[0]):
        a, b = s_lower[g], s_upper[g]
        for k in range(3):
            p_low[k] = position[a, k]
            p_up[k] = position[b, k]
            for j in range(3):
                p_low[k] += rotation[a, k, j] * s_base_lower[g, j]
                p_up[k] += rotation[b, k, j] * s_base_upper[g, j]
        for k in range(3):
            delta[k] = p_up[k] - p_low[k]
        for k in range(3):
            d[k] = (
                rotation[a, 0, k] * delta[0]
                + rotation[a, 1, k] * delta[1]
                + rotation[a, 2, k] * delta[2]
            )
        for k in range(3):
            for j in range(3):
                rel[k, j] = (
                    rotation[a, 0, k] * rotation[b, 0, j]
                    + rotation[a, 1, k] * rotation[b, 1, j]
                    + rotation[a, 2, k] * rotation[b, 2, j]
                )
        d[3] = 0.5 * (rel[2, 1] - rel[1, 2])
        d[4] = 0.5 * (rel[0, 2] - rel[2, 0])
        d[5] = 0.5 * (rel[1, 0] - rel[0, 1])
        for k in range(6):
            d[k] -= s_free[g, k]
        for k in range(6):
            acc = 0.0
            for j in range(6):
                acc += s_stiffness[g, k, j] * d[j]
            f_local[k] = acc
            spring_wrench[g, k] = acc
            energy += 0.5 * d[k] * acc
        for k in range(3):
            f_world[k] = -(
                rotation[a, k, 0] * f_local[0]
                + rotation[a, k, 1] * f_local[1]
                + rotation[a, k, 2] * f_local[2]
            )
            m_world[k] = -(
                rotation[a, k, 0] * f_local[3]
                + rotation[a, k, 1] * f_local[4]
                + rotation[a, k, 2] * f_local[5]
            )
        _add_point_force(wrench, position, b, p_up, f_world, 1.0)
        _add_point_force(wrench, position, a, p_up, f_world, -1.0)
        for k in range(3):
            wrench[b, 3 + k] += m_world[k]
            wrench[a, 3 + k] -= m_world[k]
    # ---- point-plane contacts ----
    point = np.empty(3)
    arm_i = np.empty(3)
    arm_j = np.empty(3)
    vel_rel = np.empty(3)
    normal = np.empty(3)
    tangent = np.empty((2, 3))
    plane = np.empty(3)
    force = np.empty(3)
    for c in range(c_point_body.shape[0]):
        i, j = c_point_body[c], c_plane_body[c]
        for k in range(3):
            arm_i[k] = (
                rotation[i, k, 0] * c_point_local[c, 0]
                + rotation[i, k, 1] * c_point_local[c, 1]
                + rotation[i, k, 2] * c_point_local[c, 2]
            )
            point[k] = position[i, k] + arm_i[k]
            plane[k] = position[j, k]
            normal[k] = 0.0
            for m in range(3):
                plane[k] += rotation[j, k, m] * c_plane_local[c, m]
                normal[k] += rotation[j, k, m] * c_normal_local[c, m]
        for k in range(3):
            arm_j[k] = point[k] - position[j, k]
            point_out[c, k] = point[k]
        penetration = -(
            (point[0] - plane[0]) * normal[0]
            + (point[1] - plane[1]) * normal[1]
            + (point[2] - plane[2]) * normal[2]
        )
        energy += 0.5 * c_stick_stiffness[c] * (stretch[c, 0] ** 2 + stretch[c, 1] ** 2)
        if not penetration > 0.0:
            # open contact: no force, no stretch (what the full path below gives with
            # fn = 0, without its velocity and friction work; most contacts are open)
            normal_force[c] = 0.0
            new_stretch[c, 0] = 0.0
            new_stretch[c, 1] = 0.0
            new_slipping[c] = False
            friction[c, 0] = 0.0
            friction[c, 1] = 0.0
            continue
        for k in range(3):
            for t in range(2):
                tangent[t, k] = (
                    rotation[j, k, 0] * c_tangent_local[c, t, 0]
                    + rotation[j, k, 1] * c_tangent_local[c, t, 1]
                    + rotation[j, k, 2] * c_tangent_local[c, t, 2]
                )
        vel_rel[0] = (
            velocity[i, 0]
            + omega[i, 1] * arm_i[2]
            - omega[i, 2] * arm_i[1]
            - velocity[j, 0]
            - omega[j, 1] * arm_j[2]
            + omega[j, 2] * arm_j[1]
        )
        vel_rel[1] = (
            velocity[i, 1]
            + omega[i, 2] * arm_i[0]
            - omega[i, 0] * arm_i[2]
            - velocity[j, 1]
            - omega[j, 2] * arm_j[0]
            + omega[j, 0] * arm_j[2]
        )
        vel_rel[2] = (
            velocity[i, 2]
            + omega[i, 0] * arm_i[1]
            - omega[i, 1] * arm_i[0]
            - velocity[j, 2]
            - omega[j, 0] * arm_j[1]
            + omega[j, 1] * arm_j[0]
        )
        rate = -(vel_rel[0] * normal[0] + vel_rel[1] * normal[1] + vel_rel[2] * normal[2])
        damp = c_damping[c] if c_damping_enabled[c] else 0.0
        stick_damp = c_stick_damping[c] if c_damping_enabled[c] else 0.0
        fn = 0.0
        if penetration > 0.0:
            fn = c_stiffness[c] * penetration + damp * rate
            if fn < 0.0:
                fn = 0.0
            energy += 0.5 * c_stiffness[c] * penetration * penetration
        normal_force[c] = fn
        # friction: return mapping (friction.stick_slip_update)
        v0 = tangent[0, 0] * vel_rel[0] + tangent[0, 1] * vel_rel[1] + tangent[0, 2] * vel_rel[2]
        v1 = tangent[1, 0] * vel_rel[0] + tangent[1, 1] * vel_rel[1] + tangent[1, 2] * vel_rel[2]
        f0 = 0.0
        f1 = 0.0
        s0 = 0.0
        s1 = 0.0
        slips = False
        if c_friction_enabled[c] and fn > 0.0:
            s0 = stretch[c, 0] + v0 * dt
            s1 = stretch[c, 1] + v1 * dt
            f0 = c_stick_stiffness[c] * s0 + stick_damp * v0
            f1 = c_stick_stiffness[c] * s1 + stick_damp * v1
            magnitude = math.sqrt(f0 * f0 + f1 * f1)
            if slipping[c]:
                speed = math.sqrt(v0 * v0 + v1 * v1)
                mu = c_mu_kinetic[c]
                if c_stribeck_velocity[c] > 0.0:
                    mu += (c_mu_static[c] - c_mu_kinetic[c]) * math.exp(
                        -((speed / c_stribeck_velocity[c]) ** c_exponent[c])
                    )
            else:
                mu = c_mu_static[c]
            limit = mu * fn
            if magnitude > limit:
                slips = True
                scale = limit / magnitude
                f0 *= scale
                f1 *= scale
                s0 = f0 / c_stick_stiffness[c]
                s1 = f1 / c_stick_stiffness[c]
        new_stretch[c, 0] = s0
        new_stretch[c, 1] = s1
        new_slipping[c] = slips
        friction[c, 0] = f0
        friction[c, 1] = f1
        for k in range(3):
            force[k] = fn * normal[k] - f0 * tangent[0, k] - f1 * tangent[1, k]
        _add_point_force(wrench, position, i, point, force, 1.0)
        _add_point_force(wrench, position, j, point, force, -1.0)
    for i in range(nb):  # external wrench (world), then moments to the body frame
        for k in range(6):
            wrench[i, k] += external[i, k]
        m0, m1, m2 = wrench[i, 3], wrench[i, 4], wrench[i, 5]
        for k in range(3):
            wrench[i, 3 + k] = (
                rotation[i, 0, k] * m0 + rotation[i, 1, k] * m1 + (rotation[i, 2, k] * m2)
            )
    return energy


@njit(cache=True)
def _add_point_force(wrench, position, body, point, force, sign):
    r0 = point[0] - position[body, 0]
    r1 = point[1] - position[body, 1]
    r2 = point[2] - position[body, 2]
    wrench[body, 0] += sign * force[0]
    wrench[body, 1] += sign * force[1]
    wrench[body, 2] += sign * force[2]
    wrench[body, 3] += sign * (r1 * force[2] - r2 * force[1])
    wrench[body, 4] += sign * (r2 * force[0] - r0 * force[2])
    wrench[body, 5] += sign * (r0 * force[1] - r1 * force[0])


@njit(cache=True, inline="always")
def evaluate_elements(q, u, model, multirate, stretch, slipping, dt, external, split, ws):
    """The element part of a sub-step's forces (every loop's shared first half): into the
    workspace's ``wrench`` (world force, body-frame moment) and ``rotation``,
    evaluate_compiled of the whole ``model`` with the external wrench, or with ``split``
    (the multi-rate step) of the slow elements only, on their gathered friction state.
    ``ws``: ``step_workspace``. Returns the elastic energy (0 with ``split``)."""
    _, _, slow_model, _, _, slow_index = multirate
    full, slow = ws[0], ws[1]
    if split:
        s_stretch, s_slipping = slow[0], slow[1]
        for c in range(slow_index.shape[0]):
            s_stretch[c, 0] = stretch[slow_index[c], 0]
            s_stretch[c, 1] = stretch[slow_index[c], 1]
            s_slipping[c] = slipping[slow_index[c]]
        evaluate_compiled(
            q, u, *slow_model, s_stretch, s_slipping, dt, full[0], slow[2], slow[3], slow[4],
            slow[5], slow[6], slow[7], full[1], external,
        )  # fmt: skip
        return 0.0
    return evaluate_compiled(
        q, u, *model, stretch, slipping, dt, full[0], full[2], full[3], full[4], full[5],
        full[6], full[7], full[1], external,
    )  # fmt: skip


@njit(cache=True, inline="always")
def advance_elements(h, q, u, body, multirate, stretch, slipping, ws):
    """The shared second half of a sub-step, on the workspace's ``wrench`` (every force at
    t_n, moments in the body frame) and ``rotation`` of ``evaluate_elements``: with a
    sub-cycle count > 0 in ``multirate`` one ``multirate_window`` and the slow contacts'
    new friction state; else the semi-implicit Euler update (``advance_compiled``) and
    every contact's new friction state. ``body``: ``body_arrays``."""
    fast_count, fast_body, _, fast_model, fast_index, slow_index = multirate
    full, slow = ws[0], ws[1]
    if fast_count > 0:
        multirate_window(
            h, fast_count, q, u, full[0], full[1], body, fast_body, fast_model, stretch,
            slipping, fast_index, ws[2],
        )  # fmt: skip
        new_stretch, new_slipping = slow[2], slow[3]
        for c in range(slow_index.shape[0]):
            stretch[slow_index[c], 0] = new_stretch[c, 0]
            stretch[slow_index[c], 1] = new_stretch[c, 1]
            slipping[slow_index[c]] = new_slipping[c]
        return
    free_dof, inertia, inertia_inverse, mass, spins = body
    advance_compiled(h, q, u, full[0], free_dof, inertia, inertia_inverse, mass, spins)
    new_stretch, new_slipping = full[2], full[3]
    for c in range(stretch.shape[0]):
        stretch[c, 0] = new_stretch[c, 0]
        stretch[c, 1] = new_stretch[c, 1]
        slipping[c] = new_slipping[c]


@njit(cache=True)
def integrate_compiled(
    count, h, q, u, t0, body, model, stretch, slipping, external, harmonic, multirate
):
    """``count`` semi-implicit Euler sub-steps (integrator.py) entirely in compiled code:
    the rig loop, ``evaluate_elements`` then ``advance_elements`` per sub-step (the car on
    the track adds its terms between the two: track_kernel.integrate_on_track).

    Valid when the external wrench is constant over the call and prescribed bodies are
    at rest or move harmonically (``harmonic`` = (active, rest, amplitude, omega): q = rest
    + A sin(omega t) on the rows that are not free); q, u, stretch, slipping are updated in
    place. ``body``: system.MultibodySystem.body_arrays; ``model``: kernel_model_arrays;
    ``multirate`` (multirate_arrays): with its sub-cycle count > 0 each sub-step is a
    ``multirate_window`` (bolsters and wedges sub-cycled); 0: the semi-implicit Euler
    sub-step. The scratch arrays are made once for the call (``step_workspace``).
    """
    harmonic_active, harmonic_rest, harmonic_amplitude, harmonic_omega = harmonic
    free_dof = body[0]
    ws = step_workspace(model[1].shape[0], stretch.shape[0], model[4].shape[0], multirate)
    split = multirate[0] > 0
    for step in range(count + 1):
        if harmonic_active:
            t = t0 + step * h
            sine, cosine = math.sin(harmonic_omega * t), math.cos(harmonic_omega * t)
            for j in range(q.shape[0]):
                if not free_dof[j]:
                    q[j] = harmonic_rest[j] + harmonic_amplitude[j] * sine
                    u[j] = harmonic_amplitude[j] * harmonic_omega * cosine
        if step == count:
            break
        evaluate_elements(q, u, model, multirate, stretch, slipping, h, external, split, ws)
        advance_elements(h, q, u, body, multirate, stretch, slipping, ws)


@njit(cache=True)
def step_workspace(nb, n_contacts, n_springs, multirate):
    """The compiled loops' scratch arrays, made once at the start of a loop's call (their
    shapes depend on the body and element counts and the multi-rate split only), so that
    no sub-step and no multirate_window allocates: (full, slow, window). full: wrench
    (nb, 6), rotation, new stretch, new slipping, normal force, friction, contact point,
    spring wrench of every element; slow: the slow elements' gathered stretch and slipping,
    then the same outputs; window: multirate_window's arrays. Made inside the compiled
    loop at the start of its call (a few microseconds); the Python sub-step loop's
    multi-rate windows use one cached set (system.MultibodySystem.step_workspace)."""
    fast_index, slow_index = multirate[4], multirate[5]
    n_fast_springs, n_slow_springs = multirate[3][4].shape[0], multirate[2][4].shape[0]
    ns, nf, dof = slow_index.shape[0], fast_index.shape[0], 6 * nb
    full = (
        np.empty((nb, 6)), np.empty((nb, 3, 3)), np.empty((n_contacts, 2)),
        np.empty(n_contacts, dtype=np.bool_), np.empty(n_contacts), np.empty((n_contacts, 2)),
        np.empty((n_contacts, 3)), np.empty((n_springs, 6)),
    )  # fmt: skip
    slow = (
        np.empty((ns, 2)), np.empty(ns, dtype=np.bool_), np.empty((ns, 2)),
        np.empty(ns, dtype=np.bool_), np.empty(ns), np.empty((ns, 2)), np.empty((ns, 3)),
        np.empty((n_slow_springs, 6)),
    )  # fmt: skip
    window = (
        np.empty((nf, 2)), np.empty(nf, dtype=np.bool_), np.empty((nf, 2)),
        np.empty(nf, dtype=np.bool_), np.empty(nf), np.empty((nf, 2)), np.empty((nf, 3)),
        np.empty((n_fast_springs, 6)),
        # f_wrench, f_rotation, the zero external wrench, total, force and moment sums
        np.empty((nb, 6)), np.empty((nb, 3, 3)), np.zeros((nb, 6)), np.empty((nb, 6)),
        np.empty((nb, 3)), np.empty((nb, 3)),
        # fast_free, slow_free, other; q0, u0, q_pred, u_pred, q_end
        np.empty(dof, dtype=np.bool_), np.empty(dof, dtype=np.bool_),
        np.empty(dof, dtype=np.bool_), np.empty(dof), np.empty(dof), np.empty(dof),
        np.empty(dof), np.empty(dof),
    )  # fmt: skip
    return full, slow, window


@njit(cache=True)
def advance_compiled(h, q, u, wrench, free_dof, inertia, inertia_inverse, mass, spins):
    """One semi-implicit Euler update of the free bodies (integrator.py), in place:
    u += h M^-1 (Q - gyroscopic), then q += h G(q) u with the new u."""
    nb = mass.shape[0]
    iw = np.empty(3)
    rhs = np.empty(3)
    for i in range(nb):
        base = 6 * i
        if not free_dof[base]:
            continue
        for k in range(3):
            u[base + k] += h * wrench[i, k] / mass[i]
        w0, w1, w2 = u[base + 3], u[base + 4], u[base + 5]
        for k in range(3):
            iw[k] = inertia[i, k, 0] * w0 + inertia[i, k, 1] * w1 + inertia[i, k, 2] * w2
        # I dw/dt + w_frame x (I w) = M; w_frame = w except for wheelsets
        f1 = w2 * math.tan(q[base + 3]) if spins[i] else w1
        rhs[0] = wrench[i, 3] - (f1 * iw[2] - w2 * iw[1])
        rhs[1] = wrench[i, 4] - (w2 * iw[0] - w0 * iw[2])
        rhs[2] = wrench[i, 5] - (w0 * iw[1] - f1 * iw[0])
        for k in range(3):
            u[base + 3 + k] += h * (
                inertia_inverse[i, k, 0] * rhs[0]
                + inertia_inverse[i, k, 1] * rhs[1]
                + inertia_inverse[i, k, 2] * rhs[2]
            )
        for k in range(3):
            q[base + k] += h * u[base + k]
        phi = q[base + 3]
        chi = 0.0 if spins[i] else q[base + 4]
        cf, sf = math.cos(phi), math.sin(phi)
        cc, tc = math.cos(chi), math.tan(chi)
        wx, wy, wz = u[base + 3], u[base + 4], u[base + 5]
        spin_total = wy
        if spins[i]:
            wy = wz * sf / cf  # frame rate about the axle
        q[base + 3] += h * (wx + (sf * wy + cf * wz) * tc)
        if spins[i]:
            q[base + 4] += h * (spin_total - wy)
        else:
            q[base + 4] += h * (cf * wy - sf * wz)
        q[base + 5] += h * ((sf * wy + cf * wz) / cc)


@njit(cache=True)
def multirate_window(
    step, cycles, q, u, wrench, rotation, body, fast_body, fast_model, stretch, slipping,
    fast_index, work,
):  # fmt: skip
    """One multi-rate step of length ``step`` (H) in place: the fast bodies (``fast_body``:
    bolsters and wedges) and the forces of the fast elements (every contact and spring group
    on a fast body, in ``fast_model``, whose gravity is 0) in ``cycles`` semi-implicit Euler
    sub-cycles of h = H / cycles; every other body in one step H (docs/vehicle.md,
    "Multi-rate step").

    ``wrench`` (world force, body-frame moment; ``rotation`` its bodies' rotations) holds
    every other force at (t_n, q_n, u_n): gravity, the slow elements, the external and
    callback terms; held over the window (on the fast bodies: gravity and the frame
    transport).

    1. Sub-cycle 0 evaluates the fast elements at (q_n, u_n), exactly as one semi-implicit
       Euler step H would; with it the other bodies take a predictor step
       u* = u_n + H M^-1 (Q_slow + Q_fast,0), q* = q_n + H G u* (prescribed bodies drift at
       u_n).
    2. Sub-cycles k = 1 .. cycles-1 see the other bodies on the straight path
       q_n + (k / cycles)(q* - q_n) at velocity u* (the path semi-implicit Euler gives them);
       each sub-cycle updates the fast bodies by semi-implicit Euler at h and the fast
       contacts' friction state by the return mapping at h.
    3. The other bodies then end the step at the end of that path, q*, with the velocity
       u_n + H M^-1 (Q_slow + mean of the fast elements' reaction on them over the
       sub-cycles; world force and world moment, moved into the body frame at q_n): the
       impulses the fast bodies receive and give back are equal and opposite (linear
       momentum conserved exactly), and the fast elements' stretch at the end of the step
       is the one they had in the last sub-cycle's path (no jump of the stiff contacts,
       whose static loads of 100-700 kN would otherwise do spurious work: 15 % of a kick's
       energy in 2 s of the frictionless car with the slow bodies restepped from q_n).

    With cycles = 1 this is the semi-implicit Euler step H (same operations, round-off
    apart). Friction states of the slow contacts are the caller's (updated with dt = H).
    ``body``: system.MultibodySystem.body_arrays; ``work``: the window part of
    ``step_workspace`` (every array this needs, made once per model).
    """
    free_dof, inertia, inertia_inverse, mass, spins = body
    nb = mass.shape[0]
    dof = q.shape[0]
    h = step / cycles
    nf = fast_index.shape[0]
    # step_workspace's window arrays: nothing is allocated per call
    f_stretch, f_slipping, new_stretch, new_slipping, normal_force, friction = work[:6]
    point, spring_wrench, f_wrench, f_rotation, no_external, total = work[6:12]
    force_sum, moment_sum, fast_free, slow_free, other = work[12:17]
    q0, u0, q_pred, u_pred, q_end = work[17:22]
    for i in range(nb):
        for k in range(3):
            force_sum[i, k] = 0.0
            moment_sum[i, k] = 0.0
        for k in range(6):
            total[i, k] = 0.0
            fast_free[6 * i + k] = fast_body[i] and free_dof[6 * i + k]
            slow_free[6 * i + k] = (not fast_body[i]) and free_dof[6 * i + k]
            # rows the sub-cycles do not advance: other bodies and prescribed ones (a
            # prescribed bolster of a rig moves on its predicted path as well)
            other[6 * i + k] = (not fast_body[i]) or (not free_dof[6 * i + k])
    for j in range(dof):
        q0[j] = q[j]
        u0[j] = u[j]
        q_pred[j] = q[j]
        u_pred[j] = u[j]
    for cycle in range(cycles):
        if cycle > 0:
            fraction = cycle / cycles
            for j in range(dof):
                if other[j]:
                    q[j] = q0[j] + fraction * (q_pred[j] - q0[j])
                    u[j] = u_pred[j]
        for c in range(nf):
            f_stretch[c, 0] = stretch[fast_index[c], 0]
            f_stretch[c, 1] = stretch[fast_index[c], 1]
            f_slipping[c] = slipping[fast_index[c]]
        evaluate_compiled(
            q, u, *fast_model, f_stretch, f_slipping, h, f_wrench, new_stretch, new_slipping,
            normal_force, friction, point, spring_wrench, f_rotation, no_external,
        )  # fmt: skip
        for i in range(nb):
            if fast_body[i]:
                continue
            for k in range(3):
                force_sum[i, k] += f_wrench[i, k]
                moment_sum[i, k] += (
                    f_rotation[i, k, 0] * f_wrench[i, 3]
                    + f_rotation[i, k, 1] * f_wrench[i, 4]
                    + f_rotation[i, k, 2] * f_wrench[i, 5]
                )
        if cycle == 0:
            for i in range(nb):
                for k in range(6):
                    total[i, k] = 0.0
                    if (not fast_body[i]) and free_dof[6 * i]:
                        total[i, k] = wrench[i, k] + f_wrench[i, k]
            advance_compiled(
                step, q_pred, u_pred, total, other, inertia, inertia_inverse, mass, spins
            )
        for i in range(nb):
            if fast_body[i]:
                for k in range(6):
                    total[i, k] = wrench[i, k] + f_wrench[i, k]
        advance_compiled(h, q, u, total, fast_free, inertia, inertia_inverse, mass, spins)
        for c in range(nf):
            stretch[fast_index[c], 0] = new_stretch[c, 0]
            stretch[fast_index[c], 1] = new_stretch[c, 1]
            slipping[fast_index[c]] = new_slipping[c]
    for j in range(dof):
        if other[j]:
            q[j] = q0[j]
            u[j] = u0[j]
    for j in range(dof):
        q_end[j] = q_pred[j]
    for i in range(nb):
        if fast_body[i]:
            continue
        m0 = moment_sum[i, 0] / cycles
        m1 = moment_sum[i, 1] / cycles
        m2 = moment_sum[i, 2] / cycles
        for k in range(3):
            total[i, k] = wrench[i, k] + force_sum[i, k] / cycles
            total[i, 3 + k] = wrench[i, 3 + k] + (
                rotation[i, 0, k] * m0 + rotation[i, 1, k] * m1 + rotation[i, 2, k] * m2
            )
    advance_compiled(step, q, u, total, slow_free, inertia, inertia_inverse, mass, spins)
    for j in range(dof):
        if slow_free[j]:
            q[j] = q_end[j]
