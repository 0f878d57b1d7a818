"""Compiled (numba) kernels of the vehicle on the track.

- ``transport``, ``wheelset_inputs``, ``wheelset_forces``: the per-sub-step callbacks' work
  (same equations as the numpy code in track_frame.FrameTransport and
  wheelrail_coupling.WheelRailCoupling; test_vehicle_track_frame.py checks both agree).
- ``integrate_on_track``: the whole sub-step loop of the car on the track in compiled code
  (element forces, speed guide, wheel-rail forces, frame transport, integrator update), the
  default path of on_track.TankCarOnTrack; the Python loop with the callbacks stays as the
  reference (test_vehicle_track_fused.py checks both agree).
- ``tank_motion``, ``vehicle_state``: the TankMotion and VehicleState outputs;
  ``prepare_step``, ``route_evaluate_all``: TrackFrame's step preparation and route memory.

Every kernel has its numpy form as reference and fallback (used when numba is missing).
"""

from __future__ import annotations

import numpy as np

# Importing the element kernel runs compiled_cache.invalidate_stale_cache() first, so no
# stale cache of this module's kernels is loaded either.
# numba's njit, or the element kernel's pass-through stand-in when numba is missing.
from .elements.kernel import AVAILABLE, njit
from .elements.kernel import _rotation as _element_rotation

if AVAILABLE:
    from .elements.kernel import advance_elements, evaluate_elements, step_workspace
    from .wheelrail.kernel import _evaluate as wheelrail_evaluate


@njit(cache=True)
def _cross(a0, a1, a2, b0, b1, b2):
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True)
def transport(
    mass, inertia, position, velocity, rotation, omega_body, total_omega, omega, omega_dot,
    origin_acceleration, gravity_difference, out,
):  # fmt: skip
    """Transport force and moment of every body (track_frame module docstring)."""
    w0, w1, w2 = omega[0], omega[1], omega[2]
    d0, d1, d2 = omega_dot[0], omega_dot[1], omega_dot[2]
    for n in range(mass.size):
        r0, r1, r2 = position[n, 0], position[n, 1], position[n, 2]
        c0, c1, c2 = _cross(d0, d1, d2, r0, r1, r2)
        e0, e1, e2 = _cross(w0, w1, w2, r0, r1, r2)
        f0 = e0 + 2.0 * velocity[n, 0]
        f1 = e1 + 2.0 * velocity[n, 1]
        f2 = e2 + 2.0 * velocity[n, 2]
        g0, g1, g2 = _cross(w0, w1, w2, f0, f1, f2)
        m = mass[n]
        out[n, 0] = m * (gravity_difference[0] - origin_acceleration[0] - c0 - g0)
        out[n, 1] = m * (gravity_difference[1] - origin_acceleration[1] - c1 - g1)
        out[n, 2] = m * (gravity_difference[2] - origin_acceleration[2] - c2 - g2)
        rot = rotation[n]
        ob = np.empty(3)
        odb = np.empty(3)
        for i in range(3):  # R^T Omega, R^T Omega'
            ob[i] = rot[0, i] * w0 + rot[1, i] * w1 + rot[2, i] * w2
            odb[i] = rot[0, i] * d0 + rot[1, i] * d1 + rot[2, i] * d2
        wf = omega_body[n]
        x0, x1, x2 = _cross(wf[0], wf[1], wf[2], ob[0], ob[1], ob[2])
        odb[0] -= x0
        odb[1] -= x1
        odb[2] -= x2
        inn = inertia[n]
        tw = total_omega[n]
        iw = np.empty(3)
        io = np.empty(3)
        ia = np.empty(3)
        for i in range(3):
            iw[i] = inn[i, 0] * tw[0] + inn[i, 1] * tw[1] + inn[i, 2] * tw[2]
            io[i] = inn[i, 0] * ob[0] + inn[i, 1] * ob[1] + inn[i, 2] * ob[2]
            ia[i] = inn[i, 0] * odb[0] + inn[i, 1] * odb[1] + inn[i, 2] * odb[2]
        a0, a1, a2 = _cross(ob[0], ob[1], ob[2], iw[0], iw[1], iw[2])
        b0, b1, b2 = _cross(wf[0], wf[1], wf[2], io[0], io[1], io[2])
        h0, h1, h2 = _cross(ob[0], ob[1], ob[2], io[0], io[1], io[2])
        mb0 = -ia[0] - a0 - b0 - h0
        mb1 = -ia[1] - a1 - b1 - h1
        mb2 = -ia[2] - a2 - b2 - h2
        for i in range(3):
            out[n, 3 + i] = rot[i, 0] * mb0 + rot[i, 1] * mb1 + rot[i, 2] * mb2


@njit(cache=True)
def wheelset_inputs(
    index, nominal_x, position, rotation, velocity, omega_world, total_omega, d_phi, d_psi,
    offset, d_phi_rate, d_psi_rate, offset_rate, irregularity, irregularity_rate, curvature,
    rolling_radius, pose, rates, track, rot_local,
):  # fmt: skip
    """Pose and rates of each wheelset in its local track frame (wheelrail_coupling)."""
    for w in range(index.size):
        n = index[w]
        cf, sf = np.cos(d_phi[w]), np.sin(d_phi[w])
        cp, sp = np.cos(d_psi[w]), np.sin(d_psi[w])
        # Rz(d_psi) Rx(d_phi)
        rl = rot_local[w]
        rl[0, 0], rl[0, 1], rl[0, 2] = cp, -sp * cf, sp * sf
        rl[1, 0], rl[1, 1], rl[1, 2] = sp, cp * cf, -cp * sf
        rl[2, 0], rl[2, 1], rl[2, 2] = 0.0, sf, cf
        a0 = position[n, 0] - nominal_x[w]
        a1 = position[n, 1] - offset[w]
        a2 = position[n, 2]
        wl0, wl2 = d_phi_rate[w], d_psi_rate[w]
        # v_rel - o' - w_local x arm,  w_local = (wl0, 0, wl2)
        v0 = velocity[n, 0] + wl2 * a1
        v1 = velocity[n, 1] - offset_rate[w] - (wl2 * a0 - wl0 * a2)
        v2 = velocity[n, 2] - wl0 * a1
        o0 = omega_world[n, 0] - wl0
        o1 = omega_world[n, 1]
        o2 = omega_world[n, 2] - wl2
        for i in range(3):
            pose[w, i] = rl[0, i] * a0 + rl[1, i] * a1 + rl[2, i] * a2
            rates[w, i] = rl[0, i] * v0 + rl[1, i] * v1 + rl[2, i] * v2
        pose[w, 2] -= rolling_radius
        rot = rotation[n]
        # orientation relative to the local frame: rl^T rot; roll from row 2, yaw from column 0
        m21 = rl[0, 2] * rot[0, 1] + rl[1, 2] * rot[1, 1] + rl[2, 2] * rot[2, 1]
        m22 = rl[0, 2] * rot[0, 2] + rl[1, 2] * rot[1, 2] + rl[2, 2] * rot[2, 2]
        m10 = rl[0, 1] * rot[0, 0] + rl[1, 1] * rot[1, 0] + rl[2, 1] * rot[2, 0]
        m00 = rl[0, 0] * rot[0, 0] + rl[1, 0] * rot[1, 0] + rl[2, 0] * rot[2, 0]
        pose[w, 3] = np.arctan2(m21, m22)
        pose[w, 4] = 0.0
        pose[w, 5] = np.arctan2(m10, m00)
        rates[w, 3] = rl[0, 0] * o0 + rl[1, 0] * o1 + rl[2, 0] * o2
        rates[w, 4] = total_omega[n, 1]
        rates[w, 5] = rl[0, 2] * o0 + rl[1, 2] * o1 + rl[2, 2] * o2
        for j in range(4):
            track[w, j] = irregularity[w, j]
            track[w, 4 + j] = irregularity_rate[w, j]
        track[w, 8] = curvature[w]


@njit(cache=True)
def wheelset_forces(index, rot_local, force, moment, out):
    """Local-frame force and moment of each wheelset turned back into F (rows of out)."""
    for w in range(index.size):
        n = index[w]
        rl = rot_local[w]
        for i in range(3):
            out[n, i] = rl[i, 0] * force[w, 0] + rl[i, 1] * force[w, 1] + rl[i, 2] * force[w, 2]
            out[n, 3 + i] = (
                rl[i, 0] * moment[w, 0] + rl[i, 1] * moment[w, 1] + rl[i, 2] * moment[w, 2]
            )


# ---- the fused sub-step loop of the car on the track ------------------------------------------
#: Layout of ``frame_scalars`` (TrackFrame.compiled_arrays): values at t_k of the frame's own
#: path at the car body point (curvature, cant angle and their rates in time), and the heading
#: of the route's tangent there relative to F (and its rate).
FRAME_SCALARS = (
    "t0", "started", "speed", "acceleration", "curvature", "curvature_rate", "cant_angle",
    "cant_angle_rate", "gravity", "tangent_heading", "tangent_heading_rate",
    "cant_angle_acceleration",
)  # fmt: skip
#: Layout of ``frame_offsets``: start index in TrackFrame's packed base/rate arrays of each
#: per-TrackInput-point quantity (5 values each; irregularity 5 x 4, row-major) and of each
#: per-body quantity (one value per body).
FRAME_OFFSETS = (
    "curvature", "point_d_phi", "point_d_psi", "point_offset", "irregularity", "body_d_phi",
    "body_d_psi", "body_offset",
)  # fmt: skip
#: Layout of ``guide``: body index, reference x (m), stiffness (N/m), damping (N s/m).
GUIDE_FIELDS = ("body", "reference_x", "stiffness", "damping")


@njit(cache=True)
def frame_motion(tau, scalars, omega, omega_dot, origin_acceleration, gravity_difference):
    """Motion of F at t_k + tau (TrackFrame.state, same expressions and operation order);
    returns the speed v. gravity_difference = g_F - (0, 0, -g)."""
    v0, a = scalars[2], scalars[3]
    kappa_c0, kappa_rate_c, phi_c0, phi_rate_c = scalars[4], scalars[5], scalars[6], scalars[7]
    g = scalars[8]
    phi_acc_c = scalars[11]
    v = v0 + a * tau
    kappa_c = kappa_c0 + kappa_rate_c * tau
    phi_c = phi_c0 + tau * (phi_rate_c + 0.5 * tau * phi_acc_c)
    phi_rate_c = phi_rate_c + phi_acc_c * tau
    sin_c, cos_c = np.sin(phi_c), np.cos(phi_c)
    heading_rate = v * kappa_c
    heading_acc = a * kappa_c + v * kappa_rate_c
    omega[0] = phi_rate_c
    omega[1] = heading_rate * sin_c
    omega[2] = heading_rate * cos_c
    omega_dot[0] = phi_acc_c
    omega_dot[1] = heading_acc * sin_c + heading_rate * cos_c * phi_rate_c
    omega_dot[2] = heading_acc * cos_c - heading_rate * sin_c * phi_rate_c
    origin_acceleration[0] = a
    origin_acceleration[1] = v * heading_rate * cos_c
    origin_acceleration[2] = -v * heading_rate * sin_c
    gravity_difference[0] = 0.0 - 0.0
    gravity_difference[1] = -g * sin_c - 0.0
    gravity_difference[2] = -g * cos_c - (-g)
    return v


@njit(cache=True)
def integrate_on_track(
    count, h, q, u, t_start, t_end, body, model, stretch, slipping, external, frame,
    wheelsets, wheelrail, guide, multirate, end,
):  # fmt: skip
    """``count`` semi-implicit Euler sub-steps of the car on the track, all compiled.

    Per sub-step the same sequence as the Python path (integrator.SemiImplicitEuler._substep
    with system.evaluate and its callbacks): the element forces and the held external wrench
    (elements.kernel.evaluate_elements, the rig loop's first half), then the callbacks'
    terms summed in the order of system._add_external -- the speed guide (speed_guide.py),
    the wheel-rail forces (wheelset_inputs, wheelrail.kernel._evaluate, wheelset_forces)
    and the frame transport (transport) -- with the frame state of TrackFrame.state
    extrapolated from t_k to second order (base + rate tau + accel tau^2 / 2, rates rate +
    accel tau), then elements.kernel.advance_elements (the rig loop's second half: the
    semi-implicit Euler update, or with a sub-cycle count > 0 in ``multirate`` the
    multi-rate window with bolsters and wedges sub-cycled and the wheel-rail, transport and
    guide terms held over the sub-step, and the friction state).

    Arguments, each a tuple built once per car: ``body`` (MultibodySystem.body_arrays),
    ``model`` (kernel_model_arrays), ``frame`` (TrackFrame.compiled_arrays: scalars, base,
    rate, accel, offsets), ``wheelsets`` (index, nominal x, rolling radius), ``wheelrail``
    (the wheel-rail kernel's tables), ``guide`` (GUIDE_FIELDS), ``multirate``
    (multirate_arrays), ``end`` (the car's end-evaluation arrays); the scratch arrays are
    made once for the call (elements.kernel.step_workspace, ``track_workspace``): no
    sub-step allocates.

    After the loop the final state is evaluated once more with dt = 0 (what the outputs
    evaluate: tank accelerations, wheel-rail forces) into ``end``, frame at ``t_end``. q, u,
    stretch, slipping are updated in place. Returns (status, sub-step): status 0 is
    success, 1-4 name a non-finite wheel-rail input (wheelrail.contact.KERNEL_STATUS) met
    at that sub-step (``count`` for the final evaluation).
    """
    frame_scalars, frame_base, frame_rate, frame_accel, frame_offsets = frame
    wheelset_index, nominal_x, rolling_radius = wheelsets
    wr_table, wr_consts, wr_hertz, wr_kalker, wr_cells, wr_strips = wheelrail
    reference_position, mass, spins = model[0], model[1], model[2]
    # scratch made here, once per call (elements.kernel.step_workspace's note)
    ws = step_workspace(mass.shape[0], stretch.shape[0], model[4].shape[0], multirate)
    track_ws = track_workspace(
        mass.shape[0], wheelsets[0].shape[0], frame[1].shape[0], end[2].shape[1]
    )
    inertia = body[1]
    full = ws[0]
    wrench, rotation = full[0], full[1]
    position, velocity, omega_body, total_omega, omega_world = track_ws[:5]
    extra, coupling_out, transport_out, omega, omega_dot = track_ws[5:10]
    origin_acceleration, gravity_difference, packed, d_phi, d_psi = track_ws[10:15]
    offset, d_phi_rate, d_psi_rate, offset_rate, curvature = track_ws[15:20]
    irregularity, irregularity_rate, pose, rates, track = track_ws[20:25]
    rot_local, speed, contact = track_ws[25:28]
    nb = mass.shape[0]
    w = wheelset_index.shape[0]
    points = 5
    o_kappa, o_phi, o_psi = frame_offsets[0], frame_offsets[1], frame_offsets[2]
    o_off, o_irr = frame_offsets[3], frame_offsets[4]
    for j in range(points):  # irregularity rates are constant over the step
        for k in range(4):
            irregularity_rate[j, k] = frame_rate[o_irr + 4 * j + k]
    for i in range(nb):  # rows of bodies that are not wheelsets stay 0
        for k in range(6):
            coupling_out[i, k] = 0.0
    frame_t0, started = frame_scalars[0], frame_scalars[1] > 0.5
    guide_body = int(guide[0])
    split_step = multirate[0] > 0
    energy = 0.0
    t = t_start
    for step in range(count + 1):
        last = step == count
        dt_friction = h
        if last:
            t = t_end
            dt_friction = 0.0
        # multi-rate: the slow elements here, the fast ones in the window
        energy = evaluate_elements(
            q, u, model, multirate, stretch, slipping, dt_friction, external,
            split_step and not last, ws,
        )  # fmt: skip
        # kinematics (system.Kinematics)
        for i in range(nb):
            for k in range(3):
                position[i, k] = reference_position[i, k] + q[6 * i + k]
                velocity[i, k] = u[6 * i + k]
                omega_body[i, k] = u[6 * i + 3 + k]
                total_omega[i, k] = u[6 * i + 3 + k]
            if spins[i]:
                omega_body[i, 1] = u[6 * i + 5] * np.tan(q[6 * i + 3])
            for k in range(3):
                omega_world[i, k] = (
                    rotation[i, k, 0] * omega_body[i, 0]
                    + rotation[i, k, 1] * omega_body[i, 1]
                    + rotation[i, k, 2] * omega_body[i, 2]
                )
            for k in range(6):
                extra[i, k] = 0.0
        # speed guide (speed_guide.SpeedGuide.force)
        x = position[guide_body, 0] - guide[1]
        extra[guide_body, 0] += -guide[2] * x - guide[3] * velocity[guide_body, 0]
        # frame state at t (TrackFrame.state)
        tau = t - frame_t0 if started else 0.0
        for j in range(packed.shape[0]):
            packed[j] = frame_base[j] + tau * (frame_rate[j] + 0.5 * tau * frame_accel[j])
        for j in range(points):
            d_phi[j] = packed[o_phi + j]
            d_psi[j] = packed[o_psi + j]
            offset[j] = packed[o_off + j]
            d_phi_rate[j] = frame_rate[o_phi + j] + frame_accel[o_phi + j] * tau
            d_psi_rate[j] = frame_rate[o_psi + j] + frame_accel[o_psi + j] * tau
            offset_rate[j] = frame_rate[o_off + j] + frame_accel[o_off + j] * tau
            curvature[j] = packed[o_kappa + j]
            for k in range(4):
                irregularity[j, k] = packed[o_irr + 4 * j + k]
        v = frame_motion(
            tau, frame_scalars, omega, omega_dot, origin_acceleration, gravity_difference
        )
        # wheel-rail forces (wheelrail_coupling.WheelRailCoupling)
        wheelset_inputs(
            wheelset_index, nominal_x, position, rotation, velocity, omega_world, total_omega,
            d_phi, d_psi, offset, d_phi_rate, d_psi_rate, offset_rate, irregularity,
            irregularity_rate, curvature, rolling_radius, pose, rates, track, rot_local,
        )  # fmt: skip
        for j in range(w):
            speed[j] = v
        status = wheelrail_evaluate(
            pose, rates, speed, track, wr_table, wr_consts, wr_hertz, wr_kalker, wr_cells,
            wr_strips, contact,
        )  # fmt: skip
        if status != 0:
            return status, step
        wheelset_forces(wheelset_index, rot_local, contact[:, 0:3], contact[:, 3:6], coupling_out)
        # frame transport (track_frame.FrameTransport)
        transport(
            mass, inertia, position, velocity, rotation, omega_body, total_omega, omega,
            omega_dot, origin_acceleration, gravity_difference, transport_out,
        )  # fmt: skip
        # system._add_external: sources in order, then moments into the body frame
        for i in range(nb):
            for k in range(6):
                extra[i, k] = (extra[i, k] + coupling_out[i, k]) + transport_out[i, k]
            for k in range(3):
                wrench[i, k] += extra[i, k]
            e0, e1, e2 = extra[i, 3], extra[i, 4], extra[i, 5]
            for k in range(3):
                wrench[i, 3 + k] += (
                    rotation[i, 0, k] * e0 + rotation[i, 1, k] * e1 + rotation[i, 2, k] * e2
                )
        if last:
            break
        advance_elements(h, q, u, body, multirate, stretch, slipping, ws)
        t += h
    # the final evaluation, for the outputs
    end_wrench, end_rotation, end_contact, end_pose, end_normal_force, end_friction = end[:6]
    end_point, end_stretch, end_slipping, end_spring_wrench, end_energy = end[6:11]
    end_wrench[:, :] = wrench
    end_rotation[:, :, :] = rotation
    end_contact[:, :] = contact
    end_pose[:, :] = pose
    end_normal_force[:] = full[4]
    end_friction[:, :] = full[5]
    end_point[:, :] = full[6]
    end_stretch[:, :] = full[2]
    end_slipping[:] = full[3]
    end_spring_wrench[:, :] = full[7]
    end_energy[0] = energy
    return 0, count


@njit(cache=True)
def track_workspace(nb, wheelsets, packed, result_width):
    """integrate_on_track's own scratch arrays: the bodies' kinematics and extra terms, the
    frame state, the five TrackInput points' local frames and track values, the
    wheelsets' poses, rates, track rows, local rotations, speeds and packed results."""
    p, w = 5, wheelsets
    return (
        np.empty((nb, 3)), np.empty((nb, 3)), np.empty((nb, 3)), np.empty((nb, 3)),
        np.empty((nb, 3)), np.empty((nb, 6)), np.zeros((nb, 6)), np.empty((nb, 6)),
        np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(packed),
        np.empty(p), np.empty(p), np.empty(p), np.empty(p), np.empty(p), np.empty(p),
        np.empty(p), np.empty((p, 4)), np.empty((p, 4)),
        np.empty((w, 6)), np.empty((w, 6)), np.empty((w, 9)), np.empty((w, 3, 3)),
        np.empty(w), np.empty((w, result_width)),
    )  # fmt: skip


# ---- outputs at the end of a macro step ----------------------------------------------------------
# R = Rz(psi) Ry(chi) Rx(phi) (kinematics.rotation_matrices): the element kernel's one form.
_rotation_zyx = _element_rotation


@njit(cache=True)
def _local_rotation(d_phi, d_psi, out):
    """R_local = Rz(d_psi) Rx(d_phi) (track_frame.local_rotations)."""
    _rotation_zyx(d_phi, 0.0, d_psi, out)


@njit(cache=True)
def _zyx(m, out, start):
    """(roll, pitch, yaw) of R = Rz(yaw) Ry(pitch) Rx(roll) (on_track._zyx_angles)."""
    out[start] = np.arctan2(m[2, 1], m[2, 2])
    out[start + 1] = -np.arcsin(min(max(m[2, 0], -1.0), 1.0))
    out[start + 2] = np.arctan2(m[1, 0], m[0, 0])


@njit(cache=True)
def tank_motion(
    body, q, u, wrench, mass, inertia, inertia_inverse, reference, axis_point, tau,
    frame_scalars, out,
):  # fmt: skip
    """TankMotion.msg fields at the current state (on_track.TankCarOnTrack.tank_motion with
    vehicle.TankCarVehicle.tank_motion: the car body's accelerations from ``wrench`` (world
    force, body-frame moment), the tank axis point O, then the frame's transport terms at
    t_k + tau). ``out`` (12): longitudinal, lateral, vertical acceleration, roll, pitch, yaw,
    roll, pitch, yaw rate, roll, pitch, yaw acceleration (the speed is the frame's)."""
    b = 6 * body
    rot = np.empty((3, 3))
    _rotation_zyx(q[b + 3], q[b + 4], q[b + 5], rot)
    w = u[b + 3 : b + 6]
    inn = inertia[body]
    iw = np.empty(3)
    for i in range(3):
        iw[i] = inn[i, 0] * w[0] + inn[i, 1] * w[1] + inn[i, 2] * w[2]
    g0, g1, g2 = _cross(w[0], w[1], w[2], iw[0], iw[1], iw[2])
    rhs = np.array([wrench[body, 3] - g0, wrench[body, 4] - g1, wrench[body, 5] - g2])
    alpha = np.empty(3)  # body-frame angular acceleration
    acc = np.empty(3)
    arm = np.empty(3)
    omega_world = np.empty(3)
    alpha_world = np.empty(3)
    inv = inertia_inverse[body]
    for i in range(3):
        alpha[i] = inv[i, 0] * rhs[0] + inv[i, 1] * rhs[1] + inv[i, 2] * rhs[2]
        acc[i] = wrench[body, i] / mass[body]
    for i in range(3):
        arm[i] = 0.0
        omega_world[i] = 0.0
        alpha_world[i] = 0.0
        for j in range(3):
            arm[i] += rot[i, j] * (axis_point[j] - reference[body, j])
            omega_world[i] += rot[i, j] * w[j]
            alpha_world[i] += rot[i, j] * alpha[j]
    # vehicle.tank_motion: a_O = a_cg + alpha x r + omega x (omega x r), v_O = v + omega x r
    c0, c1, c2 = _cross(alpha_world[0], alpha_world[1], alpha_world[2], arm[0], arm[1], arm[2])
    e0, e1, e2 = _cross(omega_world[0], omega_world[1], omega_world[2], arm[0], arm[1], arm[2])
    f0, f1, f2 = _cross(omega_world[0], omega_world[1], omega_world[2], e0, e1, e2)
    a_rel = np.array([acc[0] + c0 + f0, acc[1] + c1 + f1, acc[2] + c2 + f2])
    r = np.empty(3)
    v = np.empty(3)
    for i in range(3):
        r[i] = reference[body, i] + q[b + i] + arm[i]
    v[0], v[1], v[2] = u[b] + e0, u[b + 1] + e1, u[b + 2] + e2
    # on_track.tank_motion: plus the transport acceleration of F, all in tank axes
    omega = np.empty(3)
    omega_dot = np.empty(3)
    a0 = np.empty(3)
    gravity_difference = np.empty(3)
    frame_motion(tau, frame_scalars, omega, omega_dot, a0, gravity_difference)
    k0, k1, k2 = _cross(omega_dot[0], omega_dot[1], omega_dot[2], r[0], r[1], r[2])
    m0, m1, m2 = _cross(omega[0], omega[1], omega[2], r[0], r[1], r[2])
    n0, n1, n2 = _cross(omega[0], omega[1], omega[2], m0, m1, m2)
    p0, p1, p2 = _cross(omega[0], omega[1], omega[2], v[0], v[1], v[2])
    a_total = np.array(
        [
            a_rel[0] + a0[0] + k0 + n0 + 2.0 * p0,
            a_rel[1] + a0[1] + k1 + n1 + 2.0 * p1,
            a_rel[2] + a0[2] + k2 + n2 + 2.0 * p2,
        ]
    )
    omega_b = np.empty(3)
    omega_dot_b = np.empty(3)
    for i in range(3):
        out[i] = rot[0, i] * a_total[0] + rot[1, i] * a_total[1] + rot[2, i] * a_total[2]
        omega_b[i] = rot[0, i] * omega[0] + rot[1, i] * omega[1] + rot[2, i] * omega[2]
        omega_dot_b[i] = (
            rot[0, i] * omega_dot[0] + rot[1, i] * omega_dot[1] + rot[2, i] * omega_dot[2]
        )
    x0, x1, x2 = _cross(w[0], w[1], w[2], omega_b[0], omega_b[1], omega_b[2])
    for i in range(3):
        out[6 + i] = w[i] + omega_b[i]
    out[9] = alpha[0] + omega_dot_b[0] - x0
    out[10] = alpha[1] + omega_dot_b[1] - x1
    out[11] = alpha[2] + omega_dot_b[2] - x2
    # attitude from the horizontal: Rx(phi_c) R
    phi_c = frame_scalars[6] + tau * (frame_scalars[7] + 0.5 * tau * frame_scalars[11])
    cant = np.empty((3, 3))
    _local_rotation(phi_c, 0.0, cant)
    absolute = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            absolute[i, j] = (
                cant[i, 0] * rot[0, j] + cant[i, 1] * rot[1, j] + cant[i, 2] * rot[2, j]
            )
    _zyx(absolute, out, 3)
    out[5] -= frame_scalars[9] + frame_scalars[10] * tau  # yaw from the track tangent at O


@njit(cache=True)
def vehicle_state(
    q, u, reference, spins, frame_base, frame_rate, frame_accel, frame_offsets, tau, wheelset_index,
    travelled, speed, rolling_radius, car_body, position_out, velocity_out, spin_out,
):  # fmt: skip
    """VehicleState.msg body fields (on_track.TankCarOnTrack.vehicle_state): every body
    relative to the local track frame at its nominal position; returns the car body
    reference point's lateral displacement."""
    nb = reference.shape[0]
    o_phi, o_psi, o_off = frame_offsets[5], frame_offsets[6], frame_offsets[7]
    rl = np.empty((3, 3))
    rot = np.empty((3, 3))
    rel = np.empty((3, 3))
    lateral = 0.0
    for n in range(nb):
        b = 6 * n
        i_phi, i_psi, i_off = o_phi + n, o_psi + n, o_off + n
        d_phi = frame_base[i_phi] + tau * (frame_rate[i_phi] + 0.5 * tau * frame_accel[i_phi])
        d_psi = frame_base[i_psi] + tau * (frame_rate[i_psi] + 0.5 * tau * frame_accel[i_psi])
        offset = frame_base[i_off] + tau * (frame_rate[i_off] + 0.5 * tau * frame_accel[i_off])
        wl0 = frame_rate[i_phi] + frame_accel[i_phi] * tau
        wl2 = frame_rate[i_psi] + frame_accel[i_psi] * tau
        offset_rate = frame_rate[i_off] + frame_accel[i_off] * tau
        _local_rotation(d_phi, d_psi, rl)
        phi, psi = q[b + 3], q[b + 5]
        chi = 0.0 if spins[n] else q[b + 4]
        _rotation_zyx(phi, chi, psi, rot)
        a0 = reference[n, 0] + q[b] - reference[n, 0]
        a1 = reference[n, 1] + q[b + 1] - offset
        a2 = reference[n, 2] + q[b + 2]
        v0 = u[b] + wl2 * a1
        v1 = u[b + 1] - offset_rate - (wl2 * a0 - wl0 * a2)
        v2 = u[b + 2] - wl0 * a1
        for i in range(3):
            position_out[b + i] = rl[0, i] * a0 + rl[1, i] * a1 + rl[2, i] * a2
            velocity_out[b + i] = rl[0, i] * v0 + rl[1, i] * v1 + rl[2, i] * v2
            for j in range(3):
                rel[i, j] = rl[0, i] * rot[0, j] + rl[1, i] * rot[1, j] + rl[2, i] * rot[2, j]
        position_out[b + 1] -= reference[n, 1]
        position_out[b + 2] -= reference[n, 2]
        _zyx(rel, position_out, b + 3)
        # angle rates (kinematics.angle_rates) of the body's frame minus the local frame's
        wx, wz = u[b + 3], u[b + 5]
        wy = u[b + 5] * np.tan(phi) if spins[n] else u[b + 4]
        cf, sf = np.cos(phi), np.sin(phi)
        cc, tc = np.cos(chi), np.tan(chi)
        velocity_out[b + 3] = wx + (sf * wy + cf * wz) * tc - wl0
        velocity_out[b + 4] = cf * wy - sf * wz
        velocity_out[b + 5] = (sf * wy + cf * wz) / cc - wl2
        if n == car_body:  # reference point (rail top, midway between the bogies)
            p = np.array([a0, a1, a2])
            for i in range(3):
                for j in range(3):
                    p[i] -= rot[i, j] * reference[n, j]
            lateral = rl[0, 1] * p[0] + rl[1, 1] * p[1] + rl[2, 1] * p[2]
    for w in range(wheelset_index.shape[0]):
        n = wheelset_index[w]
        spin_out[w] = u[6 * n + 4]
        position_out[6 * n + 4] = q[6 * n + 4] - travelled / rolling_radius
        velocity_out[6 * n + 4] = spin_out[w] - speed / rolling_radius
    return lateral


@njit(cache=True)
def route_evaluate_all(S, K, H, Y, Z, s, value, first, second, third, slope_out):
    """A piecewise linear sample function (S, K), its slope and its first three integrals
    (H, Y, Z) at the distances s (track_frame.RouteMemory.evaluate_all, same formulas): exact
    for K linear between samples, constant beyond the ends."""
    n = S.shape[0]
    for m in range(s.shape[0]):
        x = s[m]
        lo, hi = 0, n  # first index with S > x (searchsorted, side="right")
        while lo < hi:
            mid = (lo + hi) // 2
            if S[mid] <= x:
                lo = mid + 1
            else:
                hi = mid
        j = min(max(lo - 1, 0), n - 1)
        d = x - S[j]
        slope = 0.0
        if j < n - 1 and d >= 0:
            slope = (K[j + 1] - K[j]) / (S[j + 1] - S[j])
        d2 = d * d
        value[m] = K[j] + slope * d
        first[m] = H[j] + K[j] * d + 0.5 * slope * d2
        second[m] = Y[j] + H[j] * d + 0.5 * K[j] * d2 + slope * (d2 * d) / 6.0
        third[m] = Z[j] + Y[j] * d + 0.5 * H[j] * d2 + K[j] * (d2 * d) / 6.0
        third[m] += slope * (d2 * d2) / 24.0
        slope_out[m] = slope


@njit(cache=True)
def prepare_step(
    curvature, curvature_rate, cant, cant_rate, irregularity, irregularity_rate, speed,
    rail_centre_distance, body_x, point_x, order, body_heading, body_offset, point_heading,
    point_offset, body_kappa, point_kappa, body_kappa_slope, point_kappa_slope, acceleration,
    kappa_c, kappa_slope_c, phi_c, phi_rate_c, phi_acc_c, base, rate, accel,
):  # fmt: skip
    """TrackFrame._prepare_step's base and rate arrays (same formulas, same layout:
    TrackFrame.PACKED_LAYOUT); irregularity (rate): (4 fields, 5 points). body_kappa,
    point_kappa (_slope): the route memory's curvature (and its derivative in s) at the bodies
    and points; kappa_c, kappa_slope_c, phi_c, phi_rate_c, phi_acc_c: the frame's own path
    (curvature and its derivative in s, cant angle and its first two time derivatives);
    accel: the second time derivatives (0 for the TrackInput values, which carry rates only)."""
    a = acceleration
    n_p, n_b = point_x.shape[0], body_x.shape[0]
    b = rail_centre_distance
    v = speed
    phi = np.empty(n_p)
    phi_rate = np.empty(n_p)
    for j in range(n_p):
        phi[j] = -np.arcsin(cant[j] / b)
        phi_rate[j] = -cant_rate[j] / (b * np.cos(phi[j]))
    px = point_x[order]
    body_phi = np.interp(body_x, px, phi[order])
    body_phi_rate = np.interp(body_x, px, phi_rate[order])
    for j in range(accel.shape[0]):
        accel[j] = 0.0
    k = 0
    for j in range(n_p):
        base[k + j], rate[k + j] = curvature[j], curvature_rate[j]
        base[k + n_p + j], rate[k + n_p + j] = cant[j], cant_rate[j]
        base[k + 2 * n_p + j], rate[k + 2 * n_p + j] = phi[j], phi_rate[j]
    k = 3 * n_p
    for i in range(n_b):
        base[k + i] = body_phi[i] - phi_c
        rate[k + i] = body_phi_rate[i] - phi_rate_c
        accel[k + i] = -phi_acc_c
        base[k + n_b + i] = body_heading[i]
        rate[k + n_b + i] = v * (body_kappa[i] - kappa_c)
        accel[k + n_b + i] = a * (body_kappa[i] - kappa_c) + v * v * (
            body_kappa_slope[i] - kappa_slope_c
        )
        base[k + 2 * n_b + i] = body_offset[i]
        rate[k + 2 * n_b + i] = v * (body_heading[i] - body_x[i] * kappa_c)
        accel[k + 2 * n_b + i] = a * (body_heading[i] - body_x[i] * kappa_c) + v * v * (
            body_kappa[i] - kappa_c - body_x[i] * kappa_slope_c
        )
    k = 3 * n_p + 3 * n_b
    for j in range(n_p):
        base[k + j] = phi[j] - phi_c
        rate[k + j] = phi_rate[j] - phi_rate_c
        accel[k + j] = -phi_acc_c
        base[k + n_p + j] = point_heading[j]
        rate[k + n_p + j] = v * (point_kappa[j] - kappa_c)
        accel[k + n_p + j] = a * (point_kappa[j] - kappa_c) + v * v * (
            point_kappa_slope[j] - kappa_slope_c
        )
        base[k + 2 * n_p + j] = point_offset[j]
        rate[k + 2 * n_p + j] = v * (point_heading[j] - point_x[j] * kappa_c)
        accel[k + 2 * n_p + j] = a * (point_heading[j] - point_x[j] * kappa_c) + v * v * (
            point_kappa[j] - kappa_c - point_x[j] * kappa_slope_c
        )
    k = 6 * n_p + 3 * n_b
    for j in range(n_p):
        for f in range(irregularity.shape[0]):
            base[k + irregularity.shape[0] * j + f] = irregularity[f, j]
            rate[k + irregularity.shape[0] * j + f] = irregularity_rate[f, j]


@njit(cache=True)
def relative_route(memory, cant_memory, s_c, a, x, scratch, out, path):
    """TrackFrame._relative_route (same formulas, same operation order) on the route
    memories (``memory``, ``cant_memory``: (S, K, H, Y, Z, count) of RouteMemory): the
    frame's path at the car body point into ``path`` (FRAME_PATH_FIELDS) and, at the nominal
    positions x, the route's curvature, its derivative in s, the heading and the lateral
    offset relative to F into the rows of ``out`` (4, len(x)). ``scratch``: (12, len(x) + 2)."""
    S, K, H, Y, Z, n = memory
    S, K, H, Y, Z = S[:n], K[:n], H[:n], Y[:n], Z[:n]
    CS, CK, CH, CY, CZ, cn = cant_memory
    CS, CK, CH, CY, CZ = CS[:cn], CK[:cn], CH[:cn], CY[:cn], CZ[:cn]
    nx = x.shape[0]
    s, value, first = scratch[0], scratch[1], scratch[2]
    second, third, slope = scratch[3], scratch[4], scratch[5]
    c_s, c_value, c_first = scratch[6, :2], scratch[7, :2], scratch[8, :2]
    c_second, c_third, c_slope = scratch[9, :2], scratch[10, :2], scratch[11, :2]
    if a == 0.0:  # F on the route itself
        c_s[0] = s_c
        route_evaluate_all(
            S, K, H, Y, Z, c_s[:1], value[:1], first[:1], second[:1], third[:1], slope[:1]
        )
        kappa0, heading0, lateral0, slope0 = value[0], first[0], second[0], slope[0]
        route_evaluate_all(
            CS, CK, CH, CY, CZ, c_s[:1], c_value[:1], c_first[:1], c_second[:1], c_third[:1],
            c_slope[:1],
        )  # fmt: skip
        path[0], path[1], path[2], path[3], path[4] = kappa0, slope0, c_value[0], c_slope[0], 0.0
        for i in range(nx):
            s[i] = s_c + x[i]
        route_evaluate_all(
            S, K, H, Y, Z, s[:nx], value[:nx], first[:nx], second[:nx], third[:nx], slope[:nx]
        )
        for i in range(nx):
            out[0, i] = value[i]
            out[1, i] = slope[i]
            out[2, i] = first[i] - heading0
            out[3, i] = second[i] - lateral0 - x[i] * heading0
        return
    s[0], s[1] = s_c - a, s_c + a
    for i in range(nx):
        s[2 + i] = s_c + x[i]
    # one evaluation of the route memory for the window ends and the positions x
    route_evaluate_all(S, K, H, Y, Z, s, value, first, second, third, slope)
    c_s[0], c_s[1] = s[0], s[1]
    route_evaluate_all(CS, CK, CH, CY, CZ, c_s, c_value, c_first, c_second, c_third, c_slope)
    width = 2.0 * a
    heading_bar = (second[1] - second[0]) / width
    lateral_bar = (third[1] - third[0]) / width
    path[0] = (first[1] - first[0]) / width
    path[1] = (value[1] - value[0]) / width
    path[2] = (c_first[1] - c_first[0]) / width
    path[3] = (c_value[1] - c_value[0]) / width
    path[4] = (c_slope[1] - c_slope[0]) / width
    for i in range(nx):
        out[0, i] = value[2 + i]
        out[1, i] = slope[2 + i]
        out[2, i] = first[2 + i] - heading_bar
        out[3, i] = second[2 + i] - lateral_bar - x[i] * heading_bar


@njit(cache=True)
def frame_step(
    memory, cant_memory, s_c, half_window, route_x, n_b, curvature, curvature_rate, cant,
    cant_rate, irregularity, irregularity_rate, speed, acceleration, rail_centre_distance,
    body_x, point_x, order, t0, gravity, d_psi_start, scratch, route, path, base, rate, accel,
    scalars,
):  # fmt: skip
    """The compiled part of TrackFrame.start_step, after the TrackInput is checked and the
    route memories extended: ``relative_route`` (the frame's path and the bodies' and
    points' route quantities relative to F, into ``path`` and ``route``), ``prepare_step``
    (the packed base, rate, accel arrays) and the FRAME_SCALARS of the step into
    ``scalars`` (TrackFrame.compiled_arrays), in one call with the expressions of the
    Python forms (TrackFrame._relative_route, _prepare_step, compiled_arrays)."""
    relative_route(memory, cant_memory, s_c, half_window, route_x, scratch, route, path)
    v, a = speed, acceleration
    kappa_c, kappa_rate_c = path[0], v * path[1]
    phi_c, phi_rate_c = path[2], v * path[3]
    phi_acc_c = a * path[3] + v * v * path[4]
    prepare_step(
        curvature, curvature_rate, cant, cant_rate, irregularity, irregularity_rate, v,
        rail_centre_distance, body_x, point_x, order, route[2, :n_b], route[3, :n_b],
        route[2, n_b:], route[3, n_b:], route[0, :n_b], route[0, n_b:], route[1, :n_b],
        route[1, n_b:], a, kappa_c, path[1], phi_c, phi_rate_c, phi_acc_c, base, rate, accel,
    )  # fmt: skip
    scalars[0], scalars[1], scalars[2], scalars[3] = t0, 1.0, v, a
    scalars[4], scalars[5], scalars[6], scalars[7] = kappa_c, kappa_rate_c, phi_c, phi_rate_c
    scalars[8] = gravity
    scalars[9] = base[d_psi_start + 4]  # the car body point (track_frame.CAR_BODY_POINT)
    scalars[10] = rate[d_psi_start + 4]
    scalars[11] = phi_acc_c
