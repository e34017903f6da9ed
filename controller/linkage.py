"""The virtual linkage's joint values and their Jacobian (SPEC §5), analytic.

Given the pose of the tool frame T in the object frame O — ``rotation`` = ``R_O_T`` (3, 3) and
``translation`` = ``p_O_T`` [m] (3,) — :func:`linkage_values` returns the six virtual joint
values in the order of ``Linkage.axes``, and :func:`linkage_jacobian` their derivative with
respect to the tool's **twist relative to O, expressed in O**: ``[v (3) [m/s], ω (3) [rad/s]]``
with ``ṗ_O_T = v`` and ``Ṙ_O_T = [ω]× R_O_T``.

Position axes
    * cylindrical: ``angle = atan2(p_y, p_x)`` [rad], ``distance = hypot(p_x, p_y)`` [m],
      ``height = p_z`` [m];
    * cartesian: ``x, y, z`` = ``p_O_T`` [m].

Orientation convention (the knowledge base's rules are written against it)
    A reference frame B is defined: for the cylindrical linkage, B is O rotated about its z axis
    by ``angle + π``, so that B's x axis points horizontally from the tool *towards the object's
    axis*, and B's z axis is O's z axis; for the cartesian linkage, B = O. Then::

        R_O_T = R_O_B · Rz(pitch) · Ry(roll) · Rx(yaw)

    * ``pitch`` [rad] is the heading about the object's (vertical) z axis; 0 = the tool's x
      axis points at the object's axis;
    * ``roll`` [rad] tilts the tool's pointing (x) axis; positive roll tilts it downwards;
    * ``yaw`` [rad] turns the tool about its own pointing axis.

    roll = yaw = 0 means the tool's x–y plane (the spatula blade) is horizontal. The paper's
    rules read: point towards = pitch 0 ± 0.2; keep horizontal = roll 0 ± 0.05 and yaw 0 ± 0.05;
    flip = roll 0 ± 0.15 and yaw 0.6π ± 0.1.

    The Z-Y-X order puts the Euler singularity at roll = ±π/2 (the tool pointing straight up or
    down), which no rule approaches; a flip turns the *last* angle (yaw) and never comes near
    it. See ``docs/controller.md`` for the comparison with the paper's RPY order.

All angles are wrapped to (−π, π]; roll lies in [−π/2, π/2].

Regularisation
    On the object's axis (distance → 0) ``angle`` and the B frame are undefined and the rows of
    ``angle`` and ``pitch`` grow like 1/distance. Those rows use ``max(distance, ε)`` with
    ``ε = DISTANCE_EPSILON`` = 1e-3 m, so the Jacobian stays bounded. Likewise the rows of
    ``pitch`` and ``yaw`` grow like 1/cos(roll); ``cos(roll)`` is floored at
    ``COS_ROLL_EPSILON`` = 1e-3.
"""

from __future__ import annotations

import math

import numpy as np
from symbolink.core import Linkage

from .angles import ControllerInputError, as_vector
from .linkages import COS_ROLL_EPSILON, DISTANCE_EPSILON, KERNELS, LinkageKernel, kernel

__all__ = [
    "COS_ROLL_EPSILON",
    "DISTANCE_EPSILON",
    "KERNELS",
    "linkage_forces",
    "linkage_jacobian",
    "linkage_pose",
    "linkage_values",
    "linkage_values_and_jacobian",
]

_PI = math.pi


def _check_pose(rotation: object, translation: object) -> tuple[np.ndarray, np.ndarray]:
    rotation = np.asarray(rotation, dtype=float)
    translation = np.asarray(translation, dtype=float)
    if rotation.shape != (3, 3):
        raise ControllerInputError(
            f"rotation (R_O_T) must have shape (3, 3), got {rotation.shape}",
            argument="rotation",
        )
    if translation.shape != (3,):
        raise ControllerInputError(
            f"translation (p_O_T) [m] must have shape (3,), got {translation.shape}",
            argument="translation",
        )
    return rotation, translation


def _kernel(linkage: object) -> LinkageKernel:
    return kernel(linkage)  # an unknown kind, or one without a kernel, is an error


def _terms(linkage: object, rotation: np.ndarray, translation: np.ndarray) -> tuple[float, ...]:
    (r00, _, _), (r10, _, _), (r20, r21, r22) = rotation.tolist()
    px, py, pz = translation.tolist()
    return _kernel(linkage).pose_terms(r00, r10, r20, r21, r22, px, py, pz)


def _jacobian(linkage: object, terms: tuple[float, ...]) -> np.ndarray:
    jac = np.zeros(36)
    jac[list(_kernel(linkage).entries)] = terms[6:]
    return jac.reshape(6, 6)


def linkage_values(linkage: Linkage, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The six virtual joint values (order ``linkage.axes``) of T at ``R_O_T``, ``p_O_T`` [m].

    Linear axes in [m], angular axes in [rad] wrapped to (−π, π]. See the module docstring for
    the orientation convention.
    """
    rotation, translation = _check_pose(rotation, translation)
    return np.array(_terms(linkage, rotation, translation)[:6])


def linkage_jacobian(linkage: Linkage, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """d(values)/d(twist), shape (6, 6); twist = ``[v [m/s], ω [rad/s]]`` of T relative to O in O.

    Regularised near the object's axis and near roll = ±π/2 (see the module docstring).
    """
    rotation, translation = _check_pose(rotation, translation)
    return _jacobian(linkage, _terms(linkage, rotation, translation))


def linkage_values_and_jacobian(
    linkage: Linkage, rotation: np.ndarray, translation: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`linkage_values` and :func:`linkage_jacobian` in one pass (the control loop's)."""
    rotation, translation = _check_pose(rotation, translation)
    terms = _terms(linkage, rotation, translation)
    return np.array(terms[:6]), _jacobian(linkage, terms)


def linkage_pose(linkage: Linkage, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of :func:`linkage_values`: ``(R_O_T (3, 3), p_O_T [m] (3,))`` from six values.

    ``values`` in the order of ``linkage.axes`` ([m] and [rad]). A negative ``distance`` is
    rejected. Values with roll outside [−π/2, π/2] describe a valid pose, but
    :func:`linkage_values` returns the equivalent angles with roll inside that interval.
    """
    found = _kernel(linkage)
    values = as_vector("values", values, 6)
    if not np.isfinite(values).all():
        raise ControllerInputError(f"values must be finite, got {values.tolist()}")
    if "distance" in found.linkage.axes:
        distance = float(values[found.linkage.axes.index("distance")])
        if distance < 0:
            raise ControllerInputError(f"distance must be >= 0 [m], got {distance}")
    return found.pose(tuple(float(v) for v in values))


def linkage_forces(
    linkage: Linkage, rotation: np.ndarray, translation: np.ndarray, wrench: np.ndarray
) -> np.ndarray:
    """Generalised forces on the six virtual joints from a ``wrench`` = ``[f [N], τ [N m]]``.

    ``wrench`` is expressed in O, with the torque taken about the tool frame's origin — the dual
    of the twist of :func:`linkage_jacobian` (power = f·v + τ·ω). Returns ``φ`` (6,) with
    ``φ · ẏ = wrench · twist``, i.e. ``φ = J⁻ᵀ wrench`` ([N] on linear, [N m] on angular axes).
    Pass the wrench the tool *exerts on* its environment to get the forces of Eq. 3 in the
    sense of :func:`symbolink.controller.task.force_offset` (positive = pushing along the axis).
    """
    jac = linkage_jacobian(linkage, rotation, translation)
    wrench = as_vector("wrench", wrench, 6)
    return np.linalg.solve(jac.T, wrench)
