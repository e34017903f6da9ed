"""The cylindrical linkage: ``angle`` [rad] about O's z, ``distance`` [m] from that axis,
``height`` [m] along it, then roll, pitch, yaw with B = Rz(angle + π) (B's x points at the
object's axis). Near the axis the ``angle``/``pitch`` rows use ``max(distance, ε)``."""

from __future__ import annotations

import math

import numpy as np
from symbolink.core import Linkage

from ..jit import kernel
from .base import (
    LinkageKernel,
    facing_axis,
    tool_rotation,
    towards_axis_terms,
    wrap,
)

ENTRIES = (0, 1, 6, 7, 14, 21, 22, 24, 25, 27, 28, 29, 33, 34)


@kernel
def pose_terms(
    r00: float, r10: float, r20: float, r21: float, r22: float, px: float, py: float, pz: float
) -> tuple[float, ...]:
    """Values and Jacobian entries (see :mod:`.base`)."""
    face = facing_axis(r00, r10, r20, r21, r22, px, py)
    roll, pitch, yaw, ca, sa, cb, tb = face.orientation
    # angle' = (-sin th vx + cos th vy) / rho; distance' = cos th vx + sin th vy; height' = vz
    ct, st, j00, j01 = face.ct, face.st, face.j00, face.j01
    return (
        wrap(face.theta),
        math.hypot(px, py),
        pz,
        roll,
        pitch,
        yaw,
        j00,
        j01,
        ct,
        st,
        1.0,
        *towards_axis_terms(ct, st, ca, sa, cb, tb, j00, j01),
    )


def pose(values: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``(R_O_T, p_O_T)`` from the six values; ``distance`` must be >= 0."""
    angle, distance, height, roll, pitch, yaw = values
    translation = np.array([distance * math.cos(angle), distance * math.sin(angle), height])
    return tool_rotation(angle, roll, pitch, yaw), translation


KERNEL = LinkageKernel(Linkage.CYLINDRICAL, ENTRIES, pose_terms, pose)
