"""Unilateral point-to-plane contacts with stick-slip friction (SPEC 2.3, [2.3], [2.4]).

A contact is a point P fixed in body i against a plane (point C, normal n pointing
from the plane's body j towards body i) fixed in body j. Penetration
Delta = -(P - C) . n; normal force [2.3]

    FN = max(0, Kc Delta + Cc dDelta/dt) if Delta > 0 else 0     (no adhesion),

acting on i along +n at P and on j along -n at P. Friction: see friction.py; the
stretch lives in the plane's tangent basis (t1, t2) so it turns with body j.
Clearances are part of the geometry: the plane is offset by the gap.

Every array holds all contacts of a model (wedges, centre plates, side bearings,
adapters), so one call evaluates them all.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import cross3, point_kinematics
from .friction import stick_slip_update


@dataclass(frozen=True)
class ContactPairParameters:
    """One row of SPEC Table 2.3 plus the stick element (SI units)."""

    stiffness: float  # Kc, N/m
    damping: float  # Cc, N s/m
    mu_static: float
    mu_kinetic: float
    stribeck_exponent: float
    stribeck_velocity: float  # m/s; 0: no Stribeck transition
    stick_stiffness: float  # kt, N/m
    stick_damping: float  # ct, N s/m


class ContactParameterError(ValueError):
    """A contact parameter is invalid (names the parameter)."""


def validate_pair(name: str, pair: ContactPairParameters) -> None:
    for field_name in ("stiffness", "stick_stiffness"):
        value = getattr(pair, field_name)
        if not (np.isfinite(value) and value > 0):
            raise ContactParameterError(f"contact pair '{name}': {field_name} must be > 0")
    for field_name in ("damping", "stick_damping", "stribeck_velocity", "mu_kinetic"):
        value = getattr(pair, field_name)
        if not (np.isfinite(value) and value >= 0):
            raise ContactParameterError(f"contact pair '{name}': {field_name} must be >= 0")
    if not (pair.mu_static >= pair.mu_kinetic):
        raise ContactParameterError(
            f"contact pair '{name}': mu_static ({pair.mu_static}) must be >= mu_kinetic "
            f"({pair.mu_kinetic})"
        )
    if not (np.isfinite(pair.stribeck_exponent) and pair.stribeck_exponent > 0):
        raise ContactParameterError(f"contact pair '{name}': stribeck_exponent must be > 0")


class ContactSet:
    """Arrays of point-plane contacts plus their friction state (stretch, slip flag)."""

    def __init__(self):
        self._rows: list[dict] = []
        self.groups: dict[str, np.ndarray] = {}
        #: bumped by every method that changes the element arrays (geometry, parameters,
        #: friction/damping switches): whoever keeps copies of them (the multi-rate split's
        #: arrays, MultibodySystem.multirate_arrays) makes them again when it moved. Code
        #: that writes the arrays directly after the first step must call ``changed()``.
        self.version = 0

    def changed(self) -> None:
        """The element arrays were written directly: copies of them are out of date."""
        self.version += 1

    # ---- assembly (setup time) -----------------------------------------------------
    def add(
        self,
        group: str,
        point_body: int,
        point_local,
        plane_body: int,
        plane_local,
        normal_local,
        pair: ContactPairParameters,
        label: str = "",
        rest_gap: float | None = None,
    ) -> None:
        """``rest_gap``: the gap (m) this contact must have at the rest state rather than
        in the free state (``reference_rest_gaps``); None: the free-state geometry holds."""
        normal = np.asarray(normal_local, float)
        normal = normal / np.linalg.norm(normal)
        helper = np.array([0.0, 0.0, 1.0]) if abs(normal[2]) < 0.9 else np.array([1.0, 0, 0])
        tangent1 = cross3(helper, normal)
        tangent1 /= np.linalg.norm(tangent1)
        tangent2 = cross3(normal, tangent1)
        self._rows.append(
            dict(
                group=group,
                label=label,
                point_body=point_body,
                point_local=np.asarray(point_local, float),
                plane_body=plane_body,
                plane_local=np.asarray(plane_local, float),
                normal=normal,
                tangent1=tangent1,
                tangent2=tangent2,
                pair=pair,
                rest_gap=np.nan if rest_gap is None else float(rest_gap),
            )
        )

    def finalize(self) -> None:
        rows = self._rows
        self.count = len(rows)
        self.labels = [r["label"] for r in rows]
        self.group_of = np.array([r["group"] for r in rows]) if rows else np.array([], str)
        self.point_body = np.array([r["point_body"] for r in rows], dtype=int)
        self.plane_body = np.array([r["plane_body"] for r in rows], dtype=int)
        self.point_local = np.array([r["point_local"] for r in rows]).reshape(-1, 3)
        self.plane_local = np.array([r["plane_local"] for r in rows]).reshape(-1, 3)
        self.normal_local = np.array([r["normal"] for r in rows]).reshape(-1, 3)
        self.tangent_local = np.array([[r["tangent1"], r["tangent2"]] for r in rows]).reshape(
            -1, 2, 3
        )
        pairs = [r["pair"] for r in rows]
        for name in (
            "stiffness",
            "damping",
            "mu_static",
            "mu_kinetic",
            "stribeck_exponent",
            "stribeck_velocity",
            "stick_stiffness",
            "stick_damping",
        ):
            setattr(self, name, np.array([getattr(p, name) for p in pairs], float))
        self.rest_gap = np.array([r["rest_gap"] for r in rows], float)
        self.friction_enabled = np.ones(self.count, dtype=bool)
        self.damping_enabled = np.ones(self.count, dtype=bool)
        self.groups = {g: np.flatnonzero(self.group_of == g) for g in dict.fromkeys(self.group_of)}
        self.stretch = np.zeros((self.count, 2))
        self.slipping = np.zeros(self.count, dtype=bool)
        self.changed()

    def shift_body_origin(self, body: int, shift: np.ndarray) -> None:
        """Re-express local points of ``body`` after its centre moved by ``shift``."""
        self.point_local[self.point_body == body] -= shift
        self.plane_local[self.plane_body == body] -= shift
        self.changed()

    def reference_rest_gaps(self, penetration: np.ndarray) -> np.ndarray:
        """Move the plane of every contact with a ``rest_gap`` along its normal so that its
        gap (-penetration, given for the rest state) becomes ``rest_gap``; in place, so
        compiled kernels holding these arrays see it. Returns the shifts (m)."""
        shift = np.where(np.isnan(self.rest_gap), 0.0, -penetration - self.rest_gap)
        shift = np.nan_to_num(shift)
        self.plane_local += shift[:, None] * self.normal_local
        self.changed()
        return shift

    def set_friction(self, enabled: bool, groups: list[str] | None = None) -> None:
        mask = self._mask(groups)
        self.friction_enabled[mask] = enabled
        self.changed()

    def set_damping(self, enabled: bool, groups: list[str] | None = None) -> None:
        mask = self._mask(groups)
        self.damping_enabled[mask] = enabled
        self.changed()

    def _mask(self, groups):
        if groups is None:
            return np.ones(self.count, dtype=bool)
        unknown = [g for g in groups if not any(str(k).startswith(g) for k in self.groups)]
        if unknown:
            raise ContactParameterError(
                f"unknown contact groups {unknown}; have {list(self.groups)}"
            )
        return np.array(
            [any(str(gr).startswith(g) for g in groups) for gr in self.group_of], dtype=bool
        )

    def reset_friction_state(self) -> None:
        self.stretch[:] = 0.0
        self.slipping[:] = False

    # ---- evaluation (hot path) -----------------------------------------------------
    def evaluate(self, position, rotation, velocity, omega_world, dt, stretch, slipping):
        """All contact forces for the given kinematic state and friction state.

        Returns a dict: point (n,3), force (n,3) on the point body (the plane body gets
        -force at the same point), normal_force (n,), penetration (n,), friction (n,2),
        new_stretch, new_slipping, energy (elastic, normal + stick).
        """
        _, point, point_velocity = point_kinematics(
            position, rotation, velocity, omega_world, self.point_body, self.point_local
        )
        rot_plane = rotation[self.plane_body]
        plane_point = position[self.plane_body] + np.einsum(
            "nij,nj->ni", rot_plane, self.plane_local
        )
        normal = np.einsum("nij,nj->ni", rot_plane, self.normal_local)
        tangents = np.einsum("nij,nkj->nki", rot_plane, self.tangent_local)
        plane_velocity = velocity[self.plane_body] + cross3(
            omega_world[self.plane_body], point - position[self.plane_body]
        )
        relative_velocity = point_velocity - plane_velocity
        penetration = -np.einsum("ni,ni->n", point - plane_point, normal)
        penetration_rate = -np.einsum("ni,ni->n", relative_velocity, normal)
        in_contact = penetration > 0.0
        damping = np.where(self.damping_enabled, self.damping, 0.0)
        normal_force = np.where(
            in_contact,
            np.maximum(self.stiffness * penetration + damping * penetration_rate, 0.0),
            0.0,
        )
        slip_velocity = np.einsum("nki,ni->nk", tangents, relative_velocity)
        stick_damping = np.where(self.damping_enabled, self.stick_damping, 0.0)
        friction, new_stretch, new_slipping = stick_slip_update(
            stretch,
            slipping,
            slip_velocity,
            normal_force,
            dt,
            self.stick_stiffness,
            stick_damping,
            self.mu_static,
            self.mu_kinetic,
            self.stribeck_velocity,
            self.stribeck_exponent,
            self.friction_enabled,
        )
        force = normal_force[:, None] * normal - np.einsum("nk,nki->ni", friction, tangents)
        energy = 0.5 * np.sum(self.stiffness * np.where(in_contact, penetration, 0.0) ** 2)
        energy += 0.5 * np.sum(self.stick_stiffness * np.einsum("ni,ni->n", stretch, stretch))
        return dict(
            point=point,
            force=force,
            normal_force=normal_force,
            penetration=penetration,
            friction=friction,
            new_stretch=new_stretch,
            new_slipping=new_slipping,
            energy=energy,
            slip_velocity=slip_velocity,
        )
