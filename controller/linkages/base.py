"""What every virtual linkage kernel provides, and the orientation part they share.

A kernel (one module per :class:`symbolink.core.Linkage` kind) gives, for the pose of the tool
T in the object frame O (entries of ``R_O_T`` and ``p_O_T`` [m] as plain floats):

* ``pose_terms(r00, r10, r20, r21, r22, px, py, pz)`` → the six values (order
  ``Linkage.axes``) followed by the nonzero entries of the 6×6 Jacobian w.r.t. the twist of T
  relative to O, expressed in O (``[v [m/s], ω [rad/s]]``), at the flat indices ``entries``;
* ``pose(values)`` → ``(R_O_T, p_O_T)``, the inverse.

Orientation (all kernels): ``R_O_T = R_O_B · Rz(pitch) · Ry(roll) · Rx(yaw)`` with a reference
frame B of the kernel (B = O, or O turned about z so that B's x points at the object's axis).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from symbolink.core import Linkage

from ..jit import kernel

#: [m] floor of horizontal distances in rows that divide by them (angle/azimuth, pitch).
DISTANCE_EPSILON = 1e-3
#: Floor of cos(roll) in the rows of ``pitch`` and ``yaw`` (Euler singularity at roll = ±π/2).
COS_ROLL_EPSILON = 1e-3

PI = math.pi
TWO_PI = 2.0 * math.pi


class LinkageKernel(NamedTuple):
    """One linkage kind's kernel (see the module docstring)."""

    linkage: Linkage
    entries: tuple[int, ...]
    pose_terms: Callable[..., tuple[float, ...]]
    pose: Callable[[tuple[float, ...]], tuple[np.ndarray, np.ndarray]]


@kernel
def wrap(angle: float) -> float:
    """``angle`` [rad] wrapped to (−π, π]."""
    return PI - (PI - angle) % TWO_PI


@kernel
def orientation(
    m00: float, m10: float, r20: float, r21: float, r22: float
) -> tuple[float, float, float, float, float, float, float]:
    """``(roll, pitch, yaw, cos pitch, sin pitch, cos roll (floored), tan roll)`` from the
    entries ``m00, m10`` of ``R_B_T`` and ``r20, r21, r22`` of ``R_O_T`` (B's z = O's z).

    ``R_B_T = Rz(pitch) Ry(roll) Rx(yaw)`` is Pinocchio's RPY convention with the names moved
    (``pinocchio.rpy.matrixToRpy(R_B_T)`` = ``(yaw, roll, pitch)``; tests/controller/
    test_rpy_pinocchio.py shows the two agree to ~1e-15 / cos(roll) rad). Kept rather than
    calling Pinocchio because this runs on five plain floats in every control cycle (a 3×3
    array and a call per chain would cost more than the formula) and because the Jacobian rows
    use the same parameterisation. Like every RPY decomposition it is singular at
    roll = ±π/2: there Pinocchio (Eigen's ``eulerAngles``) still returns a consistent split of
    pitch and yaw, which needs entries this function is not given; ours loses about
    1e-15 / cos(roll) rad (1e-8 rad at cos(roll) = 1e-7), and the Jacobian rows floor cos(roll)
    at ``COS_ROLL_EPSILON`` anyway.
    """
    pitch = math.atan2(m10, m00)
    roll = math.atan2(-r20, math.hypot(m00, m10))
    yaw = math.atan2(r21, r22)
    cb = max(math.cos(roll), COS_ROLL_EPSILON)
    return roll, wrap(pitch), wrap(yaw), math.cos(pitch), math.sin(pitch), cb, math.sin(roll) / cb


class FacingAxis(NamedTuple):
    """The orientation of a kernel whose B faces the object's axis, and the heading's rates."""

    theta: float  # [rad] heading of the tool's position about O's z
    ct: float
    st: float
    j00: float  # θ' = j00 vx + j01 vy  [rad/m]
    j01: float
    orientation: tuple[float, float, float, float, float, float, float]


@kernel
def facing_axis(
    r00: float, r10: float, r20: float, r21: float, r22: float, px: float, py: float
) -> FacingAxis:
    """Heading θ = atan2(py, px), its rate row (``max(hypot(px, py), ε)``) and
    :func:`orientation` with B = Rz(θ + π) (``R_B_T = R_O_Bᵀ R_O_T``)."""
    theta = math.atan2(py, px)
    ct, st = math.cos(theta), math.sin(theta)
    # R_O_B^T = [[-c,-s,0],[s,-c,0],[0,0,1]]
    m00 = -ct * r00 - st * r10
    m10 = st * r00 - ct * r10
    rho = max(math.hypot(px, py), DISTANCE_EPSILON)
    return FacingAxis(theta, ct, st, -st / rho, ct / rho, orientation(m00, m10, r20, r21, r22))


def rz(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def ry(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rx(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def tool_rotation(heading: float | None, roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``R_O_T`` from the orientation values; ``heading`` the angle of B about O's z minus π
    (B = Rz(heading + π)), None for B = O."""
    rotation_object_b = np.eye(3) if heading is None else rz(heading + PI)
    return rotation_object_b @ rz(pitch) @ ry(roll) @ rx(yaw)


@kernel
def towards_axis_terms(
    ct: float, st: float, ca: float, sa: float, cb: float, tb: float, j00: float, j01: float
) -> tuple[float, ...]:
    """The orientation rows (roll, pitch, yaw) of a kernel whose B faces the object's axis
    (B = Rz(θ + π), θ the heading angle with rate ``j00 vx + j01 vy``): the entries at flat
    indices 21, 22 | 24, 25, 27, 28, 29 | 33, 34.

    Euler-rate inverse of Rz(a) Ry(b) Rx(c) w.r.t. the angular velocity in B:
    ``a' = (ca tb) wx + (sa tb) wy + wz``, ``b' = −sa wx + ca wy``,
    ``c' = (ca/cb) wx + (sa/cb) wy``, with ``w_B = R_O_Bᵀ (ω − θ' z)``:
    ``(x_B, y_B) = ((−c, −s), (s, −c)) (ωx, ωy)``.
    """
    ux0, ux1 = -ct, -st  # row of w_B.x w.r.t. (wx, wy)
    uy0, uy1 = st, -ct  # row of w_B.y w.r.t. (wx, wy)
    return (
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
