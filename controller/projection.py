"""The closed-form projection of a command onto the damper rows it violates, compiled.

:func:`closed_projection` is the arithmetic of :func:`.qp.project_fast` (see there for why its
KKT check certifies the projection); it gives up (``certified`` False) wherever daqp has to
solve the QP instead.
"""

from __future__ import annotations

import numpy as np

from .damper_kernel import approach_bounds, approach_into, damper_limits, damper_rows, near_pairs
from .jit import kernel
from .qp_kernel import joint_bounds

#: [m/s] / [rad/s] rounding allowed when the closed-form projection's KKT conditions are checked
KKT_TOLERANCE = 1e-12


@kernel
def closed_projection(
    qdot: np.ndarray, G: np.ndarray, h: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, bool]:
    """``(x, certified)``: with A the rows of ``G q̇ <= h`` [m/s] that ``qdot`` [rad/s]
    violates by ``e = A q̇ − h_A > 0``, ``x = q̇ − Aᵀ μ`` with ``(A Aᵀ) μ = e``; certified when
    ``μ >= 0``, the rows of A hold with equality, and every row and the bounds ``lower <= x <=
    upper`` [rad/s] hold (within :data:`KKT_TOLERANCE`)."""
    excess = G @ qdot - h
    violated = np.flatnonzero(excess > 0.0)
    count = violated.shape[0]
    if count == 0:
        return qdot.copy(), False
    rows = G[violated]
    excess = excess[violated]
    if count == 1:  # the common case: one row, μ = e / ‖a‖² (> 0)
        row = rows[0]
        norm = row @ row
        if not norm > 0.0:
            return qdot.copy(), False
        x = qdot - (excess[0] / norm) * row
    else:
        try:
            multipliers = np.linalg.solve(rows @ rows.T, excess)
        except Exception:  # parallel rows: A Aᵀ singular
            return qdot.copy(), False
        if not multipliers.min() >= 0.0:
            return qdot.copy(), False
        x = qdot - multipliers @ rows
        # the solve lost the rows' equality (ill-conditioned)
        if not (np.abs(rows @ x - h[violated]) <= KKT_TOLERANCE * 1e3).all():
            return qdot.copy(), False
    certified = (G @ x <= h + KKT_TOLERANCE).all() and (x >= lower).all() and (x <= upper).all()
    return x, certified


#: outcomes of :func:`damper_projection`
UNCHANGED, PROJECTED, UNCERTIFIED = 0, 1, 2


@kernel
def damper_projection(
    qdot: np.ndarray,
    G: np.ndarray,
    h: np.ndarray,
    pair_reach: np.ndarray,
    active: np.ndarray,
    q: np.ndarray,
    limits: tuple[np.ndarray, np.ndarray, np.ndarray, float],
    slack: float,
) -> tuple[np.ndarray, int]:
    """The DLS command made to satisfy the dampers ``G q̇ <= h`` [m/s] of the active pairs
    (rows (a, nv) of the ``active`` pairs, whose R_p are those rows of ``pair_reach`` [m]) and
    the joint bounds at ``q`` [rad] (:func:`.qp_kernel.joint_bounds` of ``limits`` = (q_lo,
    q_hi, v_max, 1/dt)), as :meth:`.SafeCommand.filter` does it: ``qdot`` unchanged if it
    satisfies the rows it might violate (``R_p |q̇| > h_p``,
    :func:`.damper_kernel.approach_bounds`) within ``slack``; else projected onto them
    (:func:`closed_projection`), and onto every further row the projection might violate,
    until it might violate no other. ``(x, outcome)``: ``UNCERTIFIED`` where a
    projection is not certified (daqp must solve it; x is then meaningless)."""
    reach = pair_reach[active]
    lower, upper = joint_bounds(q, limits[0], limits[1], limits[2], limits[3])
    chosen = approach_bounds(reach, qdot) > h
    index = np.flatnonzero(chosen)
    if ((G[index] @ qdot) <= h[index] + slack).all():
        return qdot, UNCHANGED
    while True:
        x, certified = closed_projection(qdot, G[index], h[index], lower, upper)
        if not certified:
            return x, UNCERTIFIED
        more = False
        approach = approach_bounds(reach, x)
        for p in range(G.shape[0]):
            if not chosen[p] and approach[p] > h[p]:
                chosen[p] = True
                more = True
        if not more:
            return x, PROJECTED
        index = np.flatnonzero(chosen)


@kernel
def damped_command(
    qdot: np.ndarray,
    normals: np.ndarray,
    points: np.ndarray,
    jacobian: np.ndarray,
    masks: np.ndarray,
    static_second: np.ndarray,
    active: np.ndarray,
    distances: np.ndarray,
    safety: np.ndarray,
    gain_per_span: np.ndarray,
    pair_reach: np.ndarray,
    q: np.ndarray,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    v_max: np.ndarray,
    inverse_dt: float,
    slack: float,
    dt: float,
    tolerance: float,
    near: np.ndarray,
    floors: np.ndarray,
    trial: np.ndarray,
    approach: np.ndarray,
    table: np.ndarray,
    poses: np.ndarray,
    jacobians: np.ndarray,
) -> tuple[np.ndarray, int, int]:
    """The dampers' part of the DLS cycle once some row might be violated, in one call (its
    arguments flat: a tuple costs the dispatcher about 1 µs to type): the ``active`` pairs'
    ``h`` (:func:`.damper_kernel.damper_limits`) and rows ``G``
    (:func:`.damper_kernel.damper_rows` of the witnesses ``normals``, ``points``, the joint
    Jacobians, ``masks``, ``static_second``), then :func:`damper_projection` (joint bounds'
    terms q_lo, q_hi [rad], v_max [rad/s], 1/dt [1/s]). ``(x, outcome, near)``: when projected,
    ``approach`` is :func:`.damper_kernel.approach_into` of x and ``near`` its
    :func:`.damper_kernel.near_pairs` count (cycle ``dt`` [s], ``tolerance`` [m], writing
    ``near``, ``floors``, ``trial``; the tool terms ``table``, ``poses``, ``jacobians``); else
    ``near`` is 0 and nothing is written."""
    h = damper_limits(active, distances, safety, gain_per_span)
    G = damper_rows(normals, points, jacobian, masks, active, static_second)
    limits = (q_lower, q_upper, v_max, inverse_dt)
    x, outcome = damper_projection(qdot, G, h, pair_reach, active, q, limits, slack)
    if outcome != PROJECTED:
        return x, outcome, 0
    approach_into(pair_reach, x, approach)
    count = near_pairs(
        distances, safety, approach, dt, tolerance, q, x, near, floors, trial, table, poses,
        jacobians,
    )  # fmt: skip
    return x, outcome, count
