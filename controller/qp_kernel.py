"""The lexicographic QP's arithmetic around the daqp calls, compiled (:mod:`.jit`).

:func:`stage_problem` builds one level's QP in the free directions the levels above leave
(the problem :func:`.qp.solve_lexicographic` states; daqp's two-sided rows, the first ones as
simple bounds where no direction is held yet), :func:`free_directions` the free directions
after a level, :func:`joint_bounds` the joint bounds every QP of a cycle shares.
"""

from __future__ import annotations

import numpy as np

from .jit import kernel

#: daqp's infinite bound
INFINITY = 1e30


@kernel
def joint_bounds(
    q: np.ndarray, q_lower: np.ndarray, q_upper: np.ndarray, v_max: np.ndarray, inverse_dt: float
) -> tuple[np.ndarray, np.ndarray]:
    """``max(−v_max, (q_lo − q)/dt) <= q̇ <= min(v_max, (q_hi − q)/dt)`` [rad/s], each side
    widened to include 0 (a joint outside its range may always stop)."""
    n = q.shape[0]
    lower = np.empty(n)
    upper = np.empty(n)
    for j in range(n):
        lower[j] = min(max(-v_max[j], (q_lower[j] - q[j]) * inverse_dt), 0.0)
        upper[j] = max(min(v_max[j], (q_upper[j] - q[j]) * inverse_dt), 0.0)
    return lower, upper


@kernel
def stage_problem(
    rows: np.ndarray,
    identity: bool,
    target: np.ndarray,
    x: np.ndarray,
    solved: bool,
    basis: np.ndarray,
    held: bool,
    lower: np.ndarray,
    upper: np.ndarray,
    G: np.ndarray,
    h: np.ndarray,
    lam2: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One level ``min ‖A (x + N z) − b‖² + λ² ‖x + N z‖²`` under the hard constraints, as
    daqp's ``(A N, H, c, rows, upper, lower)``. ``rows`` A (m, nq) (``identity``: A = I, the
    Eq. 4 level), ``target`` b; ``x`` the levels' solution so far (``solved`` False: x = 0,
    nothing solved); ``basis`` N (nq, r) of the free directions (``held`` False: N = I)."""
    nq = lower.shape[0]
    k = h.shape[0]
    if identity:
        rows = np.eye(nq)
    if not held:
        reduced = rows.copy()
    elif identity:
        reduced = basis.copy()  # I N = N
    else:
        reduced = rows @ basis
    r = reduced.shape[1]
    hessian = reduced.T @ reduced
    for i in range(r):
        hessian[i, i] += max(lam2, 1e-12)
    m = rows.shape[0]
    if not solved:  # x = 0 and N = I: the bounds as daqp's simple bounds
        cost = -(reduced.T @ target) if m else np.zeros(r)
        out_upper = np.concatenate((upper, h))
        out_lower = np.concatenate((lower, np.full(k, -INFINITY)))
        return reduced, hessian, cost, G.copy(), out_upper, out_lower
    cost = lam2 * (basis.T @ x if held else x.copy())
    if m:
        cost -= reduced.T @ (target - (x if identity else rows @ x))
    shifted = h - G @ x if k else h.copy()
    out_upper = np.concatenate((upper - x, shifted))
    out_lower = np.concatenate((lower - x, np.full(k, -INFINITY)))
    if not held:  # nothing held yet: the bounds as bounds, shifted by x
        return reduced, hessian, cost, G.copy(), out_upper, out_lower
    # the bounds on x + N z as two-sided rows N z, then the inequalities
    rows_z = np.empty((nq + k, r))
    rows_z[:nq] = basis
    if k:
        rows_z[nq:] = G @ basis
    return reduced, hessian, cost, rows_z, out_upper, out_lower


@kernel
def free_directions(reduced: np.ndarray, cut2: float, basis: np.ndarray, held: bool) -> np.ndarray:
    """The free directions (nq, r') left after a level with reduced rows ``A N``: the
    eigenvectors of ``(A N)ᵀ (A N)`` with eigenvalue σ² <= ``cut2``, mapped through ``basis``
    N (``held`` False: N = I)."""
    eigenvalues, vectors = np.linalg.eigh(np.ascontiguousarray(reduced.T @ reduced))
    free = vectors[:, eigenvalues <= cut2]
    return np.ascontiguousarray(basis @ free) if held else np.ascontiguousarray(free)
