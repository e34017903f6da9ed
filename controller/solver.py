"""Prioritised, weighted, damped least squares: joint velocities from task levels (SPEC §6).

Level 0 is solved as ``q̇₀ = (W₀J₀)⁺ W₀ẏ₀`` with the damped pseudo-inverse
``A⁺ = (AᵀA + λ²I)⁻¹Aᵀ``. Each further level k is solved in the null space of all higher
levels (classic recursive null-space projection)::

    q̇_k = q̇_{k−1} + (A_k P_{k−1})⁺ (W_k ẏ_k − A_k q̇_{k−1}),     A_k = W_k J_k

where ``P_{k−1}`` projects onto the null space of the stacked weighted rows ``A_0 … A_{k−1}``.
Finally the ``secondary`` velocity (joint-limit avoidance, Eq. 4) is projected into the null
space of *all* weighted task rows (Eq. 5): ``q̇ += (I − J⁺J) q̇_a``.

Null-space projectors
    ``P`` is built from the eigen-decomposition of the Gram matrix ``Σ A_iᵀA_i`` (nq × nq, so
    its cost does not grow with the number of rows): a direction whose weighted singular value
    σ is at least ``10 λ`` is blocked exactly (a lower level cannot disturb it, not even to
    first order), a direction with σ ≤ λ is free, and in between the projector tapers smoothly
    (a cubic step), so that the command stays continuous while the weights of Eq. 2b ramp in.
    Rows with weight 0 have σ = 0 and do not constrain anything.

Damping ``λ`` bounds the command near singular configurations (duplicate or rank-deficient
rows): ``‖A⁺‖ ≤ 1/(2λ)``. With ``damping=0`` the plain minimum-norm least-squares solution is
used and the projectors cut exactly at σ = 1e-6 · max(1, σ_max).

Damping floor
    Forming a Gram matrix ``AᵀA`` of m rows rounds its entries by about ``m · eps · ‖A‖_F²``,
    and its eigenvalues by about ``nq · eps · ‖A‖_F²``. A λ² below that is lost: a
    rank-deficient ``A`` then leaves ``AᵀA + λ²I`` exactly singular (``LinAlgError``, or NaN from
    the unchecked LAPACK call) or with pivots of pure rounding noise, and the projector's taper
    blocks or frees directions of pure noise. So the damping has a floor relative to the
    Frobenius norm of the rows it acts on:

    * the damped solves use ``λ_eff = max(λ, RELATIVE_DAMPING · ‖A_k‖_F)``, 1e-6, with ``A_k``
      the level's weighted rows. The damped matrices then have a condition number of at most
      about 1e12, and ``‖q̇‖ ≤ ‖b‖ / (2 λ_eff) ≤ ‖b‖ / (2λ)`` still holds;
    * the projectors' taper uses ``max(λ, RELATIVE_TAPER · ‖A‖_F)``, 1e-7, with ``A`` the
      stacked rows it blocks (rounding leaves null directions at σ ≲ 4e-8 ‖A‖_F). So a direction
      with σ ≥ 1e-6 ‖A‖_F is still blocked exactly, much like the ``damping=0`` cut.

    The floors act only where λ is below them (with the default λ = 1e-3: rows of norm above
    1e3, or 1e4 for the taper). Elsewhere every result is bit for bit what it was without them.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .angles import ControllerInputError, as_vector

#: Ratio of the singular value above which a direction is blocked exactly to the damping.
BLOCK_RATIO = 10.0
_TAPER_WIDTH = BLOCK_RATIO - 1.0  # the taper runs from σ = λ to σ = BLOCK_RATIO · λ
#: Relative singular-value cut of the projectors when damping = 0 (the Gram matrix squares σ,
#: so rounding leaves null directions at σ ~ 1e-8 · σ_max).
_EXACT_CUT = 1e-6
#: Floors of the damping relative to the Frobenius norm of the rows (see "Damping floor"): in
#: the damped solves, and in the projectors' taper.
RELATIVE_DAMPING = 1e-6
RELATIVE_TAPER = 1e-7
_RELATIVE_DAMPING_SQ = RELATIVE_DAMPING * RELATIVE_DAMPING

try:  # numpy's LAPACK gufuncs, without the public wrappers' per-call checks (~3-5 µs each)
    from numpy.linalg import _umath_linalg

    _SOLVE = _umath_linalg.solve1
    _EIGH = _umath_linalg.eigh_lo
except (ImportError, AttributeError):  # pragma: no cover - another numpy layout
    _SOLVE = _EIGH = None


def spd_solve(matrix: np.ndarray, vector: np.ndarray) -> np.ndarray:
    """``matrix⁻¹ vector`` for a symmetric positive definite float64 ``matrix`` (n, n), unchecked.

    The same LAPACK routine as :func:`numpy.linalg.solve`, called directly when available.
    """
    if _SOLVE is None:  # pragma: no cover
        return np.linalg.solve(matrix, vector)
    return _SOLVE(matrix, vector, signature="dd->d")


def symmetric_eigh(matrix: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Ascending eigenvalues and eigenvectors (columns) of a symmetric float64 ``matrix``.

    :func:`numpy.linalg.eigh` (lower triangle), called directly when available; unchecked.
    """
    if _EIGH is None:  # pragma: no cover
        return np.linalg.eigh(matrix)
    return _EIGH(matrix, signature="d->dd")


class TaskLevel(NamedTuple):
    """One priority level: ``jacobian`` (m, nq), desired ``velocity`` (m,), ``weights`` (m,).

    Units per row are the task axis' ([m/s] or [rad/s] for ``velocity``; [m/rad] or [rad/rad]
    for the Jacobian). Weights are in [0, 1]; a 0 row leaves its axis to the null space.
    """

    jacobian: np.ndarray
    velocity: np.ndarray
    weights: np.ndarray


def stack_levels(levels: Sequence[TaskLevel]) -> TaskLevel:
    """Several task levels of equal priority as one level (rows concatenated)."""
    if not levels:
        raise ControllerInputError("stack_levels needs at least one TaskLevel")
    return TaskLevel(
        np.vstack([lv.jacobian for lv in levels]),
        np.concatenate([lv.velocity for lv in levels]),
        np.concatenate([lv.weights for lv in levels]),
    )


def _check_level(index: int, level: object, nq: int) -> tuple[np.ndarray, np.ndarray]:
    """The weighted rows ``W J`` and ``W ẏ`` of a level, checked."""
    if not isinstance(level, TaskLevel):
        raise ControllerInputError(
            f"levels[{index}] must be a TaskLevel(jacobian, velocity, weights), got "
            f"{type(level).__name__}"
        )
    jacobian = np.asarray(level.jacobian, dtype=float)
    velocity = np.asarray(level.velocity, dtype=float)
    weights = np.asarray(level.weights, dtype=float)
    m = velocity.shape[0] if velocity.ndim == 1 else -1
    if jacobian.shape != (m, nq) or weights.shape != (m,):
        raise ControllerInputError(
            f"levels[{index}]: jacobian must be (m, {nq}), velocity (m,) and weights (m,) with "
            f"the same m; got {jacobian.shape}, {velocity.shape} and {weights.shape}"
        )
    if m == 0:
        return jacobian, velocity
    # NaN and ±inf propagate through a sum: one cheap test for the whole level
    if not math.isfinite(float(jacobian.sum()) + float(velocity.sum())):
        raise ControllerInputError(f"levels[{index}]: jacobian and velocity must be finite")
    if not (weights.min() >= 0.0 and weights.max() <= 1.0):
        raise ControllerInputError(
            f"levels[{index}]: weights must lie in [0, 1], got {weights.tolist()}"
        )
    return weights[:, None] * jacobian, weights * velocity


def effective_damping(damping: float, squared_norm: float, relative: float) -> float:
    """``max(λ, relative · ‖A‖_F)`` from ``λ`` and ``‖A‖_F²`` (the trace of either Gram matrix
    of the rows ``A``), in the rows' units (see "Damping floor")."""
    floor_sq = relative * relative * squared_norm
    return math.sqrt(floor_sq) if floor_sq > damping * damping else damping


def _trace(matrix: np.ndarray) -> float:
    """The trace of a square float64 ``matrix`` as a Python float (cheap for small ones)."""
    return math.fsum(matrix.diagonal().tolist())


def _keep(eigenvalues: np.ndarray, damping: float) -> np.ndarray:
    """Per eigen-direction of a Gram matrix, how much of it the null space keeps (0 … 1)."""
    sigma = np.sqrt(np.maximum(eigenvalues, 0.0))
    if damping > 0:
        t = np.minimum(np.maximum((BLOCK_RATIO * damping - sigma) / _TAPER_WIDTH / damping, 0), 1)
        return t * t * (3.0 - 2.0 * t)
    return (sigma <= _EXACT_CUT * max(1.0, float(sigma[-1]))).astype(float)


def _projector(gram: np.ndarray, damping: float) -> np.ndarray:
    """Null-space projector of the rows whose Gram matrix is ``gram`` (see module docstring)."""
    eigenvalues, vectors = np.linalg.eigh(gram)
    return (vectors * _keep(eigenvalues, damping)) @ vectors.T


def _checked_solve_inputs(
    nq: int, secondary: np.ndarray | None, damping: float
) -> np.ndarray | None:
    """:func:`solve`'s ``secondary`` as a finite float vector (nq,), or a clear error."""
    if not isinstance(nq, int | np.integer) or nq <= 0:
        raise ControllerInputError(f"nq must be a positive integer, got {nq!r}")
    if not (damping >= 0 and math.isfinite(damping)):
        raise ControllerInputError(f"damping must be finite and >= 0, got {damping!r}")
    if secondary is not None:
        secondary = as_vector("secondary", secondary, nq)
        if not math.isfinite(float(secondary.sum())):
            raise ControllerInputError("secondary must be finite")
    return secondary


def solve(
    levels: Sequence[TaskLevel],
    nq: int,
    secondary: np.ndarray | None = None,
    damping: float = 1e-3,
) -> np.ndarray:
    """Joint velocity q̇ (nq,) [rad/s] realising ``levels`` in priority order (0 = highest).

    ``secondary`` (nq,) [rad/s] — typically :func:`joint_limit_velocity` — is projected into
    the null space of all weighted task rows. ``damping`` λ >= 0 (in the task rows' units).
    """
    secondary = _checked_solve_inputs(nq, secondary, damping)
    qdot: np.ndarray | None = None  # None = nothing weighted yet (q̇ = 0, P = I)
    gram = projector = None
    last = len(levels) - 1
    for index, level in enumerate(levels):
        rows, target = _check_level(index, level, nq)
        if not rows.any():
            continue
        need_projector = secondary is not None or index < last
        level_gram = rows.T @ rows
        # the floored damping of this level's rows (module docstring, "Damping floor")
        squared_norm = _trace(level_gram)
        level_damping = effective_damping(damping, squared_norm, RELATIVE_DAMPING)
        if qdot is None:
            gram = level_gram
            if damping > 0:
                # one eigen-decomposition gives the damped solution and the projector
                eigenvalues, vectors = np.linalg.eigh(gram)
                damped = eigenvalues + level_damping * level_damping
                qdot = vectors @ ((vectors.T @ (rows.T @ target)) / damped)
                if need_projector:
                    taper = effective_damping(damping, squared_norm, RELATIVE_TAPER)
                    projector = (vectors * _keep(eigenvalues, taper)) @ vectors.T
                continue
            qdot = np.linalg.lstsq(rows, target, rcond=None)[0]
        else:
            restricted = rows @ projector
            residual = target - rows @ qdot
            if damping > 0:
                hessian = restricted.T @ restricted
                hessian.flat[:: nq + 1] += level_damping * level_damping
                qdot += np.linalg.solve(hessian, restricted.T @ residual)
            else:
                qdot += np.linalg.lstsq(restricted, residual, rcond=None)[0]
            gram += level_gram
        if need_projector:
            taper = effective_damping(damping, _trace(gram), RELATIVE_TAPER) if damping else 0.0
            projector = _projector(gram, taper)
    if qdot is None:
        return np.zeros(nq) if secondary is None else secondary.copy()
    if secondary is not None:
        qdot += projector @ secondary
    return qdot


@functools.lru_cache(maxsize=64)
def _damping_matrix(size: int, damping_sq: float) -> np.ndarray:
    """``λ² I`` (size, size), read-only, cached."""
    matrix = damping_sq * np.eye(size)
    matrix.flags.writeable = False
    return matrix


def solve_rows(
    rows: np.ndarray,
    target: np.ndarray,
    damping: float,
    secondary: np.ndarray | None = None,
) -> np.ndarray:
    """One damped level from its weighted rows ``A = W J`` (m, nq) and targets ``b = W ẏ`` (m,).

    The same q̇ [rad/s] (nq,) as ``solve([TaskLevel(J, ẏ, w)], nq, secondary, damping)`` for
    ``damping`` λ > 0, computed through the smaller of the two Gram matrices: with m <= nq,
    ``q̇ = Aᵀ (AAᵀ + λ²I)⁻¹ b`` (the same vector as ``(AᵀA + λ²I)⁻¹ Aᵀ b``), and the null-space
    projection of ``secondary`` (Eq. 5) from the m×m eigen-decomposition ``AAᵀ = U E Uᵀ``:
    ``P = I − Aᵀ U diag((1 − keep(E)) / E) Uᵀ A``, the projector :func:`solve` builds from the
    nq×nq Gram matrix (its directions of σ = 0 are kept whole; see the module docstring for the
    taper ``keep``). Without ``secondary`` there is no eigen-decomposition, only one solve.

    The damped systems use the same floor ``λ_eff`` as :func:`solve` (module docstring, "Damping
    floor"), so a λ below the rounding of the Gram matrix gives a finite q̇, not NaN.

    The control loop's fast path: nothing is checked, and rows of weight 0 should be left out
    (they change nothing but the cost).
    """
    m, nq = rows.shape
    if m == 0:
        return np.zeros(nq) if secondary is None else secondary.copy()
    damping_sq = damping * damping
    small = m <= nq
    gram = rows @ rows.T if small else rows.T @ rows
    # the floors (module docstring, "Damping floor"), inlined: ‖A‖_F² is the trace of either Gram
    squared_norm = math.fsum(gram.diagonal().tolist())
    floor_sq = _RELATIVE_DAMPING_SQ * squared_norm
    floored = floor_sq > damping_sq
    solve_sq = floor_sq if floored else damping_sq
    if secondary is None:
        if floored:
            gram.flat[:: gram.shape[0] + 1] += solve_sq
        else:
            gram += _damping_matrix(gram.shape[0], damping_sq)
        return spd_solve(gram, target) @ rows if small else spd_solve(gram, target @ rows)
    taper = effective_damping(damping, squared_norm, RELATIVE_TAPER)
    eigenvalues, vectors = symmetric_eigh(gram)
    if not small:
        keep = _keep(eigenvalues, taper)
        rhs = target @ rows
        return vectors @ ((rhs @ vectors) / (eigenvalues + solve_sq) + keep * (secondary @ vectors))
    if eigenvalues[0] >= (BLOCK_RATIO * taper) ** 2:  # every direction blocked exactly
        release = 1.0 / eigenvalues
    else:
        release = (1.0 - _keep(eigenvalues, taper)) / np.maximum(eigenvalues, taper * taper)
    rotated = vectors.T @ rows  # Uᵀ A
    coordinates = (target @ vectors) / (eigenvalues + solve_sq)
    coordinates -= release * (rotated @ secondary)
    qdot = coordinates @ rotated
    qdot += secondary
    return qdot
