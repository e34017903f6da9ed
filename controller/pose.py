"""Rigid transforms of the scene: a rotation and a translation [m], from a quaternion or RPY.

Poses are a position and either a unit quaternion ``[x, y, z, w]`` or ``rpy`` (roll about x,
pitch about y, yaw about z, applied as ``Rz(yaw) Ry(pitch) Rx(roll)``). A quaternion whose norm
differs from 1 by more than :data:`QUATERNION_TOLERANCE` is an error, never silently normalised.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .errors import SceneError

#: How far a quaternion's norm may be from 1 (rounding in a hand-written file) before it is an
#: error. Within it the quaternion is used as the rotation it denotes (norm 1 after rounding).
QUATERNION_TOLERANCE = 1e-4

#: Largest coordinate [m] a scene may give (a kitchen is not a light year wide); larger numbers
#: overflow when composed and are refused with the field's name.
MAX_COORDINATE = 1e4


class Pose(NamedTuple):
    """A rigid transform: ``rotation`` (3, 3) and ``translation`` (3,) [m].

    ``Pose(R, p)`` maps coordinates in the child frame to the parent frame: ``x_parent = R x + p``.
    Unpacks as ``R, p = pose``.
    """

    rotation: np.ndarray
    translation: np.ndarray

    @classmethod
    def identity(cls) -> Pose:
        return cls(frozen_array(np.eye(3)), frozen_array(np.zeros(3)))

    @classmethod
    def of(cls, rotation: object, translation: object) -> Pose:
        """A checked pose: ``rotation`` must be a proper rotation matrix (to 1e-6)."""
        rotation = np.asarray(rotation, dtype=float)
        translation = np.asarray(translation, dtype=float)
        if rotation.shape != (3, 3) or translation.shape != (3,):
            raise SceneError(
                f"a pose needs a (3, 3) rotation and a (3,) translation [m], got shapes "
                f"{rotation.shape} and {translation.shape}"
            )
        if not (np.isfinite(rotation).all() and np.isfinite(translation).all()):
            raise SceneError("a pose must be finite (no NaN or inf)")
        error = np.abs(rotation.T @ rotation - np.eye(3)).max()
        if error > 1e-6 or np.linalg.det(rotation) < 0:
            raise SceneError(
                f"not a rotation matrix (|RᵀR − I| = {error:.3g}, det = "
                f"{np.linalg.det(rotation):.3g})"
            )
        return cls(frozen_array(rotation), frozen_array(translation))

    @classmethod
    def from_quaternion(
        cls, position: Sequence[float], quaternion: Sequence[float], what: str = "pose"
    ) -> Pose:
        """From ``position`` [m] and a unit quaternion ``[x, y, z, w]`` (``what`` names it).

        A quaternion whose norm is off by more than :data:`QUATERNION_TOLERANCE` is an error.
        """
        q = np.asarray(quaternion, dtype=float)
        if q.shape != (4,) or not np.isfinite(q).all() or np.abs(q).max() > 2.0:
            raise SceneError(
                f"{what}: a unit quaternion is four finite numbers [x, y, z, w] of magnitude at "
                f"most 1, got {q.tolist() if q.ndim == 1 else q}",
                what=what,
            )
        norm = float(np.linalg.norm(q))
        if abs(norm - 1.0) > QUATERNION_TOLERANCE:
            raise SceneError(
                f"{what}: quaternion {q.tolist()} is not normalised (norm {norm:.6g}); "
                f"give a unit quaternion [x, y, z, w] (|norm − 1| <= {QUATERNION_TOLERANCE})",
                what=what,
                norm=norm,
            )
        x, y, z, w = q / norm
        rotation = np.array(
            [
                [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
            ]
        )
        return cls(frozen_array(rotation), frozen_array(checked_position(position, what)))

    @classmethod
    def from_rpy(cls, position: Sequence[float], rpy: Sequence[float], what: str = "pose") -> Pose:
        """From ``position`` [m] and ``rpy`` [rad]: ``R = Rz(yaw) Ry(pitch) Rx(roll)``.

        The URDF convention, the same as Pinocchio's ``pinocchio.rpy.rpyToMatrix`` (equal to
        1e-15, tests/controller/test_rpy_pinocchio.py). Kept rather than calling it: its
        products round differently in the last bit, which would move every documented figure
        of an execution (docs/service.md) and could tip a borderline trial of the evaluation,
        for no gain in accuracy; and scene files are read without loading Pinocchio.
        """
        angles = np.asarray(rpy, dtype=float)
        if angles.shape != (3,) or not np.isfinite(angles).all():
            raise SceneError(f"{what}: rpy is three finite angles [rad], got {angles}")
        roll, pitch, yaw = (float(a) for a in angles)
        cr, sr = math.cos(roll), math.sin(roll)
        cp, sp = math.cos(pitch), math.sin(pitch)
        cy, sy = math.cos(yaw), math.sin(yaw)
        rotation = np.array(
            [
                [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                [-sp, cp * sr, cp * cr],
            ]
        )
        return cls(frozen_array(rotation), frozen_array(checked_position(position, what)))

    def compose(self, other: Pose | tuple[np.ndarray, np.ndarray]) -> Pose:
        """``self ∘ other``: ``other`` (a pose or ``(R, p)``) is given in ``self``'s child frame."""
        rotation, translation = other
        return Pose(
            frozen_array(self.rotation @ rotation),
            frozen_array(self.rotation @ translation + self.translation),
        )

    def inverse(self) -> Pose:
        rotation_t = self.rotation.T
        return Pose(frozen_array(rotation_t), frozen_array(-rotation_t @ self.translation))

    def quaternion(self) -> np.ndarray:
        """The rotation as a unit quaternion ``[x, y, z, w]`` with ``w >= 0``."""
        r = self.rotation
        trace = np.trace(r)
        if trace > 0:
            s = 2.0 * math.sqrt(trace + 1.0)
            q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, s / 4]
        else:
            i = int(np.argmax(np.diag(r)))
            j, k = (i + 1) % 3, (i + 2) % 3
            s = 2.0 * math.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
            q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
            q[i] = s / 4
            q[j] = (r[j, i] + r[i, j]) / s
            q[k] = (r[k, i] + r[i, k]) / s
        quat = np.array(q)
        quat /= np.linalg.norm(quat)
        return -quat if quat[3] < 0 else quat


def frozen_array(array: np.ndarray) -> np.ndarray:
    """``array`` as a read-only float array (a copy)."""
    array = np.array(array, dtype=float)
    array.setflags(write=False)
    return array


def checked_position(position: Sequence[float], what: str) -> np.ndarray:
    """Three finite coordinates [m] within ±:data:`MAX_COORDINATE`; a :class:`SceneError`
    naming ``what`` otherwise."""
    p = np.asarray(position, dtype=float)
    if p.shape != (3,) or not np.isfinite(p).all() or np.abs(p).max() > MAX_COORDINATE:
        raise SceneError(
            f"{what}: a position is three finite numbers [m] within ±{MAX_COORDINATE:g}, got "
            f"{p.tolist() if p.ndim == 1 else p}",
            what=what,
        )
    return p
