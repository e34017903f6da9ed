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


# Flat indices (row * 6 + column) of the nonzero entries of the 6x6 linkage Jacobian, in the
# order in which :func:`pose_terms` returns them after the six values.
JACOBIAN_ENTRIES = {
    Linkage.CYLINDRICAL: (0, 1, 6, 7, 14, 21, 22, 24, 25, 27, 28, 29, 33, 34),
    Linkage.CARTESIAN: (0, 7, 14, 21, 22, 27, 28, 29, 33, 34),
}


def pose_terms(
    cylindrical: bool,
    r00: float,
    r10: float,
    r20: float,
    r21: float,
    r22: float,
    px: float,
    py: float,
    pz: float,
) -> tuple[float, ...]:
    """The six values and the nonzero Jacobian entries of one chain, from plain floats.

    ``r..`` are the entries of ``R_O_T`` it depends on, ``px, py, pz`` = ``p_O_T`` [m]. Returns
    the six values (order ``Linkage.axes``) followed by the Jacobian entries at the flat indices
    :data:`JACOBIAN_ENTRIES` of the linkage. Not checked: the control loop's scalar kernel,
    shared by :func:`linkage_values_and_jacobian` and the executor's batched cycle.
    """
    if cylindrical:
        distance = math.hypot(px, py)
        theta = math.atan2(py, px)
        ct, st = math.cos(theta), math.sin(theta)
        # R_B_T = R_O_B^T R_O_T with R_O_B = Rz(theta + pi); R_O_B^T = [[-c,-s,0],[s,-c,0],[0,0,1]]
        m00 = -ct * r00 - st * r10
        m10 = st * r00 - ct * r10
    else:
        m00, m10 = r00, r10
    pitch = math.atan2(m10, m00)
    roll = math.atan2(-r20, math.hypot(m00, m10))
    yaw = math.atan2(r21, r22)
    ca, sa = math.cos(pitch), math.sin(pitch)
    cb = max(math.cos(roll), COS_ROLL_EPSILON)
    tb = math.sin(roll) / cb
    # pitch, roll and yaw wrapped to (-pi, pi] (roll already lies in [-pi/2, pi/2])
    wrapped_pitch = _PI - (_PI - pitch) % _TWO_PI
    wrapped_yaw = _PI - (_PI - yaw) % _TWO_PI
    # Euler-rate inverse for Rz(a) Ry(b) Rx(c), w.r.t. the angular velocity expressed in B:
    #   a' = (ca tb) wx + (sa tb) wy + wz,   b' = -sa wx + ca wy,   c' = (ca/cb) wx + (sa/cb) wy
    if cylindrical:
        rho = max(distance, DISTANCE_EPSILON)
        # angle' = (-sin th vx + cos th vy) / rho; distance' = cos th vx + sin th vy; height' = vz
        j00 = -st / rho
        j01 = ct / rho
        # w_B = R_O_B^T (w - angle' z): x_B = -c wx - s wy, y_B = s wx - c wy, z_B = wz - angle'
        # so (x_B, y_B) = ((-c, -s), (s, -c)) (wx, wy); pitch gets -angle' through w_B.z
        ux0, ux1 = -ct, -st  # row of w_B.x w.r.t. (wx, wy)
        uy0, uy1 = st, -ct  # row of w_B.y w.r.t. (wx, wy)
        return (
            _PI - (_PI - theta) % _TWO_PI,
            distance,
            pz,
            roll,
            wrapped_pitch,
            wrapped_yaw,
            j00,
            j01,
            ct,
            st,
            1.0,
            -sa * ux0 + ca * uy0,
            -sa * ux1 + ca * uy1,
            -j00,
            -j01,
            tb * (ca * ux0 + sa * uy0),
            tb * (ca * ux1 + sa * uy1),
            1.0,
            (ca * ux0 + sa * uy0) / cb,
            (ca * ux1 + sa * uy1) / cb,
        )
    return (
        px,
        py,
        pz,
        roll,
        wrapped_pitch,
        wrapped_yaw,
        1.0,
        1.0,
        1.0,
        -sa,
        ca,
        ca * tb,
        sa * tb,
        1.0,
        ca / cb,
        sa / cb,
    )


def _terms(linkage: Linkage, rotation: np.ndarray, translation: np.ndarray) -> tuple[float, ...]:
    (r00, _, _), (r10, _, _), (r20, r21, r22) = rotation.tolist()
    px, py, pz = translation.tolist()
    return pose_terms(linkage is Linkage.CYLINDRICAL, r00, r10, r20, r21, r22, px, py, pz)


def _jacobian(linkage: Linkage, terms: tuple[float, ...]) -> np.ndarray:
    jac = np.zeros(36)
    jac[list(JACOBIAN_ENTRIES[linkage])] = terms[6:]
    return jac.reshape(6, 6)


def linkage_values(linkage: Linkage, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """The six virtual joint values (order ``linkage.axes``) of T at ``R_O_T``, ``p_O_T`` [m].

    Linear axes in [m], angular axes in [rad] wrapped to (−π, π]. See the module docstring for
    the orientation convention.
    """
    linkage = _check_linkage(linkage)
    rotation, translation = _check_pose(rotation, translation)
    return np.array(_terms(linkage, rotation, translation)[:6])


def linkage_jacobian(linkage: Linkage, rotation: np.ndarray, translation: np.ndarray) -> np.ndarray:
    """d(values)/d(twist), shape (6, 6); twist = ``[v [m/s], ω [rad/s]]`` of T relative to O in O.

    Regularised near the object's axis and near roll = ±π/2 (see the module docstring).
    """
    linkage = _check_linkage(linkage)
    rotation, translation = _check_pose(rotation, translation)
    return _jacobian(linkage, _terms(linkage, rotation, translation))


def linkage_values_and_jacobian(
    linkage: Linkage, rotation: np.ndarray, translation: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """:func:`linkage_values` and :func:`linkage_jacobian` in one pass (the control loop's)."""
    linkage = _check_linkage(linkage)
    rotation, translation = _check_pose(rotation, translation)
    terms = _terms(linkage, rotation, translation)
    return np.array(terms[:6]), _jacobian(linkage, terms)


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
