"""The cartesian linkage: ``x, y, z`` [m] of the tool in O, then roll, pitch, yaw with B = O."""

from __future__ import annotations

import numpy as np
from symbolink.core import Linkage

from ..jit import kernel
from .base import LinkageKernel, orientation, tool_rotation

ENTRIES = (0, 7, 14, 21, 22, 27, 28, 29, 33, 34)


@kernel
def pose_terms(
    r00: float, r10: float, r20: float, r21: float, r22: float, px: float, py: float, pz: float
) -> tuple[float, ...]:
    """Values and Jacobian entries (see :mod:`.base`)."""
    roll, pitch, yaw, ca, sa, cb, tb = orientation(r00, r10, r20, r21, r22)
    return (
        px,
        py,
        pz,
        roll,
        pitch,
        yaw,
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


def pose(values: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``(R_O_T, p_O_T)`` from the six values."""
    x, y, z, roll, pitch, yaw = values
    return tool_rotation(None, roll, pitch, yaw), np.array([x, y, z])


KERNEL = LinkageKernel(Linkage.CARTESIAN, ENTRIES, pose_terms, pose)
