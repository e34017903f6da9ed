"""All chains' linkage terms of a cycle in one compiled call (:mod:`..jit`).

:func:`chain_terms` places each tool pose in its object's frame and calls the ``pose_terms``
kernel of the chain's linkage kind — the same compiled functions the reference path calls one
by one — writing the terms side by side. A kind is dispatched by its index in :data:`CODES`;
a kind that has a kernel module but no branch here is evaluated one chain at a time instead
(:func:`compiled`), never silently as another kind.
"""

from __future__ import annotations

import numpy as np
from symbolink.core import Linkage

from ..jit import kernel
from . import cartesian, cylindrical, spherical

#: The kinds with a branch in :func:`chain_terms`, by code.
CODES: dict[Linkage, int] = {
    Linkage.CYLINDRICAL: 0,
    Linkage.CARTESIAN: 1,
    Linkage.SPHERICAL: 2,
}


def compiled(linkage: Linkage) -> bool:
    """Whether :func:`chain_terms` has a branch for ``linkage``."""
    return linkage in CODES


@kernel
def _write(out: np.ndarray, start: int, terms: tuple) -> None:
    for i in range(len(terms)):
        out[start + i] = terms[i]


@kernel
def chain_terms(
    inverse: np.ndarray,
    poses: np.ndarray,
    slots: np.ndarray,
    codes: np.ndarray,
    starts: np.ndarray,
    out: np.ndarray,
) -> None:
    """For each chain c: ``R_O_T, p_O_T`` = ``inverse[c]`` (3, 4) (object <- frame) times the
    homogeneous pose (4, 4) ``poses[slots[c]]`` [m], then its kind's ``pose_terms`` (``codes``)
    written at ``out[starts[c]:]``."""
    for c in range(codes.shape[0]):
        pose = poses[slots[c]]
        m = np.empty((3, 4))
        for i in range(3):
            for j in range(4):
                total = 0.0
                for e in range(4):
                    total += inverse[c, i, e] * pose[e, j]
                m[i, j] = total
        args = (m[0, 0], m[1, 0], m[2, 0], m[2, 1], m[2, 2], m[0, 3], m[1, 3], m[2, 3])
        code = codes[c]
        if code == 0:
            _write(out, starts[c], cylindrical.pose_terms(*args))
        elif code == 1:
            _write(out, starts[c], cartesian.pose_terms(*args))
        elif code == 2:
            _write(out, starts[c], spherical.pose_terms(*args))
