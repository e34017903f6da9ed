"""One damped priority level through the smaller Gram matrix: the control loop's solve.

:func:`solve_rows` gives the same joint velocity as :func:`.solver.solve` for a single level
with damping λ > 0, with the same damping floor (:mod:`.spectral`), from the weighted rows
directly and without input checks.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from .spectral import (
    BLOCK_RATIO,
    RELATIVE_DAMPING_SQ,
    RELATIVE_TAPER,
    effective_damping,
    keep,
    spd_solve,
    symmetric_eigh,
)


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
    floor_sq = RELATIVE_DAMPING_SQ * squared_norm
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
        kept = keep(eigenvalues, taper)
        rhs = target @ rows
        return vectors @ ((rhs @ vectors) / (eigenvalues + solve_sq) + kept * (secondary @ vectors))
    if eigenvalues[0] >= (BLOCK_RATIO * taper) ** 2:  # every direction blocked exactly
        release = 1.0 / eigenvalues
    else:
        release = (1.0 - keep(eigenvalues, taper)) / np.maximum(eigenvalues, taper * taper)
    rotated = vectors.T @ rows  # Uᵀ A
    coordinates = (target @ vectors) / (eigenvalues + solve_sq)
    coordinates -= release * (rotated @ secondary)
    qdot = coordinates @ rotated
    qdot += secondary
    return qdot
