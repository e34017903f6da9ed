"""The batched cycle's arithmetic after the linkage kernels, compiled (:mod:`.jit`).

:func:`chain_rows` takes the cycle's terms (each chain's six values and linkage-Jacobian
entries, from its linkage kind's ``pose_terms``), the tool frames' Jacobians and the
precomputed layout of :class:`~.batch.ChainBatch`, and gives the weighted rows ``A = W L J_rel``
and targets ``b = W ẏ`` of the important axes, through Eq. 2a/2b
(:func:`.range_control.range_terms`, the one copy the reference :class:`.RangeSpec` calls too).
"""

from __future__ import annotations

import math

import numpy as np

from .angles import TWO_PI
from .dls_kernel import dls_command
from .jit import kernel
from .linkages.compiled import chain_terms
from .range_control import range_terms

_INV_TWO_PI = 1.0 / TWO_PI

#: Columns of the axes table (one row per important axis, see :func:`axes_table`).
TERM, LOWER, UPPER, INVERSE, POINT, WRAP, REFERENCE, GAIN, IMPORTANCE, LO, HI = range(11)


@kernel
def relative_jacobian(
    block: np.ndarray, jacobians: np.ndarray, slots: np.ndarray, out: np.ndarray
) -> None:
    """``out[6c:6c+6] = block[c] @ jacobians[slots[c]]`` for every chain c: the tool's
    Jacobian (6, nq) rotated into the object's frame by blockdiag(R_Oᵀ, R_Oᵀ) (``block``
    (k, 6, 6)); ``out`` (6k, nq)."""
    k = block.shape[0]
    nq = jacobians.shape[2]
    for c in range(k):
        jacobian = jacobians[slots[c]]
        for i in range(6):
            for col in range(nq):
                total = 0.0
                for e in range(6):
                    total += block[c, i, e] * jacobian[e, col]
                out[6 * c + i, col] = total


@kernel
def chain_rows(
    terms: np.ndarray,
    axes: np.ndarray,
    sources: np.ndarray,
    relative: np.ndarray,
    weights: np.ndarray,
    targets: np.ndarray,
    rows: np.ndarray,
) -> bool:
    """Eq. 2a/2b of the important axes and their weighted rows; whether every one holds.

    ``terms`` the cycle's terms; ``axes`` (r, 11) per important axis (columns ``TERM`` …
    ``HI``); ``sources`` (s, 3): per nonzero entry of ``L`` on an important axis, its term, its
    axis and its row of ``relative`` (the stacked relative Jacobians (6k, nq)). Writes
    ``weights`` (r,), ``targets`` ``W ẏ`` (r,) and ``rows`` ``W L J_rel`` (r, nq)."""
    complete = True
    for a in range(axes.shape[0]):
        y = terms[int(axes[a, TERM])]
        if axes[a, WRAP] != 0.0:  # the shortest way round: y + 2π k in (ref − π, ref + π]
            y = y + TWO_PI * math.floor((axes[a, REFERENCE] - y) * _INV_TWO_PI)
        if not axes[a, LO] <= y <= axes[a, HI]:
            complete = False
        velocity, weight = range_terms(
            y,
            axes[a, LOWER],
            axes[a, UPPER],
            axes[a, INVERSE],
            axes[a, POINT] != 0.0,
            axes[a, GAIN],
        )
        weight *= axes[a, IMPORTANCE]
        weights[a] = weight
        targets[a] = weight * (velocity * axes[a, IMPORTANCE])
    rows[:, :] = 0.0
    nq = rows.shape[1]
    for s in range(sources.shape[0]):
        axis = sources[s, 1]
        factor = terms[sources[s, 0]] * weights[axis]
        row = sources[s, 2]
        for col in range(nq):
            rows[axis, col] += factor * relative[row, col]
    return complete


@kernel
def batch_rows(
    inverse: np.ndarray,
    poses: np.ndarray,
    slots: np.ndarray,
    codes: np.ndarray,
    starts: np.ndarray,
    terms: np.ndarray,
    block: np.ndarray,
    jacobians: np.ndarray,
    relative: np.ndarray,
    axes: np.ndarray,
    sources: np.ndarray,
    weights: np.ndarray,
    targets: np.ndarray,
    rows: np.ndarray,
) -> bool:
    """One cycle of :class:`~.batch.ChainBatch` in one call: the chains' ``terms``
    (:func:`.linkages.compiled.chain_terms`), their relative Jacobians (:func:`relative_jacobian`)
    and the weighted rows (:func:`chain_rows`, whose result it returns)."""
    chain_terms(inverse, poses, slots, codes, starts, terms)
    relative_jacobian(block, jacobians, slots, relative)
    return chain_rows(terms, axes, sources, relative, weights, targets, rows)


@kernel
def batch_command(
    poses: np.ndarray,
    jacobians: np.ndarray,
    q: np.ndarray,
    inverse: np.ndarray,
    slots: np.ndarray,
    codes: np.ndarray,
    starts: np.ndarray,
    terms: np.ndarray,
    block: np.ndarray,
    relative: np.ndarray,
    axes: np.ndarray,
    sources: np.ndarray,
    weights: np.ndarray,
    targets: np.ndarray,
    rows: np.ndarray,
    damping: float,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    distance: np.ndarray,
    scale: np.ndarray,
    inverse_v_max: np.ndarray,
    inverse_dt: float,
) -> tuple[bool, np.ndarray]:
    """:func:`batch_rows` then :func:`.dls_kernel.dls_command` on its rows (``q`` [rad] and the
    terms after ``damping``: dls_command's), in one call: the dead-zone cycle of one priority
    level without posture or force rows. ``(complete, q̇ [rad/s])``."""
    complete = batch_rows(
        inverse, poses, slots, codes, starts, terms, block, jacobians, relative, axes, sources,
        weights, targets, rows,
    )  # fmt: skip
    qdot = dls_command(
        rows, targets, damping, q, q_lower, q_upper, distance, scale, inverse_v_max, inverse_dt
    )
    return complete, qdot
