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

#: [m] floor of the distance in the rows of ``angle`` and ``pitch`` (cylindrical linkage).
DISTANCE_EPSILON = 1e-3
#: Floor of cos(roll) in the rows of ``pitch`` and ``yaw`` (Euler singularity at roll = ±π/2).
COS_ROLL_EPSILON = 1e-3

_PI = math.pi
_TWO_PI = 2.0 * math.pi


def _wrap(angle: float) -> float:
    return _PI - (_PI - angle) % _TWO_PI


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


def _check_linkage(linkage: object) -> Linkage:
    if isinstance(linkage, Linkage):
        return linkage
    try:
        return Linkage(linkage)
    except ValueError:
        raise ControllerInputError(
            f"unknown linkage {linkage!r}; valid: {', '.join(k.value for k in Linkage)}",
            argument="linkage",
        ) from None


def _analyse(linkage: Linkage, rotation: np.ndarray, translation: np.ndarray) -> tuple:
    """Shared part of values and Jacobian: (values tuple, cos θ, sin θ, ρ, a, b, c)."""
    px, py, pz = float(translation[0]), float(translation[1]), float(translation[2])
    if linkage is Linkage.CYLINDRICAL:
        distance = math.hypot(px, py)
        theta = math.atan2(py, px)
        ct, st = math.cos(theta), math.sin(theta)
        # R_B_T = R_O_B^T R_O_T with R_O_B = Rz(theta + pi); R_O_B^T = [[-c,-s,0],[s,-c,0],[0,0,1]]
        r = rotation
        m00 = -ct * r[0, 0] - st * r[1, 0]
        m10 = st * r[0, 0] - ct * r[1, 0]
        m20 = r[2, 0]
        m21 = r[2, 1]
        m22 = r[2, 2]
    else:
        distance = 0.0
        theta = 0.0
        ct, st = 1.0, 0.0
        m00, m10, m20 = rotation[0, 0], rotation[1, 0], rotation[2, 0]
        m21, m22 = rotation[2, 1], rotation[2, 2]
    pitch = math.atan2(m10, m00)
    roll = math.atan2(-m20, math.hypot(m00, m10))
    yaw = math.atan2(m21, m22)
    if linkage is Linkage.CYLINDRICAL:
        values = (_wrap(theta), distance, pz, roll, _wrap(pitch), _wrap(yaw))
    else:
        values = (px, py, pz, roll, _wrap(pitch), _wrap(yaw))
    return values, ct, st, distance, pitch, roll


def _jacobian(
    linkage: Linkage, ct: float, st: float, distance: float, pitch: float, roll: float
) -> np.ndarray:
    jac = np.zeros((6, 6))
    ca, sa = math.cos(pitch), math.sin(pitch)
    cb = max(math.cos(roll), COS_ROLL_EPSILON)
    tb = math.sin(roll) / cb
    # Euler-rate inverse for Rz(a) Ry(b) Rx(c), w.r.t. the angular velocity expressed in B:
    #   a' = (ca tb) wx + (sa tb) wy + wz,   b' = -sa wx + ca wy,   c' = (ca/cb) wx + (sa/cb) wy
    if linkage is Linkage.CYLINDRICAL:
        rho = max(distance, DISTANCE_EPSILON)
        # angle' = (-sin th vx + cos th vy) / rho; distance' = cos th vx + sin th vy; height' = vz
        jac[0, 0] = -st / rho
        jac[0, 1] = ct / rho
        jac[1, 0] = ct
        jac[1, 1] = st
        jac[2, 2] = 1.0
        # w_B = R_O_B^T (w - angle' z): x_B = -c wx - s wy, y_B = s wx - c wy, z_B = wz - angle'
        # so (x_B, y_B) = ((-c, -s), (s, -c)) (wx, wy)
        ux0, ux1 = -ct, -st  # row of w_B.x w.r.t. (wx, wy)
        uy0, uy1 = st, -ct  # row of w_B.y w.r.t. (wx, wy)
        # roll
        jac[3, 3] = -sa * ux0 + ca * uy0
        jac[3, 4] = -sa * ux1 + ca * uy1
        # pitch (gets -angle' through w_B.z)
        jac[4, 3] = tb * (ca * ux0 + sa * uy0)
        jac[4, 4] = tb * (ca * ux1 + sa * uy1)
        jac[4, 5] = 1.0
        jac[4, 0] = -jac[0, 0]
        jac[4, 1] = -jac[0, 1]
        # yaw
        jac[5, 3] = (ca * ux0 + sa * uy0) / cb
        jac[5, 4] = (ca * ux1 + sa * uy1) / cb
    else:
        jac[0, 0] = jac[1, 1] = jac[2, 2] = 1.0
        jac[3, 3] = -sa
        jac[3, 4] = ca
        jac[4, 3] = ca * tb
        jac[4, 4] = sa * tb
        jac[4, 5] = 1.0
        jac[5, 3] = ca / cb
        jac[5, 4] = sa / cb
    return jac


def linkage_values(linkage: Linkage, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The six virtual joint values (order ``linkage.axes``) of T at ``R_O_T``, ``p_O_T`` [m].

    Linear axes in [m], angular axes in [rad] wrapped to (−π, π]. See the module docstring for
    the orientation convention.
    """
    linkage = _check_linkage(linkage)
    rotation, translation = _check_pose(rotation, translation)
    return np.array(_analyse(linkage, rotation, translation)[0])


def linkage_jacobian(linkage: Linkage, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """d(values)/d(twist), shape (6, 6); twist = ``[v [m/s], ω [rad/s]]`` of T relative to O in O.

    Regularised near the object's axis and near roll = ±π/2 (see the module docstring).
    """
    linkage = _check_linkage(linkage)
    rotation, translation = _check_pose(rotation, translation)
    _, ct, st, distance, pitch, roll = _analyse(linkage, rotation, translation)
    return _jacobian(linkage, ct, st, distance, pitch, roll)


def linkage_values_and_jacobian(
    linkage: Linkage, rotation: np.ndarray, translation: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`linkage_values` and :func:`linkage_jacobian` in one pass (the control loop's)."""
    linkage = _check_linkage(linkage)
    rotation, translation = _check_pose(rotation, translation)
    values, ct, st, distance, pitch, roll = _analyse(linkage, rotation, translation)
    return np.array(values), _jacobian(linkage, ct, st, distance, pitch, roll)


def _rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _ry(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def _rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def linkage_pose(linkage: Linkage, values: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The inverse of :func:`linkage_values`: ``(R_O_T (3, 3), p_O_T [m] (3,))`` from six values.

    ``values`` in the order of ``linkage.axes`` ([m] and [rad]). A negative ``distance`` is
    rejected. Values with roll outside [−π/2, π/2] describe a valid pose, but
    :func:`linkage_values` returns the equivalent angles with roll inside that interval.
    """
    linkage = _check_linkage(linkage)
    values = as_vector("values", values, 6)
    if not np.isfinite(values).all():
        raise ControllerInputError(f"values must be finite, got {values.tolist()}")
    if linkage is Linkage.CYLINDRICAL:
        angle, distance, height, roll, pitch, yaw = (float(v) for v in values)
        if distance < 0:
            raise ControllerInputError(f"distance must be >= 0 [m], got {distance}")
        translation = np.array([distance * math.cos(angle), distance * math.sin(angle), height])
        rotation_object_b = _rz(angle + math.pi)
    else:
        x, y, z, roll, pitch, yaw = (float(v) for v in values)
        translation = np.array([x, y, z])
        rotation_object_b = np.eye(3)
    rotation = rotation_object_b @ _rz(pitch) @ _ry(roll) @ _rx(yaw)
    return rotation, translation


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
