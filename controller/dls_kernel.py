"""The dead-zone cycle's arithmetic after the kinematics, as one compiled kernel.

:func:`dls_command` does, for one priority level with damping λ > 0, what
:meth:`.dls_cycle.DlsCycle.reference` does through the checked functions: Eq. 4 per joint
(:func:`.joint_limits.joint_limit_term`, only while some joint is inside its band), the damped
level with Eq. 4 in its null space (:func:`.single_level.single_level`, the kernel of
:func:`.solver.solve_rows`), the scaling to the velocity limits
(:func:`.joint_limits.scale_to_velocity_limits`) and the clamp to the position limits
(:func:`.joint_limits.clamp_to_position_limits`). The kernels it calls are the ones the
reference functions call (the scaling and the clamp too: the reference functions check their
inputs, then call the same kernels), and tests/controller/test_batch.py compares the whole
cycle with the reference.
"""

from __future__ import annotations

import numpy as np

from .jit import kernel
from .joint_limits import (
    clamped_into_position_limits,
    joint_limit_term,
    scaled_into_velocity_limits,
)
from .single_level import single_level


@kernel
def limit_velocity(
    q: np.ndarray, q_lower: np.ndarray, q_upper: np.ndarray, distance: np.ndarray, scale: np.ndarray
) -> tuple[np.ndarray, bool]:
    """Eq. 4 at ``q`` [rad] (:func:`.joint_limits.joint_limit_term` per joint, activation
    ``distance`` d [rad], ``scale`` h/d² [1/(rad s)]) [rad/s], and whether some joint is inside
    its band (else the velocity is 0 and not computed)."""
    nq = q.shape[0]
    secondary = np.zeros(nq)
    in_band = False
    for j in range(nq):
        value = q[j]
        if value < q_lower[j] + distance[j] or value > q_upper[j] - distance[j]:
            in_band = True
    if in_band:
        for j in range(nq):
            secondary[j] = joint_limit_term(q[j], q_lower[j], q_upper[j], distance[j], scale[j])
    return secondary, in_band


@kernel
def dls_command(
    rows: np.ndarray,
    target: np.ndarray,
    damping: float,
    q: np.ndarray,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    distance: np.ndarray,
    scale: np.ndarray,
    inverse_v_max: np.ndarray,
    inverse_dt: float,
) -> np.ndarray:
    """q̇ [rad/s] (nq,) at ``q`` [rad] from one level's weighted rows ``A = W J`` (m, nq) and
    targets ``b = W ẏ`` (m,): Eq. 4 (activation ``distance`` d [rad], ``scale`` h/d²
    [1/(rad s)] per joint) in the null space, then within 1/``inverse_v_max`` [rad/s] and such
    that ``q + q̇ / inverse_dt`` stays within [``q_lower``, ``q_upper``]."""
    secondary, in_band = limit_velocity(q, q_lower, q_upper, distance, scale)
    qdot = single_level(rows, target, damping, secondary, in_band)
    return limited(q, qdot, q_lower, q_upper, inverse_v_max, inverse_dt)


@kernel
def limited(
    q: np.ndarray,
    qdot: np.ndarray,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    inverse_v_max: np.ndarray,
    inverse_dt: float,
) -> np.ndarray:
    """``qdot`` [rad/s] scaled as a whole to the velocity limits 1/``inverse_v_max``, then
    clipped per joint so that ``q + q̇ / inverse_dt`` stays within [``q_lower``, ``q_upper``]
    [rad] (in place; returned)."""
    scaled_into_velocity_limits(qdot, inverse_v_max)
    return clamped_into_position_limits(q, qdot, q_lower, q_upper, inverse_dt)
