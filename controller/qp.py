"""Quadratic programs of a control cycle, solved by daqp: hard bounds and inequalities.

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

daqp is called through its own API (``daqp.solve``, two-sided rows ``blower <= A x <= bupper``
with the first entries as simple bounds), the solver qpsolvers dispatches to for
``solver="daqp"``: qpsolvers' per-call checks and conversions cost more than the solve itself
on these 7-variable problems (about 30 µs against 12 µs on the benchmark machine).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple

import daqp
import numpy as np

from .projection import closed_projection
from .qp_kernel import free_directions, stage_problem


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


_INFINITY = 1e30  # daqp's infinite bound


def _solve(
    hessian: np.ndarray,
    cost: np.ndarray,
    rows: np.ndarray,
    upper: np.ndarray,
    lower: np.ndarray,
) -> np.ndarray | None:
    """``min ½ xᵀ H x + cᵀ x`` s.t. ``lower <= rows x <= upper``, where ``upper``/``lower``
    may start with simple bounds on x (daqp: the entries beyond the rows of ``rows``); None
    when daqp finds no (finite) solution."""
    n = cost.shape[0]
    sense = np.zeros(upper.shape[0], dtype=np.intc)
    contiguous = np.ascontiguousarray
    try:
        x, _, exitflag, _ = daqp.solve(
            contiguous(hessian),
            contiguous(cost),
            contiguous(rows) if rows.size else np.zeros((0, n)),
            contiguous(upper),
            contiguous(lower),
            sense,
        )
    except (ValueError, ArithmeticError):  # pragma: no cover - daqp's own input checks
        return None
    # x·x is finite only if every entry is (NaN and ±inf propagate; an overflow is refused too)
    if exitflag <= 0 or not math.isfinite(x.dot(x)):
        return None
    return x


def _bounded(
    hessian: np.ndarray, cost: np.ndarray, hard: HardConstraints, shift: np.ndarray | None
) -> np.ndarray | None:
    """``min ½ xᵀ H x + cᵀ x`` under ``hard`` shifted by ``shift`` (None: 0):
    ``lower − s <= x <= upper − s`` and ``G x <= h − G s``."""
    k = hard.h.shape[0]
    if shift is None:
        upper = np.concatenate((hard.upper, hard.h))
        lower = np.concatenate((hard.lower, _unbounded(k)))
    else:
        offset = hard.h - hard.G @ shift if k else hard.h
        upper = np.concatenate((hard.upper - shift, offset))
        lower = np.concatenate((hard.lower - shift, _unbounded(k)))
    return _solve(hessian, cost, hard.G, upper, lower)


def project(qdot: np.ndarray, hard: HardConstraints) -> QPResult:
    """The velocity closest to ``qdot`` within ``hard``; infeasible → zero, flagged."""
    nq = qdot.shape[0]
    x = _bounded(np.eye(nq), -qdot, hard, None)
    if x is None:
        return QPResult(np.zeros(nq), False, 0)
    return QPResult(_clipped(x, hard), True)


def project_fast(qdot: np.ndarray, hard: HardConstraints) -> QPResult:
    """:func:`project`, first by its closed form: with A the rows ``G q̇ <= h`` that ``qdot``
    violates (by ``e = A q̇ − h_A > 0``), ``x = q̇ − Aᵀ μ`` with ``(A Aᵀ) μ = e`` is the
    projection when the KKT conditions certify it (``μ >= 0``, every row and bound satisfied,
    the rows of A binding: then x is the unique minimiser of the strictly convex
    ``½‖x − q̇‖²``). Otherwise (a bound or another row binds, or A Aᵀ is singular) daqp solves
    it (:func:`project`). The closed form is compiled (:func:`.projection.closed_projection`)."""
    x, certified = closed_projection(qdot, hard.G, hard.h, hard.lower, hard.upper)
    return QPResult(x, True) if certified else project(qdot, hard)


def solve_lexicographic(
    levels: Sequence[tuple[np.ndarray, np.ndarray]],
    hard: HardConstraints,
    damping: float,
    secondary: np.ndarray | None = None,
) -> QPResult:
    """Levels ``(A_k, b_k)`` (weighted rows (m, nq), targets (m,)) in priority order, then
    ``secondary`` (nq,) [rad/s] (Eq. 4) as the lowest level ``min ‖q̇ − q̇_a‖²``.

    A zero ``secondary`` is left out: within the free directions the levels above leave it
    would minimise ‖q̇‖², which their damping term λ²‖q̇‖² already does there. The free
    directions of a level come from the eigen-decomposition of its reduced Gram matrix
    (eigenvalues σ² <= λ²: free, the others held). Each level's QP is built by the compiled
    :func:`.qp_kernel.stage_problem` and solved by daqp.
    """
    nq = hard.lower.shape[0]
    stages: list[tuple[np.ndarray | None, np.ndarray]] = [
        (a, b) for a, b in levels if a.size and a.any()
    ]
    if secondary is not None and secondary.any():
        stages.append((None, np.asarray(secondary, dtype=float)))  # None: the identity rows
    if not stages:
        stages.append((np.zeros((0, nq)), np.zeros(0)))
    # the levels' solution x and free directions N so far (placeholders until solved / held)
    x, basis = np.zeros(nq), np.zeros((nq, nq))
    solved = held = False
    lam2 = damping * damping
    cut2 = max(damping, 1e-9) ** 2
    G, h = np.ascontiguousarray(hard.G, dtype=float), np.ascontiguousarray(hard.h, dtype=float)
    for index, (rows, target) in enumerate(stages):
        identity = rows is None
        reduced, hessian, cost, matrix, upper, lower = stage_problem(
            basis if identity else rows, identity, target, x, solved, basis, held,
            hard.lower, hard.upper, G, h, lam2,
        )  # fmt: skip
        z = _solve(hessian, cost, matrix, upper, lower)
        if z is None:
            if index == 0:
                return QPResult(np.zeros(nq), False, 0)
            return QPResult(_clipped(x, hard), False, index)
        x = (x + basis @ z if held else x + z) if solved else z
        solved = True
        if index == len(stages) - 1 or not reduced.size:
            break
        basis = free_directions(reduced, cut2, basis, held)
        held = True
        if basis.shape[1] == 0:
            break
    return QPResult(_clipped(x, hard), True)


def _clipped(x: np.ndarray, hard: HardConstraints) -> np.ndarray:
    """``x`` [rad/s] clipped to the bounds (the solver's last rounding)."""
    return np.minimum(np.maximum(x, hard.lower), hard.upper)


_NO_LOWER = np.full(64, -_INFINITY)  # daqp's −∞, for one-sided rows (sliced, never written)
_NO_LOWER.flags.writeable = False


def _unbounded(k: int) -> np.ndarray:
    """(k,) of daqp's −∞: the lower sides of k one-sided rows."""
    return _NO_LOWER[:k] if k <= _NO_LOWER.shape[0] else np.full(k, -_INFINITY)
