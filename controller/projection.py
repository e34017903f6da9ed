"""The closed-form projection of a command onto the damper rows it violates, compiled.

:func:`closed_projection` is the arithmetic of :func:`.qp.project_fast` (see there for why its
KKT check certifies the projection); it gives up (``certified`` False) where a joint bound or a
row it did not pick binds. There :func:`bounded_projection` (a primal active set on the rows
and bounds together, certified by the same KKT check) solves it, and only where that cannot
certify either does daqp solve the QP (:meth:`.SafeCommand.filter`).
"""

from __future__ import annotations

import numpy as np

from .damper_kernel import approach_bounds, approach_into, damper_limits, damper_rows, near_pairs
from .jit import kernel
from .qp_kernel import joint_bounds
from .result_views import take_witnesses
from .spectral import cholesky, cholesky_solve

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


@kernel
def _working_rows(
    members: np.ndarray, G: np.ndarray, h: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The rows A (a, n) and sides b (a,) of :func:`bounded_projection`'s working set
    ``members`` (constraint c: row c of ``G q̇ <= h`` for c < k, then ``q̇_j <= upper_j``, then
    ``−q̇_j <= −lower_j``)."""
    k, n = G.shape
    a = members.shape[0]
    rows = np.zeros((a, n))
    sides = np.zeros(a)
    for r in range(a):
        c = members[r]
        if c < k:
            rows[r] = G[c]
            sides[r] = h[c]
        elif c < k + n:
            rows[r, c - k] = 1.0
            sides[r] = upper[c - k]
        else:
            rows[r, c - k - n] = -1.0
            sides[r] = -lower[c - k - n]
    return rows, sides


@kernel
def bounded_projection(
    qdot: np.ndarray, G: np.ndarray, h: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> tuple[np.ndarray, bool]:
    """``(x, certified)``: the projection of ``qdot`` [rad/s] onto ``G q̇ <= h`` [m/s] and
    ``lower <= q̇ <= upper`` [rad/s] where :func:`closed_projection` gives up, by a primal
    active set on the rows and the bounds together: with A the working set's rows (a bound
    as ±e_j) and b their sides, ``x = q̇ − Aᵀ μ``, ``(A Aᵀ) μ = A q̇ − b`` (Cholesky); a row of
    negative μ leaves the set, else the most violated constraint joins it, until the KKT
    conditions certify x (μ >= 0, every constraint within :data:`KKT_TOLERANCE`; a bound in the
    set is then set to its value exactly). Not certified (daqp must solve it) where A Aᵀ is
    singular or no certificate comes within ``4 (k + 2n)`` changes of the set."""
    k, n = G.shape
    total = k + 2 * n  # constraint c: a row of G (c < k), x_j <= upper_j, then −x_j <= −lower_j
    working = np.zeros(total, dtype=np.bool_)
    x = qdot.copy()
    for _ in range(4 * total):
        members = np.flatnonzero(working)
        a = members.shape[0]
        rows, sides = _working_rows(members, G, h, lower, upper)
        multipliers = np.zeros(a)
        x = qdot.copy()
        if a:
            gram = rows @ rows.T
            factor = np.zeros((a, a))
            if not cholesky(gram, 0.0, factor):
                return x, False
            multipliers = cholesky_solve(factor, rows @ qdot - sides)
            x = qdot - multipliers @ rows
            if multipliers.min() < 0.0:  # that constraint does not bind: leave it
                working[members[np.argmin(multipliers)]] = False
                continue
            for r in range(a):  # a bound in the set holds exactly
                c = members[r]
                if k <= c < k + n:
                    x[c - k] = upper[c - k]
                elif c >= k + n:
                    x[c - k - n] = lower[c - k - n]
        worst, violation = -1, KKT_TOLERANCE
        excess = G @ x - h
        for c in range(total):
            if working[c]:
                continue
            e = (
                excess[c]
                if c < k
                else (x[c - k] - upper[c - k] if c < k + n else lower[c - k - n] - x[c - k - n])
            )
            if e > violation:
                worst, violation = c, e
        if worst < 0:  # feasible, μ >= 0, the working set binding: the KKT point
            inside = (x >= lower).all() and (x <= upper).all()
            return x, bool(inside and (excess <= KKT_TOLERANCE).all())
        working[worst] = True
    return x, False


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
        if not certified:  # a bound or another row binds: the active set, else daqp
            x, certified = bounded_projection(qdot, G[index], h[index], lower, upper)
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
    view: np.ndarray,
    stride: int,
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
    (:func:`.damper_kernel.damper_rows` of the witnesses ``normals``, ``points``, first copied
    there from coal's results by :func:`.result_views.take_witnesses` where ``stride`` > 0
    gives their ``view``, else already there; the joint
    Jacobians, ``masks``, ``static_second``), then :func:`damper_projection` (joint bounds'
    terms q_lo, q_hi [rad], v_max [rad/s], 1/dt [1/s]). ``(x, outcome, near)``: when projected,
    ``approach`` is :func:`.damper_kernel.approach_into` of x and ``near`` its
    :func:`.damper_kernel.near_pairs` count (cycle ``dt`` [s], ``tolerance`` [m], writing
    ``near``, ``floors``, ``trial``; the tool terms ``table``, ``poses``, ``jacobians``); else
    ``near`` is 0 and nothing is written."""
    if stride:
        take_witnesses(view, stride, active, static_second, normals, points)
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
