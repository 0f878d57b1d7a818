"""Secondary suspension spring groups: full 6x6 stiffness with preload (SPEC 2.2).

Stiffness of one group [2.1], symmetric form (SPEC 2.2 notes the printed matrix has
transposed coupling terms):

    K = [[kxx, 0, 0, 0, kxx H/2, 0], [0, kyy, 0, -kyy H/2, 0, 0], [0, 0, kzz, 0, 0, 0],
         [0, -kyy H/2, 0, ktheta, 0, 0], [kxx H/2, 0, 0, 0, kbeta, 0], [0, 0, 0, 0, 0, kpsi]]

The sign pattern is that of a shear centre at mid-height H/2 *above* the point where
the relative displacement is measured, so the group's reference point is its lower
seat (spring base); the relative motion is that of the upper body's point coincident
with the base in the free state, expressed in the lower body's frame.

Coil formulas [2.2] for one spring: kzz = G d^4 / (64 n R^3), kpsi = E d^4 / (128 n R),
kxx = kyy = 1 / (1/(2(1+nu) kzz) + H^2 (2+nu) / (24 kpsi)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..kinematics import point_kinematics


class SpringParameterError(ValueError):
    """A spring parameter is invalid (names the parameter)."""


@dataclass(frozen=True)
class CoilDesign:
    wire_diameter: float  # d, m
    mean_coil_radius: float  # R, m
    active_coils: float  # n


def coil_vertical_rate(coil: CoilDesign, shear_modulus: float) -> float:
    """kzz = G d^4 / (64 n R^3)  [2.2]."""
    d, r, n = coil.wire_diameter, coil.mean_coil_radius, coil.active_coils
    return shear_modulus * d**4 / (64.0 * n * r**3)


def coil_torsion_rate(coil: CoilDesign, youngs_modulus: float) -> float:
    """kpsi = E d^4 / (128 n R)  [2.2] (also used as the bending rate of one coil)."""
    d, r, n = coil.wire_diameter, coil.mean_coil_radius, coil.active_coils
    return youngs_modulus * d**4 / (128.0 * n * r)


def coil_shear_rate(vertical_rate: float, torsion_rate: float, height: float, poisson: float):
    """kxx = kyy = 1 / (1/(2(1+nu) kzz) + H^2 (2+nu)/(24 kpsi))  [2.2]."""
    return 1.0 / (
        1.0 / (2.0 * (1.0 + poisson) * vertical_rate)
        + height**2 * (2.0 + poisson) / (24.0 * torsion_rate)
    )


def spring_group_stiffness(
    kxx: float, kyy: float, kzz: float, ktheta: float, kbeta: float, kpsi: float, height: float
) -> np.ndarray:
    """The symmetric 6x6 K of [2.1]; raises if it is not positive definite."""
    for name, value in (
        ("kxx", kxx),
        ("kyy", kyy),
        ("kzz", kzz),
        ("ktheta", ktheta),
        ("kbeta", kbeta),
        ("kpsi", kpsi),
        ("height", height),
    ):
        if not (np.isfinite(value) and value > 0):
            raise SpringParameterError(f"spring group '{name}' must be > 0, got {value}")
    half = 0.5 * height
    k = np.diag([kxx, kyy, kzz, ktheta, kbeta, kpsi]).astype(float)
    k[0, 4] = k[4, 0] = kxx * half
    k[1, 3] = k[3, 1] = -kyy * half
    if np.linalg.eigvalsh(k).min() <= 0:
        raise SpringParameterError(
            "spring group stiffness is not positive definite: need ktheta > kyy H^2/4 and "
            f"kbeta > kxx H^2/4 (ktheta={ktheta}, kbeta={kbeta}, kxx={kxx}, H={height})"
        )
    return k


def small_rotation_vector(relative_rotation: np.ndarray) -> np.ndarray:
    """Rotation vector of R_rel for small angles: vee((R - R^T)/2)."""
    r = relative_rotation
    return 0.5 * np.stack(
        [r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], axis=1
    )


class SpringGroups:
    """All spring groups of a model; group g acts between lower[g] and upper[g].

    ``base_local_lower/upper`` are the base point in each body's frame; ``stiffness``
    (n, 6, 6); ``preload_compression`` (n,): extra free length (m), i.e. the vertical
    compression at the free-state geometry (SPEC 2.2 variant: +10 mm wedge springs).
    """

    def __init__(
        self,
        names,
        lower,
        upper,
        base_local_lower,
        base_local_upper,
        stiffness,
        preload_compression,
    ):
        self.names = list(names)
        self.lower = np.asarray(lower, dtype=int)
        self.upper = np.asarray(upper, dtype=int)
        self.base_local_lower = np.asarray(base_local_lower, float).reshape(-1, 3)
        self.base_local_upper = np.asarray(base_local_upper, float).reshape(-1, 3)
        self.stiffness = np.asarray(stiffness, float).reshape(-1, 6, 6)
        self.preload_compression = np.asarray(preload_compression, float).reshape(-1)
        self.count = len(self.names)
        # Free deflection d0: K (d - d0) is the elastic wrench; the free (unloaded) upper
        # seat sits `preload` above the free-state geometry, d0 = (0, 0, +preload).
        self.free_deflection = np.zeros((self.count, 6))
        self.free_deflection[:, 2] = self.preload_compression
        #: bumped when the arrays change (ContactSet.version); direct writers call changed()
        self.version = 0

    def changed(self) -> None:
        """The arrays were written directly: copies of them are out of date."""
        self.version += 1

    def deflection(self, position, rotation, velocity, omega_world):
        """Relative displacement d (n, 6) in the lower body's frame, and the base points."""
        _, p_low, _ = point_kinematics(
            position, rotation, velocity, omega_world, self.lower, self.base_local_lower
        )
        _, p_up, _ = point_kinematics(
            position, rotation, velocity, omega_world, self.upper, self.base_local_upper
        )
        rot_low = rotation[self.lower]
        d = np.empty((self.count, 6))
        d[:, :3] = np.einsum("nji,nj->ni", rot_low, p_up - p_low)
        rel = np.einsum("nji,njk->nik", rot_low, rotation[self.upper])
        d[:, 3:] = small_rotation_vector(rel)
        return d, p_up

    def evaluate(self, position, rotation, velocity, omega_world):
        """Forces and moments (world) on the upper bodies; the lower get the opposite.

        Returns (point, force_on_upper, moment_on_upper, wrench_local, energy). The force
        acts at the upper body's base point on both bodies (this makes the translational
        part exactly conservative; see docs/vehicle.md).
        """
        d, p_up = self.deflection(position, rotation, velocity, omega_world)
        strain = d - self.free_deflection
        wrench_local = np.einsum("nij,nj->ni", self.stiffness, strain)
        rot_low = rotation[self.lower]
        force = -np.einsum("nij,nj->ni", rot_low, wrench_local[:, :3])
        moment = -np.einsum("nij,nj->ni", rot_low, wrench_local[:, 3:])
        energy = 0.5 * np.einsum("ni,ni->", strain, wrench_local)
        return p_up, force, moment, wrench_local, energy
