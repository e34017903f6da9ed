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

import math
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from .angles import ControllerInputError, as_vector
from .single_level import solve_rows as solve_rows  # re-exported: the one-level fast path
from .spectral import BLOCK_RATIO as BLOCK_RATIO  # re-exported: the taper's ratio
from .spectral import (
    RELATIVE_DAMPING,
    RELATIVE_TAPER,
    effective_damping,
    keep,
)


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


def _trace(matrix: np.ndarray) -> float:
    """The trace of a square float64 ``matrix`` as a Python float (cheap for small ones)."""
    return math.fsum(matrix.diagonal().tolist())


def _projector(gram: np.ndarray, damping: float) -> np.ndarray:
    """Null-space projector of the rows whose Gram matrix is ``gram`` (see module docstring)."""
    eigenvalues, vectors = np.linalg.eigh(gram)
    return (vectors * keep(eigenvalues, damping)) @ vectors.T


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
                    projector = (vectors * keep(eigenvalues, taper)) @ vectors.T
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
