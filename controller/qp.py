"""Quadratic programs of a control cycle through qpsolvers (daqp): hard bounds and inequalities.

Two uses:

* :func:`project` — the dead-zone (DLS) command made safe: the joint velocity closest to it
  that satisfies the hard constraints, ``min ½‖q̇ − q̇_dls‖²``;
* :func:`solve_lexicographic` — the QP mode: task levels in strict priority order. Level k
  minimises ``‖A_k q̇ − b_k‖² + λ²‖q̇‖²`` (``A = W J``, ``b = W ẏ`` of Eq. 2) subject to the hard
  constraints and to every higher level's optimum held fixed: ``q̇ = q̇_{k−1} + N_{k−1} z``
  where the orthonormal columns of ``N_{k−1}`` span the null space of ``A_0 … A_{k−1}``
  (directions with singular value above λ are held), so a lower level cannot change what a
  higher one achieved.

Hard constraints (``HardConstraints``): bounds ``lower <= q̇ <= upper`` [rad/s] (velocity
limits and the position limits as velocity bounds, ``(q_lo − q)/dt <= q̇ <= (q_hi − q)/dt``)
and inequalities ``G q̇ <= h`` (the collision dampers). An infeasible level returns the last
feasible solution (the levels above it), flagged; nothing raises and nothing is NaN.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from qpsolvers import solve_qp

SOLVER = "daqp"


class HardConstraints(NamedTuple):
    """``lower <= q̇ <= upper`` (nq,) [rad/s] and ``G q̇ <= h``, G (k, nq), h (k,)."""

    lower: np.ndarray
    upper: np.ndarray
    G: np.ndarray
    h: np.ndarray


class QPResult(NamedTuple):
    """The joint velocity (nq,) [rad/s]; ``feasible`` False when a QP had no solution and
    ``velocity`` is the fallback (the last feasible one); ``level`` the first such level."""

    velocity: np.ndarray
    feasible: bool
    level: int | None = None


def _solve(P, c, G, h, lower, upper) -> np.ndarray | None:
    try:
        x = solve_qp(
            P, c, G if G.size else None, h if G.size else None, lb=lower, ub=upper, solver=SOLVER
        )
    except (ValueError, ArithmeticError):  # qpsolvers' own checks, e.g. a non-convex P
        return None
    if x is None or not np.isfinite(x).all():
        return None
    return x


def project(qdot: np.ndarray, hard: HardConstraints) -> QPResult:
    """The velocity closest to ``qdot`` within ``hard``; infeasible → zero, flagged."""
    nq = qdot.shape[0]
    x = _solve(np.eye(nq), -qdot, hard.G, hard.h, hard.lower, hard.upper)
    if x is None:
        return QPResult(np.zeros(nq), False, 0)
    return QPResult(np.clip(x, hard.lower, hard.upper), True)


def solve_lexicographic(
    levels: Sequence[tuple[np.ndarray, np.ndarray]],
    hard: HardConstraints,
    damping: float,
    secondary: np.ndarray | None = None,
) -> QPResult:
    """Levels ``(A_k, b_k)`` (weighted rows (m, nq), targets (m,)) in priority order, then
    ``secondary`` (nq,) [rad/s] (Eq. 4) as the lowest level ``min ‖q̇ − q̇_a‖²``."""
    nq = hard.lower.shape[0]
    stages = [(a, b) for a, b in levels if a.size and a.any()]
    if secondary is not None:
        stages.append((np.eye(nq), np.asarray(secondary, dtype=float)))
    x = np.zeros(nq)
    basis = np.eye(nq)  # N: the free directions left by the levels solved so far
    lam2 = damping * damping
    cut = max(damping, 1e-9)
    if not stages:
        stages.append((np.zeros((0, nq)), np.zeros(0)))
    for index, (rows, target) in enumerate(stages):
        reduced = rows @ basis if rows.size else np.zeros((0, basis.shape[1]))
        r = basis.shape[1]
        P = reduced.T @ reduced + max(lam2, 1e-12) * np.eye(r)
        c = (
            -(reduced.T @ (target - rows @ x)) + lam2 * (basis.T @ x)
            if rows.size
            else (lam2 * (basis.T @ x))
        )
        if r == nq:  # nothing held yet: the bounds as bounds
            z = _solve(P, c, hard.G, hard.h - hard.G @ x, hard.lower - x, hard.upper - x)
        else:
            G = np.vstack([hard.G @ basis, basis, -basis])
            h = np.concatenate([hard.h - hard.G @ x, hard.upper - x, x - hard.lower])
            z = _solve(P, c, G, h, None, None)
        if z is None:
            if index == 0:
                return QPResult(np.zeros(nq), False, 0)
            return QPResult(np.clip(x, hard.lower, hard.upper), False, index)
        x = x + basis @ z
        if index == len(stages) - 1 or not rows.size:
            break
        _, sigma, vt = np.linalg.svd(reduced, full_matrices=True)
        rank = int((sigma > cut).sum())
        basis = basis @ vt[rank:].T
        if basis.shape[1] == 0:
            break
    return QPResult(np.clip(x, hard.lower, hard.upper), True)
