"""The numerics the damped least-squares solvers share: the damping floor and the null-space
projector's taper (see :mod:`.solver`, "Null-space projectors" and "Damping floor", for what
they mean), and a small Cholesky factorisation in plain loops for the cycle's few-row systems
(:mod:`.single_level`, :mod:`.projection`: no call into LAPACK, whose code a control cycle
rarely finds in cache)."""

from __future__ import annotations

import math

import numpy as np

from .jit import kernel

#: Ratio of the singular value above which a direction is blocked exactly to the damping.
BLOCK_RATIO = 10.0
_TAPER_WIDTH = BLOCK_RATIO - 1.0  # the taper runs from σ = λ to σ = BLOCK_RATIO · λ
#: Relative singular-value cut of the projectors when damping = 0 (the Gram matrix squares σ,
#: so rounding leaves null directions at σ ~ 1e-8 · σ_max).
EXACT_CUT = 1e-6
#: Floors of the damping relative to the Frobenius norm of the rows (see "Damping floor"): in
#: the damped solves, and in the projectors' taper.
RELATIVE_DAMPING = 1e-6
RELATIVE_TAPER = 1e-7
RELATIVE_DAMPING_SQ = RELATIVE_DAMPING * RELATIVE_DAMPING


def effective_damping(damping: float, squared_norm: float, relative: float) -> float:
    """``max(λ, relative · ‖A‖_F)`` from ``λ`` and ``‖A‖_F²`` (the trace of either Gram matrix
    of the rows ``A``), in the rows' units (see "Damping floor")."""
    floor_sq = relative * relative * squared_norm
    return math.sqrt(floor_sq) if floor_sq > damping * damping else damping


@kernel
def keep(eigenvalues: np.ndarray, damping: float) -> np.ndarray:
    """Per eigen-direction of a Gram matrix (``eigenvalues`` ascending, σ² [row unit²]), how
    much of it the null space keeps (0 … 1): 1 for σ <= λ, 0 for σ >= ``BLOCK_RATIO`` λ, a
    cubic step between; with λ = 0, 1 exactly where σ <= ``EXACT_CUT`` · max(1, σ_max)."""
    n = eigenvalues.shape[0]
    out = np.empty(n)
    if damping > 0:
        for i in range(n):
            sigma = math.sqrt(max(eigenvalues[i], 0.0))
            t = min(max((BLOCK_RATIO * damping - sigma) / _TAPER_WIDTH / damping, 0.0), 1.0)
            out[i] = t * t * (3.0 - 2.0 * t)
        return out
    top = math.sqrt(max(eigenvalues[n - 1], 0.0)) if n else 0.0
    cut = EXACT_CUT * max(1.0, top)
    for i in range(n):
        out[i] = 1.0 if math.sqrt(max(eigenvalues[i], 0.0)) <= cut else 0.0
    return out


@kernel
def cholesky(matrix: np.ndarray, shift: float, out: np.ndarray) -> bool:
    """``out`` (n, n) the lower Cholesky factor L of ``matrix + shift I`` (symmetric, only its
    lower triangle read; ``out``'s upper triangle left as it was) and True, or False as soon
    as a pivot is not > 0 (the shifted matrix is not positive definite)."""
    n = matrix.shape[0]
    for j in range(n):
        pivot = matrix[j, j] + shift
        for k in range(j):
            pivot -= out[j, k] * out[j, k]
        if not pivot > 0.0:
            return False
        root = math.sqrt(pivot)
        out[j, j] = root
        for i in range(j + 1, n):
            total = matrix[i, j]
            for k in range(j):
                total -= out[i, k] * out[j, k]
            out[i, j] = total / root
    return True


@kernel
def cholesky_solve(factor: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``x`` with ``L Lᵀ x = b`` for the lower factor ``factor`` L (n, n) of :func:`cholesky`."""
    n = b.shape[0]
    x = b.copy()
    for i in range(n):
        total = x[i]
        for k in range(i):
            total -= factor[i, k] * x[k]
        x[i] = total / factor[i, i]
    for i in range(n - 1, -1, -1):
        total = x[i]
        for k in range(i + 1, n):
            total -= factor[k, i] * x[k]
        x[i] = total / factor[i, i]
    return x
