"""Static equilibrium: preload the springs, settle to rest, start every run from it.

With friction the rest state is not unique; we take the frictionless equilibrium
(every tangential force zero), which is admissible with friction (0 <= mu FN), and
carry zero stick stretch from it. It is found by damped Newton iteration on the
positions of the free bodies with u = 0: Q(q) = 0 (gravity + springs with their preload
+ normal contact forces). The Jacobian is by central differences; its null space
(rigid shifts inside clearances, which friction-free statics cannot fix) is handled by
the minimum-norm least-squares step, so those coordinates stay at their free-state value.
Singular values below 1e-8 of the largest count as null: the central differences leave
round-off of that order in the null directions (e.g. a bogie's yaw on its frictionless
centre plate), which a finer cut-off lets into the step (1.6e-8 rad of bogie yaw with the
whole-plate Kc at 1e-10); the softest physical direction is many orders above the cut-off.

``held_dof`` (boolean mask over q) holds chosen coordinates of free bodies at their value
in ``q0`` (displacement control, e.g. the roll rig's car-body roll angle): their residual
rows are dropped, so the result is the rest state under the reaction those coordinates
need. Displacement control follows a snap-through (the car body tipping over the centre
plate's edge onto a side bearing) that load control cannot pass.
"""

from __future__ import annotations

import numpy as np

from .system import Kinematics, MultibodySystem

#: singular values of the Jacobian below this fraction of the largest one are null
NULL_SINGULAR_VALUE_RATIO = 1e-8


class StaticEquilibriumError(RuntimeError):
    """Newton iteration did not converge."""


def static_residual(
    system: MultibodySystem, q: np.ndarray, dof: np.ndarray | None = None
) -> np.ndarray:
    """Generalized forces at rest on the free coordinates (or on the mask ``dof``)."""
    u = np.zeros_like(q)
    wrench, _, _, _ = system.evaluate(
        0.0,
        q,
        u,
        0.0,
        np.zeros_like(system.contacts.stretch),
        np.zeros_like(system.contacts.slipping),
    )
    if dof is None:
        return wrench[system.free].reshape(-1)
    return wrench.reshape(-1)[dof]


def static_equilibrium(
    system: MultibodySystem,
    q0: np.ndarray | None = None,
    tolerance: float = 1e-6,
    max_iterations: int = 60,
    step: float = 1e-7,
    held_dof: np.ndarray | None = None,
) -> np.ndarray:
    """Positions q at rest. ``tolerance`` is relative to the heaviest body weight."""
    q = np.zeros(system.bodies.dof) if q0 is None else np.array(q0, float)
    system.hold_prescribed_at(q)
    saved = system.contacts.friction_enabled.copy()
    system.contacts.friction_enabled[:] = False
    system.contacts.changed()
    free = system.free_dof.copy()
    if held_dof is not None:
        free &= ~np.asarray(held_dof, dtype=bool)
    scale = float(np.max(system.bodies.mass) * system.gravity)
    try:
        residual = static_residual(system, q, free)
        for _ in range(max_iterations):
            norm = np.max(np.abs(residual))
            if norm < tolerance * scale:
                return q
            jac = np.empty((residual.size, int(free.sum())))
            for k, j in enumerate(np.flatnonzero(free)):
                qp, qm = q.copy(), q.copy()
                qp[j] += step
                qm[j] -= step
                jac[:, k] = (
                    static_residual(system, qp, free) - static_residual(system, qm, free)
                ) / (2 * step)
            delta = np.linalg.lstsq(jac, -residual, rcond=NULL_SINGULAR_VALUE_RATIO)[0]
            alpha = 1.0
            while alpha > 1e-4:
                trial = q.copy()
                trial[free] += alpha * delta
                trial_residual = static_residual(system, trial, free)
                if np.max(np.abs(trial_residual)) < norm:
                    break
                alpha *= 0.5
            q, residual = trial, trial_residual
        raise StaticEquilibriumError(
            f"static equilibrium not reached in {max_iterations} iterations "
            f"(max residual {np.max(np.abs(residual)):.3e} N)"
        )
    finally:
        system.contacts.friction_enabled[:] = saved
        system.contacts.changed()
        system.contacts.reset_friction_state()


def rest_state(system: MultibodySystem, q0: np.ndarray | None = None) -> np.ndarray:
    """Static equilibrium with the rest-referenced gaps set (``ContactSet.rest_gap``).

    SPEC 2.4's side-bearing gap (4 mm) is the gap of the car at rest; the free-state
    geometry would leave it reduced by the centre plate's static compression (W / Kc,
    2.6 mm loaded with the plate's 135 MN/m). So: equilibrium, then each such contact's
    plane moved along its normal to the specified gap, then equilibrium again (unchanged
    when those contacts are open at rest, as the side bearings are).
    """
    q = static_equilibrium(system, q0)
    if np.all(np.isnan(system.contacts.rest_gap)):
        return q
    kin = Kinematics(system, q, np.zeros_like(q))
    result = system.contacts.evaluate(
        kin.position,
        kin.rotation,
        kin.velocity,
        kin.omega_world,
        0.0,
        np.zeros_like(system.contacts.stretch),
        np.zeros_like(system.contacts.slipping),
    )
    system.contacts.reference_rest_gaps(result["penetration"])
    system.forget_evaluation()
    return static_equilibrium(system, q)
