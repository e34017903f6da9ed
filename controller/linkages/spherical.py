"""The spherical linkage: ``azimuth`` [rad] about O's z, ``distance`` [m] from O's origin,
``elevation`` [rad] above O's x–y plane, then roll, pitch, yaw with B = Rz(azimuth + π) (as the
cylindrical linkage: B's x points horizontally at the object's centre).

Rates (ρ = hypot(px, py), r = |p|): ``azimuth' = (−py vx + px vy)/ρ²``,
``distance' = p·v / r``, ``elevation' = (ρ vz − pz ρ')/r²`` with ``ρ' = (px vx + py vy)/ρ``.
ρ and r are floored at ``DISTANCE_EPSILON`` in the rows that divide by them.
"""

from __future__ import annotations

import math

import numpy as np
from symbolink.core import Linkage

from ..jit import kernel
from .base import (
    DISTANCE_EPSILON,
    LinkageKernel,
    facing_axis,
    tool_rotation,
    towards_axis_terms,
    wrap,
)

ENTRIES = (0, 1, 6, 7, 8, 12, 13, 14, 21, 22, 24, 25, 27, 28, 29, 33, 34)


@kernel
def pose_terms(
    r00: float, r10: float, r20: float, r21: float, r22: float, px: float, py: float, pz: float
) -> tuple[float, ...]:
    """Values and Jacobian entries (see :mod:`.base`)."""
    horizontal = math.hypot(px, py)
    distance = math.sqrt(horizontal * horizontal + pz * pz)
    elevation = math.atan2(pz, horizontal)
    face = facing_axis(r00, r10, r20, r21, r22, px, py)
    roll, pitch, yaw, ca, sa, cb, tb = face.orientation
    ct, st, j00, j01 = face.ct, face.st, face.j00, face.j01
    r = max(distance, DISTANCE_EPSILON)
    ce, se = math.cos(elevation), math.sin(elevation)  # rho / r and pz / r
    return (
        wrap(face.theta),
        distance,
        elevation,
        roll,
        pitch,
        yaw,
        j00,
        j01,
        ce * ct,
        ce * st,
        se,
        -se * ct / r,
        -se * st / r,
        ce / r,
        *towards_axis_terms(ct, st, ca, sa, cb, tb, j00, j01),
    )


def pose(values: tuple[float, ...]) -> tuple[np.ndarray, np.ndarray]:
    """``(R_O_T, p_O_T)`` from the six values; ``distance`` must be >= 0."""
    azimuth, distance, elevation, roll, pitch, yaw = values
    horizontal = distance * math.cos(elevation)
    translation = np.array(
        [
            horizontal * math.cos(azimuth),
            horizontal * math.sin(azimuth),
            distance * math.sin(elevation),
        ]
    )
    return tool_rotation(azimuth, roll, pitch, yaw), translation


KERNEL = LinkageKernel(Linkage.SPHERICAL, ENTRIES, pose_terms, pose)
