"""Our RPY angles against Pinocchio's ``pinocchio.rpy`` (rpyToMatrix, matrixToRpy), on random
angles and near the gimbal lock (roll = ±π/2).

Both keep their own formulas, with the reasons in their docstrings (``Pose.from_rpy`` in
controller/pose.py: the URDF convention, rpyToMatrix's to the last bits; the linkage kernels,
controller/linkages/base.py: five plain floats per control cycle). The kernels' orientation is
``R_B_T = Rz(pitch) Ry(roll) Rx(yaw)``, Pinocchio's ``Rz(y) Ry(p) Rx(r)`` with
(r, p, y) = (yaw, roll, pitch).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from symbolink.controller import Pose
from symbolink.controller.linkage import linkage_pose, linkage_values
from symbolink.controller.linkages.base import rx, ry, rz
from symbolink.core import Linkage

RNG_SEED = 12
#: Distances of the middle angle from ±π/2 [rad]: far, then ever nearer the gimbal lock.
NEAR_LOCK = (0.3, 1e-2, 1e-4, 1e-6, 1e-7)


def random_angles(rng: np.random.Generator, n: int, margin: float | None) -> np.ndarray:
    """``n`` (r, p, y) triples [rad]; p uniform in (−π/2, π/2), or at ±(π/2 − margin)."""
    r, y = rng.uniform(-math.pi, math.pi, (2, n))
    if margin is None:
        p = rng.uniform(-math.pi / 2, math.pi / 2, n)
    else:
        p = rng.choice([-1.0, 1.0], n) * (math.pi / 2 - margin)
    return np.column_stack((r, p, y))


def angle_gap(a: float, b: float) -> float:
    return abs(math.remainder(a - b, 2 * math.pi))


@pytest.mark.parametrize("margin", [None, *NEAR_LOCK, 0.0])
def test_scene_rpy_is_pinocchios_rpy_to_matrix(margin):
    rng = np.random.default_rng(RNG_SEED)
    for r, p, y in random_angles(rng, 200, margin):
        rotation = Pose.from_rpy([0.0, 0.0, 0.0], [r, p, y]).rotation
        np.testing.assert_allclose(rotation, pin.rpy.rpyToMatrix(r, p, y), atol=1e-15)
        # ... which is the URDF convention R = Rz(yaw) Ry(pitch) Rx(roll)
        np.testing.assert_allclose(rotation, rz(y) @ ry(p) @ rx(r), atol=1e-14)


@pytest.mark.parametrize("margin", [None, *NEAR_LOCK])
def test_linkage_angles_agree_with_pinocchios_matrix_to_rpy(margin):
    """Same angles as matrixToRpy (renamed), to ~1e-15 / cos(roll) rad, and both rebuild R."""
    rng = np.random.default_rng(RNG_SEED)
    tolerance = 1e-13 if margin is None else max(1e-13, 5e-15 / margin)
    for angles in random_angles(rng, 300, margin):
        rotation = pin.rpy.rpyToMatrix(angles)
        roll, pitch, yaw = linkage_values(Linkage.CARTESIAN, rotation, np.zeros(3))[3:]
        r, p, y = pin.rpy.matrixToRpy(rotation)
        assert abs(roll - p) <= tolerance
        assert angle_gap(pitch, y) <= tolerance and angle_gap(yaw, r) <= tolerance
        rebuilt, _ = linkage_pose(Linkage.CARTESIAN, np.array([0, 0, 0, roll, pitch, yaw]))
        np.testing.assert_allclose(rebuilt, rotation, atol=tolerance)


def test_cylindrical_angles_are_pinocchios_in_the_frame_facing_the_axis():
    """The cylindrical linkage's B = Rz(θ + π) (θ the tool's heading about O's z): its angles are
    matrixToRpy of R_B_T."""
    rng = np.random.default_rng(RNG_SEED)
    for angles in random_angles(rng, 200, None):
        rotation = pin.rpy.rpyToMatrix(angles)
        position = np.array([*rng.uniform(-1, 1, 2), rng.uniform(-0.5, 0.5)])
        values = linkage_values(Linkage.CYLINDRICAL, rotation, position)
        theta = math.atan2(position[1], position[0])
        r, p, y = pin.rpy.matrixToRpy(rz(theta + math.pi).T @ rotation)
        roll, pitch, yaw = values[3:]
        assert abs(roll - p) < 1e-12
        assert angle_gap(pitch, y) < 1e-12 and angle_gap(yaw, r) < 1e-12


def test_at_the_lock_itself_only_pinocchio_splits_pitch_and_yaw_consistently():
    """At roll = ±π/2 exactly the split of pitch and yaw is undetermined; Pinocchio (Eigen's
    eulerAngles) reads it from entries the kernel is not given, ours from rounding noise. The
    controller never relies on it: its Jacobian rows floor cos(roll) at 1e-3 (base.py)."""
    rotation = pin.rpy.rpyToMatrix(0.4, math.pi / 2, -0.3)
    np.testing.assert_allclose(
        pin.rpy.rpyToMatrix(pin.rpy.matrixToRpy(rotation)), rotation, atol=1e-12
    )
    roll, _, _ = linkage_values(Linkage.CARTESIAN, rotation, np.zeros(3))[3:]
    assert roll == pytest.approx(math.pi / 2)
